// scenario::Session: one step function for script, recorded inputs, the script gate, operator
// commands, the recorder and the metrics; run_scenario and the GUI both drive it.
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/scenario/session.h"
#include "core/sim/simulation.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <unistd.h>

namespace derg::scenario {
namespace {

constexpr const char* kScenario = R"(version: 1
name: session
agents:
  - {name: a, position: [-0.8, 0.0, 1.0]}
  - {name: b, position: [0.8, 0.0, 1.0]}
targets:
  - agent: a
    waypoints:
      - {t: 0.3, p: [-0.8, 1.0, 1.0]}
      - {t: 1.2, p: [0.6, -0.5, 1.2]}
  - agent: b
    waypoints:
      - {t: 0.6, p: [0.8, 1.0, 1.3]}
)";

Scenario load(double duration) {
  Error le;
  Scenario sc = load_scenario_from_string(kScenario, "session.yaml", le);
  EXPECT_TRUE(le.ok()) << le.str();
  sc.duration = duration;
  return sc;
}

void expect_same(const sim::Simulation& x, const sim::Simulation& y) {
  ASSERT_EQ(x.step_count(), y.step_count());
  ASSERT_EQ(x.num_agents(), y.num_agents());
  for (std::size_t i = 0; i < static_cast<std::size_t>(x.num_agents()); ++i) {
    EXPECT_EQ(x.states()[i].p, y.states()[i].p) << "agent " << i;
    EXPECT_EQ(x.states()[i].v, y.states()[i].v) << "agent " << i;
    EXPECT_EQ(x.targets()[i], y.targets()[i]) << "agent " << i;
  }
}

// A governor change and a drag of agent b, as recorded inputs.
std::vector<TargetCommand> some_inputs() {
  return {governor_command(0.4, governor_setting_index("kappa"), 0.8), TargetCommand{0.9, 1, Vec3(0.2, 0.6, 1.1)},
          script_command(1.0, false), script_command(1.5, true)};
}

TEST(Session, SteppingGivesTheStatesAndSummaryOfRunScenario) {
  const Scenario sc = load(2.0);
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * sc.sim.control_rate - 1e-9));
  Session s(sc, SessionOptions{true, some_inputs()});
  for (std::uint64_t k = 0; k < steps; ++k) s.step();

  RunOptions o;
  o.inputs = some_inputs();
  bool compared = false;
  o.on_finish = [&](const sim::Simulation& rep) {
    compared = true;
    expect_same(rep, s.sim());
  };
  RunSummary sum;
  ASSERT_EQ(run_scenario(sc, o, sum).message, "");
  EXPECT_TRUE(compared);
  EXPECT_EQ(s.sim().config().governor.kappa, 0.8);

  const RunSummary mine = s.summary();
  EXPECT_EQ(mine.steps, sum.steps);
  EXPECT_EQ(mine.sim_time, sum.sim_time);
  EXPECT_EQ(mine.commands_applied, sum.commands_applied);
  EXPECT_EQ(mine.commands_applied, 3u + 4u);  // three waypoints (two at once after `script,on`), four inputs
  EXPECT_EQ(mine.violations, sum.violations);
  EXPECT_EQ(mine.min_separation, sum.min_separation);
  EXPECT_EQ(mine.min_clearance, sum.min_clearance);
  ASSERT_EQ(mine.per_agent.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(mine.per_agent[i].name, sum.per_agent[i].name);
    EXPECT_EQ(mine.per_agent[i].min_separation, sum.per_agent[i].min_separation);
    ASSERT_EQ(mine.per_agent[i].settles.size(), sum.per_agent[i].settles.size()) << "agent " << i;
    for (std::size_t k = 0; k < mine.per_agent[i].settles.size(); ++k) {
      EXPECT_EQ(mine.per_agent[i].settles[k].t_change, sum.per_agent[i].settles[k].t_change);
      EXPECT_EQ(mine.per_agent[i].settles[k].time, sum.per_agent[i].settles[k].time);
    }
  }
  // Agent a: take-off position as target, 0.3 s waypoint; the 1.2 s one waits for `script,on` (1.5 s).
  ASSERT_EQ(mine.per_agent[0].settles.size(), 2u);
  EXPECT_NEAR(mine.per_agent[0].settles[1].t_change, 1.5, 0.0025);  // the first step starting at ≥ 1.5 s
}

