// Falsifier (core/scenario/falsify.h): finds violations where there are some (direct mode), none
// with the governor on a small budget, writes a file that replays to the same margin bit for bit,
// does not depend on the thread count, and rejects bad options by name.
#include "core/scenario/falsify.h"
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <string>

namespace derg::scenario {
namespace {

// Two drones hovering apart, nothing scripted: only the falsifier's moves make anything happen.
constexpr const char* kPair = R"(
version: 1
name: pair
duration: 4
seed: 2
room: {min: [-2, -2, 0], max: [2, 2, 2.5]}
agent_radius: 0.1
governor: {enabled: false}
agents:
  - {name: a, position: [-0.6, 0, 1.0]}
  - {name: b, position: [0.6, 0, 1.0]}
)";

Scenario load_text(const char* text) {
  Error err;
  Scenario sc = load_scenario_from_string(text, "pair", err);
  EXPECT_TRUE(err.ok()) << err.str();
  return sc;
}

Scenario load_asset(const std::string& name) {
  Error err;
  Scenario sc = load_scenario(test::asset(name), err);
  EXPECT_TRUE(err.ok()) << err.str();
  return sc;
}

std::string file_lines(const std::vector<TargetCommand>& cmds) {
  std::string s;
  for (const TargetCommand& c : cmds) s += format_command(c) + "\n";
  return s;
}

TEST(Falsify, FindsAViolationInDirectMode) {
  const Scenario sc = load_text(kPair);
  FalsifyOptions o;
  o.budget_evals = 24;
  o.seed = 3;
  FalsifyResult r;
  ASSERT_EQ(falsify(sc, o, r).message, "");
  EXPECT_EQ(r.evaluations, 24);
  EXPECT_GT(r.nominal.value, 0.5);  // hovering 1.2 m apart, 0.9 m from the nearest wall
  EXPECT_LT(r.best.value, 0.0) << falsify_summary_text(sc, r);
  EXPECT_FALSE(r.best.where.empty());
  EXPECT_FALSE(r.inputs.empty());
  EXPECT_GT(r.best.t, 0.0);
  EXPECT_LE(r.best.t, sc.duration + 1e-9);
}

TEST(Falsify, GovernorOnDefaultScenarioHasNoNegativeMargin) {
  const Scenario sc = load_asset("default.yaml");
  FalsifyOptions o;
  o.budget_evals = 6;
  o.duration = 12.0;  // candidates fly the first 12 s; the worst is flown again over all 28 s
  o.seed = 5;
  FalsifyResult r;
  ASSERT_EQ(falsify(sc, o, r).message, "");
  EXPECT_EQ(r.evaluations, 6);
  EXPECT_GE(r.search_best.value, 0.0) << falsify_summary_text(sc, r);
  EXPECT_GE(r.best.value, 0.0) << falsify_summary_text(sc, r);
  EXPECT_LE(r.search_best.value, r.nominal.value);  // the nominal run is one of the candidates
  EXPECT_LE(r.best.value, r.search_best.value);     // a longer run can only lower the minimum
}

TEST(Falsify, WrittenFileReplaysToTheSameMarginBitForBit) {
  const test::TempDir dir("falsify");
  Scenario sc = load_text(kPair);
  sc.duration = 5.0;
  FalsifyOptions o;
  o.budget_evals = 10;
  o.duration = 3.0;  // shortened: the reported margin is the one over the whole 5 s
  o.seed = 7;
  o.governor = 1;  // governor on through a command at t = 0 in the file
  o.dsm = "trajectory";
  FalsifyResult r;
  ASSERT_EQ(falsify(sc, o, r).message, "");
  const std::string path = dir.file("worst.csv");
  ASSERT_EQ(write_falsify_inputs(path, sc, r).message, "");
  // The file starts with the overrides at t = 0.
  const std::string text = test::read_file(path);
  EXPECT_NE(text.find("\n0,governor,enabled,true\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n0,governor,dsm,trajectory\n"), std::string::npos) << text;
  // The comment states the margin exactly (it reads back to the same double).
  const std::size_t at = text.find("# margin_m = ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_EQ(std::stod(text.substr(at + 13)), r.best.value);
  Error err;
  const std::vector<TargetCommand> back = read_inputs(path, static_cast<int>(sc.sim.agents.size()), err);
  ASSERT_TRUE(err.ok()) << err.str();
  ASSERT_EQ(back.size(), r.inputs.size());
  EXPECT_EQ(file_lines(back), file_lines(r.inputs));
  // What `derg run SCENARIO --inputs FILE` does.
  RunOptions ro;
  ro.inputs = back;
  RunSummary sum;
  ASSERT_EQ(run_scenario(sc, ro, sum).message, "");
  EXPECT_EQ(summary_margin(sc, sum), r.best.value);  // bit for bit
  Margin again;
  ASSERT_EQ(evaluate_margin(sc, back, 0.0, again).message, "");
  EXPECT_EQ(again.value, r.best.value);
  EXPECT_EQ(again.t, r.best.t);
  EXPECT_EQ(again.where, r.best.where);
  // The search's own figure over its 3 s equals a 3 s replay.
  Margin short_run;
  ASSERT_EQ(evaluate_margin(sc, back, 3.0, short_run).message, "");
  EXPECT_EQ(short_run.value, r.search_best.value);
}

TEST(Falsify, ResultDoesNotDependOnTheThreadCount) {
  const Scenario sc = load_text(kPair);
  FalsifyOptions o;
  o.budget_evals = 12;
  o.batch = 4;
  o.seed = 11;
  o.duration = 2.0;
  FalsifyResult r1, r2;
  o.threads = 1;
  ASSERT_EQ(falsify(sc, o, r1).message, "");
  o.threads = 2;
  ASSERT_EQ(falsify(sc, o, r2).message, "");
  EXPECT_EQ(r1.best.value, r2.best.value);
  EXPECT_EQ(r1.best.t, r2.best.t);
  EXPECT_EQ(r1.search_best.value, r2.search_best.value);
  EXPECT_EQ(file_lines(r1.inputs), file_lines(r2.inputs));
  // A different seed searches differently.
  o.seed = 12;
  FalsifyResult r3;
  ASSERT_EQ(falsify(sc, o, r3).message, "");
  EXPECT_NE(file_lines(r1.inputs), file_lines(r3.inputs));
}

TEST(Falsify, SearchedSeedIsReportedAndReplays) {
  // Measurement noise and a lossy channel: the seed picks their realisation.
  Scenario sc = load_text(kPair);
  sc.sim.noise.position_std = 0.01;
  sc.sim.channel.loss = 0.5;
  sc.duration = 3.0;
  FalsifyOptions o;
  o.budget_evals = 12;
  o.batch = 4;
  o.seed = 21;
  o.governor = 1;
  o.vary_seed = true;
  FalsifyResult r;
  ASSERT_EQ(falsify(sc, o, r).message, "");
  // The realisation matters: the nominal inputs under two seeds give different margins.
  Margin m1, m2;
  Scenario other = sc;
  other.sim.seed = sc.sim.seed + 1;
  ASSERT_EQ(evaluate_margin(sc, {}, 0.0, m1).message, "");
  ASSERT_EQ(evaluate_margin(other, {}, 0.0, m2).message, "");
  EXPECT_NE(m1.value, m2.value);
  // The replay with the reported seed (derg run --seed) gives the reported margin.
  Scenario replay = sc;
  replay.sim.seed = r.seed;
  RunOptions ro;
  ro.inputs = r.inputs;
  RunSummary sum;
  ASSERT_EQ(run_scenario(replay, ro, sum).message, "");
  EXPECT_EQ(summary_margin(sc, sum), r.best.value);
  // The text names the seed when it is not the scenario's.
  if (r.seed != sc.sim.seed) {
    EXPECT_NE(falsify_summary_text(sc, r).find("scenario seed " + std::to_string(r.seed)), std::string::npos);
  }
  // Without vary_seed the scenario's seed is kept.
  o.vary_seed = false;
  FalsifyResult fixed;
  ASSERT_EQ(falsify(sc, o, fixed).message, "");
  EXPECT_EQ(fixed.seed, sc.sim.seed);
}

TEST(Falsify, BadOptionsGiveAClearMessage) {
  const Scenario sc = load_text(kPair);
  auto message = [&](FalsifyOptions o) {
    FalsifyResult r;
    std::string error = falsify(sc, o, r).message;
    EXPECT_FALSE(error.empty());
    EXPECT_EQ(error, validate_falsify_options(sc, o).message);
    return error;
  };
  FalsifyOptions o;
  o.budget_evals = 0;
  EXPECT_NE(message(o).find("no budget"), std::string::npos);
  o = FalsifyOptions{};
  o.budget_evals = -3;
  EXPECT_NE(message(o).find("budget of evaluations must be ≥ 0, got -3"), std::string::npos);
  o = FalsifyOptions{};
  o.dsm = "lyapunov2";
  EXPECT_NE(message(o).find("unknown DSM 'lyapunov2'"), std::string::npos);
  o = FalsifyOptions{};
  o.protocol = "cubes";
  EXPECT_NE(message(o).find("unknown protocol 'cubes'"), std::string::npos);
  o = FalsifyOptions{};
  o.duration = 5.0;  // the scenario lasts 4 s
  EXPECT_NE(message(o).find("duration must be in (0, 4] s"), std::string::npos);
  o = FalsifyOptions{};
  o.threads = -1;
  EXPECT_NE(message(o).find("threads must be ≥ 0"), std::string::npos);
  o = FalsifyOptions{};
  o.max_moves = 0;
  EXPECT_NE(message(o).find("moves per candidate must be in [1, 100]"), std::string::npos);
  o = FalsifyOptions{};
  o.budget_seconds = -1.0;
  EXPECT_NE(message(o).find("budget of seconds"), std::string::npos);
  EXPECT_EQ(validate_falsify_options(sc, FalsifyOptions{}).message, "");
  // An unwritable output path is reported, not thrown.
  FalsifyResult r;
  std::string error = write_falsify_inputs("/nonexistent-dir/x/worst.csv", sc, r).message;
  EXPECT_FALSE(error.empty());
  EXPECT_NE(error.find("/nonexistent-dir/x/worst.csv"), std::string::npos) << error;
}

}  // namespace
}  // namespace derg::scenario
