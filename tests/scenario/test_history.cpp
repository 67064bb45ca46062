// Session snapshots and the history ring (core/scenario/history.h, docs/history.md): a session
// resumed from a past instant continues bit for bit as the run that was never paused, its
// recording forgets the commands given after that instant, and the saved recording replays the
// flight finally flown through the path `derg run SCENARIO --inputs FILE` takes.
#include "core/scenario/history.h"
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/scenario/session.h"
#include "tests/sim/record_bytes.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace derg::scenario {
namespace {

constexpr const char* kScenario = R"(version: 1
name: history
agents:
  - {name: a, position: [-0.8, 0.0, 1.0]}
  - {name: b, position: [0.8, 0.0, 1.0]}
  - {name: c, position: [0.0, 0.9, 1.2]}
  - {name: d, position: [0.0, -0.9, 0.8]}
targets:
  - agent: a
    waypoints:
      - {t: 0.3, p: [0.8, 0.1, 1.0]}
      - {t: 1.6, p: [0.6, -0.5, 1.2]}
  - agent: b
    waypoints:
      - {t: 0.5, p: [-0.8, -0.1, 1.0]}
)";

Scenario load() {
  Error le;
  Scenario sc = load_scenario_from_string(kScenario, "history.yaml", le);
  EXPECT_TRUE(le.ok()) << le.str();
  sc.sim.channel.loss = 0.25;  // the channel's memory and kept copies are part of the state
  sc.sim.channel.delay = 0.004;
  sc.sim.noise.position_std = 0.001;
  sc.duration = 2.4;
  return sc;
}

constexpr std::uint64_t kSteps = 1200;  // 2.4 s

// The operator of the flight finally flown: commands before step k.
void operate(Session& s, std::uint64_t k) {
  auto ok = [&](const Error& e) { ASSERT_EQ(e.message, ""); };
  if (k == 100) ok(s.command(TargetCommand{0.0, 2, Vec3(0.2, -0.7, 1.3)}));
  if (k == 350) ok(s.command(governor_command(0.0, governor_setting_index("dsm"), 1.0)));
  if (k == 420) s.set_script(false);
  if (k == 505) ok(s.command(TargetCommand{0.0, 3, Vec3(0.1, 0.8, 1.1)}));
  if (k == 600) ok(s.command(agent_command(0.0, CommandKind::Land, 1)));
  if (k == 700) s.set_script(true);
  if (k == 903) ok(s.command(governor_command(0.0, governor_setting_index("kappa"), 0.7)));
  if (k == 1000) ok(s.command(agent_command(0.0, CommandKind::Arm, 1)));
  if (k == 1001) ok(s.command(TargetCommand{0.0, 1, Vec3(0.5, 0.5, 1.0)}));
}