TEST(Session, ScriptGateHoldsTheScriptAndAppliesItsBacklogWhenOpened) {
  const Scenario sc = load(0.0);
  Session s(sc);
  EXPECT_TRUE(s.script_on());
  while (s.sim().time() < 0.5) s.step();
  EXPECT_EQ(s.sim().targets()[0], Vec3(-0.8, 1.0, 1.0));
  s.set_script(false);
  EXPECT_FALSE(s.script_on());
  while (s.sim().time() < 1.4) s.step();
  EXPECT_EQ(s.sim().targets()[0], Vec3(-0.8, 1.0, 1.0));                  // the 1.2 s waypoint held back
  EXPECT_EQ(s.sim().targets()[1], sim::Simulation(sc.sim).targets()[1]);  // b's 0.6 s waypoint too
  s.set_script(true);
  EXPECT_EQ(s.sim().targets()[0], Vec3(0.6, -0.5, 1.2));  // backlog at once, before the next step
  EXPECT_EQ(s.sim().targets()[1], Vec3(0.8, 1.0, 1.3));
  ASSERT_EQ(s.recorded().size(), 2u);
  EXPECT_EQ(s.recorded()[0].kind, CommandKind::Script);
  EXPECT_EQ(s.recorded()[0].value, 0.0);
  EXPECT_EQ(s.recorded()[1].value, 1.0);
  EXPECT_GT(s.recorded()[1].t, s.recorded()[0].t);
  s.set_script(true);  // unchanged: nothing recorded
  EXPECT_EQ(s.recorded().size(), 2u);
}

// What the GUI does: operator commands and the gate live; the recording replayed by a second
// session (as `derg run --inputs` replays it) gives the same states bit for bit.
TEST(Session, RecordedOperatorCommandsReplayBitIdentically) {
  const Scenario sc = load(0.0);
  Session live(sc);
  std::string err;
  for (int k = 0; k < 600; ++k) {
    if (k == 100) {
      ASSERT_EQ(live.command(TargetCommand{0.0, 1, Vec3(0.0, 0.9, 1.4)}).message, "");
    }
    if (k == 150) live.set_script(false);
    if (k == 200) {
      ASSERT_EQ(live.command(governor_command(0.0, governor_setting_index("zeta_a"), 0.45)).message, "");
    }
    if (k == 260) {
      ASSERT_EQ(live.command(TargetCommand{0.0, 0, Vec3(0.5, 0.5, 1.0)}).message, "");
    }
    if (k == 400) live.set_script(true);
    if (k == 300) {
      err = live.command(TargetCommand{0.0, 7, Vec3(0.0, 0.0, 1.0)}).message;
      EXPECT_FALSE(err.empty());  // no agent 7: refused
      EXPECT_NE(err.find("agent 7"), std::string::npos) << err;
    }
    if (k == 450) {
      ASSERT_EQ(live.command(agent_command(0.0, CommandKind::Land, 1)).message, "");
    }
    live.step();
  }
  ASSERT_EQ(live.recorded().size(), 6u);  // the refused one is not recorded
  EXPECT_EQ(live.recorded()[0].t, 100.0 / sc.sim.control_rate);

  Session rep(sc, SessionOptions{true, live.recorded()});
  while (rep.sim().step_count() < live.sim().step_count()) rep.step();
  expect_same(rep.sim(), live.sim());
  EXPECT_EQ(rep.sim().config().governor.zeta_a, 0.45);

  // The comparison can fail: without the recording the replay differs.
  Session bare(sc);
  while (bare.sim().step_count() < live.sim().step_count()) bare.step();
  EXPECT_NE(bare.sim().states()[1].p, live.sim().states()[1].p);
}

TEST(Session, RecorderWritesEveryAppliedCommandAndResetStartsOver) {
  test::TempDir dir("session");
  const Scenario sc = load(0.0);
  Session s(sc, SessionOptions{true, some_inputs()});
  InputRecorder rec;
  ASSERT_EQ(rec.open(dir.file("rec.csv")).message, "");
  s.set_recorder(&rec);
  for (int k = 0; k < 1000; ++k) s.step();  // 2 s
  ASSERT_EQ(rec.close().message, "");
  s.set_recorder(nullptr);
  Error le;
  const auto back = read_inputs(dir.file("rec.csv"), 2, le);
  ASSERT_TRUE(le.ok()) << le.str();
  EXPECT_EQ(back.size(), s.summary().commands_applied);

  // The written file replays (script off) to the same states.
  Session rep(sc, SessionOptions{false, back});
  for (int k = 0; k < 1000; ++k) rep.step();
  expect_same(rep.sim(), s.sim());

  // Reset: time 0, metrics cleared; the changed setting and the closed gate start the new
  // recording, which replays to the same states.
  s.set_script(false);
  s.reset();
  EXPECT_EQ(s.sim().time(), 0.0);
  EXPECT_EQ(s.steps(), 0u);
  EXPECT_EQ(s.summary().commands_applied, 0u);
  EXPECT_EQ(s.sim().config().governor.kappa, 0.8);  // still in force
  ASSERT_EQ(s.recorded().size(), 2u);
  EXPECT_EQ(format_command(s.recorded()[0]), "0,governor,kappa,0.8");
  EXPECT_EQ(format_command(s.recorded()[1]), "0,script,off");
  for (int k = 0; k < 1000; ++k) {
    if (k == 300) s.set_script(true);
    s.step();
  }
  // (The replayed inputs' own gate commands also apply again after the reset.)
  std::vector<TargetCommand> both = s.recorded();
  for (const TargetCommand& c : some_inputs()) both.push_back(c);
  Session again(sc, SessionOptions{true, both});
  for (int k = 0; k < 1000; ++k) again.step();
  expect_same(again.sim(), s.sim());
}

}  // namespace
}  // namespace derg::scenario
