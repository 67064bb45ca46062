// Headless runner: replay bit-identity, the step at which a command applies, CSV and summary
// content, input files, atomic outputs.
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/sim/simulation.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <sstream>

namespace derg::scenario {
namespace {

Scenario default_short(double duration) {
  Error err;
  Scenario sc = load_default_scenario(err);
  EXPECT_TRUE(err.ok()) << err.str();
  sc.duration = duration;
  return sc;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  return out;
}

TEST(Replay, RecordedCommandsReproduceTheLogBitForBit) {
  test::TempDir dir("replay");
  const Scenario sc = default_short(6.0);  // take-off and the first target change (t = 4 s)

  RunOptions a;
  a.out_dir = dir.file("a");
  a.record_inputs = dir.file("inputs.csv");
  RunSummary sa;
  ASSERT_EQ(run_scenario(sc, a, sa).message, "");
  EXPECT_EQ(sa.commands_applied, 8u);  // four take-offs and one formation of four

  Error le;
  const std::vector<TargetCommand> cmds = read_inputs(a.record_inputs, 4, le);
  ASSERT_TRUE(le.ok()) << le.str();
  ASSERT_EQ(cmds.size(), 8u);

  RunOptions b;
  b.out_dir = dir.file("b");
  b.use_script = false;
  b.inputs = cmds;
  RunSummary sb;
  ASSERT_EQ(run_scenario(sc, b, sb).message, "");
  const std::string la = test::read_file(dir.file("a/log.csv"));
  const std::string lb = test::read_file(dir.file("b/log.csv"));
  ASSERT_GT(la.size(), 1000u);
  EXPECT_TRUE(la == lb) << "replayed log differs from the recorded run";

  // The comparison can fail: dropping one command changes the log.
  RunOptions c = b;
  c.out_dir = dir.file("c");
  c.inputs.pop_back();
  RunSummary scs;
  ASSERT_EQ(run_scenario(sc, c, scs).message, "");
  EXPECT_FALSE(la == test::read_file(dir.file("c/log.csv")));
}

TEST(Replay, CommandAppliesAtFirstStepStartingAtOrAfterItsTime) {
  Error err;
  const Scenario sc = load_scenario_from_string("version: 1\nagents:\n  - {position: [0, 0, 1]}\n", "t.yaml", err);
  ASSERT_TRUE(err.ok()) << err.str();
  sim::Simulation sim(sc.sim);
  // dt = 2 ms: step k starts at 0.002 k. t = 0.0123 falls between steps 6 (0.012) and 7 (0.014).
  CommandQueue q({TargetCommand{0.0123, 0, Vec3(0.5, 0, 1)}, TargetCommand{0.016, 0, Vec3(0.7, 0, 1)}});
  std::vector<double> applied_at;
  for (int k = 0; k < 10; ++k) {
    if (q.apply_due(sim) > 0) applied_at.push_back(sim.time());
    sim.step();
    if (k <= 6) {
      EXPECT_EQ(sim.record().agents[0].r, Vec3(0, 0, 1)) << "step " << k;
    }
    if (k == 7) {
      EXPECT_EQ(sim.record().agents[0].r, Vec3(0.5, 0, 1));
    }
    if (k >= 8) {
      EXPECT_EQ(sim.record().agents[0].r, Vec3(0.7, 0, 1));
    }  // 0.016 = start of step 8
  }
  ASSERT_EQ(applied_at.size(), 2u);
  EXPECT_DOUBLE_EQ(applied_at[0], 0.014);
  EXPECT_DOUBLE_EQ(applied_at[1], 0.016);
}

TEST(Inputs, RecorderWritesReadableFileIncrementally) {
  test::TempDir dir("rec");
  InputRecorder rec;
  std::string err;
  ASSERT_EQ(rec.open(dir.file("in.csv")).message, "");
  ASSERT_EQ(rec.record(0.1, 2, Vec3(0.1, -0.2, 1.0 / 3.0)).message, "");
  // Flushed after each line: another reader sees it before close.
  EXPECT_NE(test::read_file(dir.file("in.csv")).find("0.1,2,0.1,-0.2,0.3333333333333333"), std::string::npos);
  ASSERT_EQ(rec.record(0.2, 0, Vec3(1, 2, 3)).message, "");
  err = rec.record(0.3, 0, Vec3(std::nan(""), 0, 0)).message;
  EXPECT_FALSE(err.empty());
  ASSERT_EQ(rec.close().message, "");
  EXPECT_EQ(rec.count(), 2u);
  Error le;
  const auto cmds = read_inputs(dir.file("in.csv"), 3, le);
  ASSERT_TRUE(le.ok()) << le.str();
  ASSERT_EQ(cmds.size(), 2u);
  EXPECT_EQ(cmds[0].r.z(), 1.0 / 3.0);  // exact round trip
  EXPECT_EQ(cmds[1].agent, 0);
}

TEST(Inputs, BadInputFilesNameLineColumnAndColumnName) {
  struct Case {
    std::string text;
    int line, column;
    std::string field, part;
  };
  const std::vector<Case> cases = {
      {"t,agent\n", 1, 1, "header", "header"},
      {"t_s,agent,x_m,y_m,z_m\n0.1,0,1,2\n", 2, 10, "z_m", "5 comma-separated"},
      {"t_s,agent,x_m,y_m,z_m\n0.1,0,1,abc,3\n", 2, 9, "y_m", "finite number"},
      {"t_s,agent,x_m,y_m,z_m\n0.1,7,1,2,3\n", 2, 5, "agent", "does not exist"},
      {"# c\nt_s,agent,x_m,y_m,z_m\n0.5,0,1,2,3\n0.4,0,1,2,3\n", 4, 1, "t_s", "must not decrease"},
      {"t_s,agent,x_m,y_m,z_m\nnan,0,1,2,3\n", 2, 1, "t_s", "finite"},
      {"", 0, 0, "header", "missing"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    Error e;
    const auto cmds = read_inputs_from_string(c.text, "in.csv", 4, e);
    EXPECT_TRUE(cmds.empty());
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.line, c.line) << e.str();
    EXPECT_EQ(e.column, c.column) << e.str();
    EXPECT_EQ(e.field, c.field) << e.str();
    EXPECT_NE(e.message.find(c.part), std::string::npos) << e.str();
  }
  Error e;
  read_inputs("/nonexistent/in.csv", 1, e);
  EXPECT_FALSE(e.ok());
}

TEST(RunOutputs, CsvAndSummaryContent) {
  test::TempDir dir("csv");
  Error le;
  const Scenario sc = load_scenario_from_string(R"(version: 1
name: step
duration: 4.0
agents:
  - {name: a, position: [0, 0, 1]}
  - {name: b, position: [1, 0, 1]}
targets:
  - agent: a
    waypoints: [{t: 0.2, p: [-0.3, 0, 1]}]
  - agent: b
    waypoints: [{t: 1.0, p: [9, 0, 1]}]
outputs: {log_rate: 25}
)",
                                                "step.yaml", le);
  ASSERT_TRUE(le.ok()) << le.str();
  RunOptions o;
  o.out_dir = dir.file("out");
  int progress_calls = 0;
  double last_progress = 0;
  o.progress = [&](double f) {
    ++progress_calls;
    EXPECT_GE(f, last_progress);
    last_progress = f;
  };
  RunSummary s;
  ASSERT_EQ(run_scenario(sc, o, s).message, "");
  EXPECT_DOUBLE_EQ(last_progress, 1.0);
  EXPECT_LE(progress_calls, 201);