// Another operator: the future that is scrubbed away.
void operate_otherwise(Session& s, std::uint64_t k) {
  if (k % 37 == 0) {
    ASSERT_EQ(s.command(TargetCommand{0.0, static_cast<int>(k % 4), Vec3(0.0, 0.0, 1.8)}).message, "");
  }
  if (k == 640) {
    ASSERT_EQ(s.command(agent_command(0.0, CommandKind::EmergencyStop, 2)).message, "");
  }
  if (k == 700) s.set_script(false);
  if (k == 720) {
    ASSERT_EQ(s.command(governor_command(0.0, governor_setting_index("enabled"), 0.0)).message, "");
  }
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void expect_same_summary(const RunSummary& x, const RunSummary& y) {
  EXPECT_EQ(x.steps, y.steps);
  EXPECT_EQ(x.violations, y.violations);
  EXPECT_EQ(x.min_separation, y.min_separation);
  EXPECT_EQ(x.min_clearance, y.min_clearance);
  EXPECT_EQ(x.commands_applied, y.commands_applied);
  EXPECT_EQ(x.stalls, y.stalls);
  ASSERT_EQ(x.per_agent.size(), y.per_agent.size());
  for (std::size_t i = 0; i < x.per_agent.size(); ++i) {
    EXPECT_EQ(x.per_agent[i].min_separation, y.per_agent[i].min_separation) << "agent " << i;
    ASSERT_EQ(x.per_agent[i].settles.size(), y.per_agent[i].settles.size()) << "agent " << i;
    for (std::size_t k = 0; k < x.per_agent[i].settles.size(); ++k) {
      EXPECT_EQ(x.per_agent[i].settles[k].t_change, y.per_agent[i].settles[k].t_change);
      EXPECT_EQ(x.per_agent[i].settles[k].time, y.per_agent[i].settles[k].time);
    }
  }
}

TEST(History, ResumedSessionContinuesBitForBitAndItsRecordingReplaysTheFinalFlight) {
  const Scenario sc = load();
  test::TempDir dir("history");
  // A: flown straight through, recording.
  Session a(sc);
  InputRecorder rec_a;
  ASSERT_EQ(rec_a.open(dir.file("a.csv")).message, "");
  a.set_recorder(&rec_a);
  std::vector<std::vector<unsigned char>> flown(kSteps);
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    operate(a, k);
    a.step();
    flown[k] = test::record_bytes(a.sim().record());
  }
  ASSERT_EQ(rec_a.close().message, "");

  // B: the same operator to T0 = 1.0 s, another one up to T1 = 1.9 s (paused there), then back
  // to T0 through the history and the first operator again to the end.
  Session b(sc);
  InputRecorder rec_b;
  ASSERT_EQ(rec_b.open(dir.file("b.csv")).message, "");
  b.set_recorder(&rec_b);
  Error made_h;
  std::unique_ptr<History> hp = History::create(HistoryConfig{}, sc.sim.control_rate, sc.outputs.log_rate, made_h);
  ASSERT_TRUE(hp) << made_h.message;
  History& h = *hp;
  EXPECT_EQ(h.every(), 10u);  // 500 Hz control, 50 Hz log
  EXPECT_GE(h.capacity(), 3001u);
  h.capture(b);  // time 0
  constexpr std::uint64_t kT0 = 500, kT1 = 950;
  for (std::uint64_t k = 0; k < kT1; ++k) {
    if (k < kT0) operate(b, k);
    else operate_otherwise(b, k);
    b.step();
    h.observe(b);
  }
  ASSERT_EQ(h.size(), kT1 / 10 + 1);
  ASSERT_NE(test::record_bytes(b.sim().record()), flown[kT1 - 1]) << "the scrubbed-away future must differ";
  const std::size_t k0 = h.index_at(1.0);
  ASSERT_EQ(h.step(k0), kT0);
  EXPECT_EQ(test::record_bytes(h.record(k0)), flown[kT0 - 1]);  // the past as it was drawn
  EXPECT_EQ(test::record_bytes(h.record(k0 - 20)), flown[kT0 - 201]);
  std::string warning;
  ASSERT_EQ(h.resume(k0, b, warning).message, "");
  EXPECT_EQ(warning, "");
  EXPECT_EQ(h.size(), k0 + 1);  // the newer entries are gone
  EXPECT_EQ(b.sim().step_count(), kT0);
  for (std::uint64_t k = kT0; k < kSteps; ++k) {
    operate(b, k);
    b.step();
    h.observe(b);
    ASSERT_EQ(test::record_bytes(b.sim().record()), flown[k]) << "step " << k;
  }
  ASSERT_EQ(rec_b.close().message, "");
  expect_same_summary(b.summary(), a.summary());
  // The recordings: operator commands and the recorder's file hold the final flight only.
  ASSERT_EQ(b.recorded().size(), a.recorded().size());
  for (std::size_t i = 0; i < a.recorded().size(); ++i)
    EXPECT_EQ(format_command(b.recorded()[i]), format_command(a.recorded()[i]));
  EXPECT_EQ(read_file(dir.file("b.csv")), read_file(dir.file("a.csv")));

  // The saved recording (as the GUI saves it) replayed as `derg run SCENARIO --inputs FILE` does.
  {
    InputRecorder save;
    ASSERT_EQ(save.open(dir.file("saved.csv")).message, "");
    for (const TargetCommand& c : b.recorded()) ASSERT_EQ(save.record(c).message, "");
    ASSERT_EQ(save.close().message, "");
  }
  Error le;
  RunOptions o;
  o.inputs = read_inputs(dir.file("saved.csv"), static_cast<int>(sc.sim.agents.size()), le);
  ASSERT_TRUE(le.ok()) << le.str();
  ASSERT_EQ(o.inputs.size(), a.recorded().size());
  std::vector<std::vector<unsigned char>> replayed;
  o.frame_fps = sc.sim.control_rate;  // a frame after every step
  o.on_frame = [&](const sim::Simulation& s) {
    if (s.step_count() > 0) replayed.push_back(test::record_bytes(s.record()));
    return Error{};
  };
  RunSummary sum;
  ASSERT_EQ(run_scenario(sc, o, sum).message, "");
  ASSERT_EQ(replayed.size(), flown.size());
  for (std::size_t k = 0; k < flown.size(); ++k) ASSERT_EQ(replayed[k], flown[k]) << "step " << k;

  // And the whole flown record was compared: B's discarded commands changed the flight.
  Session bare(sc);
  for (std::uint64_t k = 0; k < kSteps; ++k) bare.step();
  EXPECT_NE(test::record_bytes(bare.sim().record()), flown.back());
}

TEST(History, RingKeepsTheNewestEntriesWithinItsSpanAndMemoryCap) {
  const Scenario sc = load();
  Session s(sc);
  HistoryConfig cfg;
  cfg.seconds = 0.5;
  cfg.rate = 100.0;  // every 5 steps
  Error made_h;
  std::unique_ptr<History> hp = History::create(cfg, sc.sim.control_rate, sc.outputs.log_rate, made_h);
  ASSERT_TRUE(hp) << made_h.message;
  History& h = *hp;
  EXPECT_EQ(h.every(), 5u);
  EXPECT_EQ(h.capacity(), 51u);
  for (int k = 0; k < 600; ++k) {
    s.step();
    h.observe(s);
  }
  ASSERT_EQ(h.size(), 51u);
  EXPECT_EQ(h.step(h.size() - 1), 600u);
  EXPECT_EQ(h.step(0), 350u);
  for (std::size_t k = 1; k < h.size(); ++k) EXPECT_EQ(h.step(k), h.step(k - 1) + 5);
  EXPECT_EQ(h.index_at(0.0), 0u);
  EXPECT_EQ(h.index_at(1.0), 30u);    // step 500
  EXPECT_EQ(h.index_at(1.009), 30u);  // the newest at or before
  EXPECT_GT(h.bytes(), 51 * 4 * sizeof(sim::AgentRecord));
  // A capture between entries replaces nothing; one at an entry's step replaces it.
  s.step();
  h.capture(s);
  EXPECT_EQ(h.size(), 51u);
  EXPECT_EQ(h.step(h.size() - 1), 601u);

  // The memory cap shortens the span.
  HistoryConfig small;
  small.max_bytes = std::size_t{1} << 20;
  small.seconds = 3600.0;
  std::unique_ptr<History> cp = History::create(small, sc.sim.control_rate, sc.outputs.log_rate, made_h);
  ASSERT_TRUE(cp) << made_h.message;
  History& c = *cp;
  c.capture(s);
  EXPECT_LT(c.capacity(), 180001u);
  EXPECT_LE(c.capacity() * c.at(0).bytes(), small.max_bytes);
}

// The memory docs/history.md states: the default scenario's history, per second kept.
TEST(History, DefaultScenarioMemoryPerSecond) {
  Error le;
  const Scenario sc = load_default_scenario(le);
  ASSERT_TRUE(le.ok()) << le.str();
  Session s(sc);
  Error made_h;
  std::unique_ptr<History> hp = History::create(HistoryConfig{}, sc.sim.control_rate, sc.outputs.log_rate, made_h);
  ASSERT_TRUE(hp) << made_h.message;
  History& h = *hp;
  h.capture(s);
  while (s.sim().time() < 10.0 - 1e-9) {
    s.step();
    h.observe(s);
  }
  ASSERT_EQ(h.size(), 501u);
  const double per_second = static_cast<double>(h.bytes()) / (h.time(h.size() - 1) - h.time(0));
  const double per_entry = static_cast<double>(h.bytes()) / static_cast<double>(h.size());
  std::printf(
      "default scenario (%d agents): %.0f bytes per entry, %.1f KiB per simulated second, %.1f MiB for %zu "
      "entries (%.0f s)\n",
      s.sim().num_agents(), per_entry, per_second / 1024.0, per_second * 60.0 / (1024.0 * 1024.0), h.capacity(),
      HistoryConfig{}.seconds);
  // Each entry holds at least the step record of every agent, and not much more than that.
  const double record = static_cast<double>(s.sim().num_agents() * sizeof(sim::AgentRecord));
  EXPECT_GT(per_entry, record);
  EXPECT_LT(per_entry, 4.0 * record + 16384.0);
}

TEST(History, BadConfigurationAndForeignSnapshotsAreRefusedWithAMessage) {
  const Scenario sc = load();
  HistoryConfig bad;
  bad.seconds = -1.0;
  Error made;
  EXPECT_EQ(History::create(bad, 500.0, 50.0, made), nullptr);
  EXPECT_NE(made.message.find("history.seconds"), std::string::npos) << made.message;
  bad = HistoryConfig{};
  bad.rate = 1000.0;
  EXPECT_NE(bad.validate(500.0).message.find("history.rate"), std::string::npos);
  bad = HistoryConfig{};
  bad.max_bytes = 10;
  EXPECT_NE(bad.validate(500.0).message.find("history.max_bytes"), std::string::npos);

  // A snapshot of a future the session has left (after a resume to an earlier instant and new
  // commands) is refused, the session unchanged.
  Session s(sc);
  Error made_h;
  std::unique_ptr<History> hp = History::create(HistoryConfig{}, sc.sim.control_rate, sc.outputs.log_rate, made_h);
  ASSERT_TRUE(hp) << made_h.message;
  History& h = *hp;
  for (int k = 0; k < 300; ++k) {
    if (k == 150) {
      ASSERT_EQ(s.command(TargetCommand{0.0, 0, Vec3(0.0, 0.0, 1.5)}).message, "");
    }
    s.step();
    h.observe(s);
  }
  SessionSnapshot future;
  s.save(future);
  std::string warning;
  ASSERT_EQ(h.resume(h.index_at(0.2), s, warning).message, "");
  EXPECT_TRUE(s.recorded().empty());
  ASSERT_EQ(s.command(TargetCommand{0.0, 1, Vec3(0.0, 0.5, 1.5)}).message, "");
  const Vec3 p = s.sim().states()[0].p;
  const Error refused = s.restore(future, warning);
  EXPECT_NE(refused.message.find("timeline"), std::string::npos) << refused.message;
  EXPECT_EQ(s.sim().states()[0].p, p);
  EXPECT_EQ(s.recorded().size(), 1u);
  const Error none = h.resume(h.size(), s, warning);
  EXPECT_NE(none.message.find("no entry"), std::string::npos) << none.message;
}

}  // namespace
}  // namespace derg::scenario