  // CSV: header with SI units, 25 Hz x 4 s x 2 agents rows, every row as wide as the header.
  const std::vector<std::string> lines = split(test::read_file(dir.file("out/log.csv")), '\n');
  ASSERT_EQ(lines.size(), 1u + 100u * 2u);
  const std::vector<std::string> head = split(lines[0], ',');
  for (const char* col : {"t_s",
                          "agent",
                          "x_m",
                          "y_m",
                          "z_m",
                          "qw",
                          "qx",
                          "qy",
                          "qz",
                          "vref_x_m",
                          "r_x_m",
                          "dsm_thrust",
                          "dsm_walls",
                          "dsm_agents",
                          "dsm_active",
                          "f1_N",
                          "f4_N",
                          "nearest_m",
                          "wall_clearance_m",
                          "violation"})
    EXPECT_NE(std::find(head.begin(), head.end(), col), head.end()) << col;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    // nearest_m may be empty, so count separators rather than non-empty fields.
    EXPECT_EQ(std::count(lines[i].begin(), lines[i].end(), ','), std::count(lines[0].begin(), lines[0].end(), ','))
        << "row " << i;
  }
  const std::vector<std::string> r1 = split(lines[1], ',');
  EXPECT_DOUBLE_EQ(std::stod(r1[0]), 0.04);  // first logged step ends at 1/25 s
  EXPECT_EQ(r1[1], "0");
  const std::vector<std::string> last = split(lines.back(), ',');
  EXPECT_NEAR(std::stod(last[0]), 4.0, 1e-9);
  EXPECT_EQ(last[1], "1");
  const auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  EXPECT_EQ(std::stod(last[col("r_x_m")]), 9.0);           // target r as given (infeasible)
  EXPECT_LT(std::stod(last[col("vref_x_m")]), 2.0 - 0.1);  // applied reference stays in the room
  const double qw = std::stod(last[col("qw")]), qx = std::stod(last[col("qx")]), qy = std::stod(last[col("qy")]),
               qz = std::stod(last[col("qz")]);
  EXPECT_NEAR(qw * qw + qx * qx + qy * qy + qz * qz, 1.0, 1e-9);

  // Summary: violations, per-agent settling (a settles; b's target is outside the room).
  EXPECT_EQ(s.violations, 0u);
  ASSERT_EQ(s.per_agent.size(), 2u);
  ASSERT_EQ(s.per_agent[0].settles.size(), 1u);
  EXPECT_DOUBLE_EQ(s.per_agent[0].settles[0].t_change, 0.2);
  ASSERT_TRUE(s.per_agent[0].settles[0].time.has_value());
  EXPECT_GT(*s.per_agent[0].settles[0].time, 0.2);
  EXPECT_LT(*s.per_agent[0].settles[0].time, 3.5);
  ASSERT_EQ(s.per_agent[1].settles.size(), 1u);
  EXPECT_FALSE(s.per_agent[1].settles[0].time.has_value());
  EXPECT_GT(s.real_time_factor, 1.0);
  EXPECT_GT(s.gov_time_max, 0.0);
  const std::string js = test::read_file(dir.file("out/summary.json"));
  for (const char* key :
       {"\"violations\": 0", "\"min_separation_m\"", "\"min_wall_clearance_m\"", "\"settling_time_s\": null",
        "\"governor_time_mean_s\"", "\"governor_time_max_s\"", "\"real_time_factor\"", "\"per_agent\""})
    EXPECT_NE(js.find(key), std::string::npos) << key;
  // No temporary files are left.
  for (const auto& e : std::filesystem::directory_iterator(dir.file("out")))
    EXPECT_EQ(e.path().extension(), e.path().filename() == "log.csv" ? ".csv" : ".json") << e.path();
}

TEST(RunOutputs, UnwritableOutputFolderFailsCleanly) {
  test::TempDir dir("nowrite");
  dir.write("blocker", "a file where the output folder should be");
  RunOptions o;
  o.out_dir = dir.file("blocker");
  RunSummary s;
  std::string err = run_scenario(default_short(0.1), o, s).message;
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("blocker"), std::string::npos) << err;
}

}  // namespace
}  // namespace derg::scenario
