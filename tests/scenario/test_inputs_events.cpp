// Input files with operator actions besides targets: governor settings (on/off, DSM type,
// protocol, every numeric setting), land, emergency stop and arm. Format round trip, errors,
// and a run whose recording replays to the same final state bit for bit.
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/sim/simulation.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <unistd.h>

namespace derg::scenario {
namespace {

const char* kTwo = R"(version: 1
name: events
duration: 8.0
room: {min: [-2, -2, 0], max: [2, 2, 2.5]}
governor: {dsm: lyapunov, protocol: spheres}
agents:
  - {name: a, position: [-0.8, 0, 1]}
  - {name: b, position: [0.8, 0, 1]}
)";

TargetCommand target(double t, int a, const Vec3& r) { return TargetCommand{t, a, r}; }
TargetCommand action(double t, CommandKind k, int a) { return agent_command(t, k, a); }
TargetCommand gov(double t, const char* name, double v) { return governor_command(t, governor_setting_index(name), v); }

TEST(InputEvents, EveryKindFormatsAndReadsBackExactly) {
  const std::vector<TargetCommand> cmds = {
      target(0.5, 1, Vec3(0.1, -0.2, 1.0 / 3.0)),
      gov(0.6, "enabled", 0.0),
      gov(0.6, "enabled", 1.0),
      gov(0.7, "dsm", 2.0),
      gov(0.7, "protocol", 1.0),
      gov(0.8, "kappa", 0.8123456789012345),
      gov(0.8, "agent_xy_only", 1.0),
      gov(0.9, "sphere_radius", 0.25),
      action(1.0, CommandKind::Land, 0),
      action(1.1, CommandKind::EmergencyStop, 1),
      action(1.2, CommandKind::Arm, 1),
  };
  EXPECT_EQ(format_command(cmds[1]), "0.6,governor,enabled,false");
  EXPECT_EQ(format_command(cmds[3]), "0.7,governor,dsm,trajectory");
  EXPECT_EQ(format_command(cmds[4]), "0.7,governor,protocol,tubes");
  EXPECT_EQ(format_command(cmds[5]), "0.8,governor,kappa,0.8123456789012345");
  EXPECT_EQ(format_command(cmds[8]), "1,land,0");
  EXPECT_EQ(format_command(cmds[9]), "1.1,emergency_stop,1");
  EXPECT_EQ(format_command(cmds[10]), "1.2,arm,1");
  test::TempDir dir("ev");
  InputRecorder rec;
  ASSERT_EQ(rec.open(dir.file("in.csv")).message, "");
  for (const auto& c : cmds) ASSERT_EQ(rec.record(c).message, "");
  ASSERT_EQ(rec.close().message, "");
  EXPECT_EQ(test::read_file(dir.file("in.csv")).rfind("# derg inputs v2\n", 0), 0u);
  Error le;
  const auto back = read_inputs(dir.file("in.csv"), 2, le);
  ASSERT_TRUE(le.ok()) << le.str();
  ASSERT_EQ(back.size(), cmds.size());
  for (std::size_t i = 0; i < cmds.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(back[i].t, cmds[i].t);
    EXPECT_EQ(back[i].kind, cmds[i].kind);
    EXPECT_EQ(back[i].agent, cmds[i].agent);
    EXPECT_EQ(back[i].r, cmds[i].r);
    EXPECT_EQ(back[i].setting, cmds[i].setting);
    EXPECT_EQ(back[i].value, cmds[i].value);
  }
}

TEST(InputEvents, BadEventLinesNameLineColumnAndField) {
  struct Case {
    std::string line;
    int column;
    std::string field, part;
  };
  const std::vector<Case> cases = {
      {"0.1,governor,kapa,1", 14, "setting", "unknown governor setting 'kapa'"},
      {"0.1,governor,dsm,fast", 18, "value", "lyapunov, optimal_lyapunov, trajectory, invariance"},
      {"0.1,governor,enabled,yes", 22, "value", "true or false"},
      {"0.1,governor,kappa,abc", 20, "value", "finite number"},
      {"0.1,governor,kappa", 5, "governor", "t_s,governor,SETTING,VALUE"},
      {"0.1,land,9", 10, "agent", "does not exist"},
      {"0.1,arm", 5, "arm", "t_s,arm,AGENT"},
      {"0.1,jump,0", 5, "agent", "one of governor, land, emergency_stop, arm"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    Error e;
    const auto cmds = read_inputs_from_string("t_s,agent,x_m,y_m,z_m\n" + c.line + "\n", "in.csv", 4, e);
    EXPECT_TRUE(cmds.empty());
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.line, 2) << e.str();
    EXPECT_EQ(e.column, c.column) << e.str();
    EXPECT_EQ(e.field, c.field) << e.str();
    EXPECT_NE(e.message.find(c.part), std::string::npos) << e.str();
  }
}

TEST(InputEvents, ApplyCommandChangesTheSimulationAndRefusesInvalidSettings) {
  Error le;
  const Scenario sc = load_scenario_from_string(kTwo, "events.yaml", le);
  ASSERT_TRUE(le.ok()) << le.str();
  sim::Simulation s(sc.sim);
  std::string err;
  ASSERT_EQ(apply_command(s, gov(0, "dsm", 1.0)).message, "");
  EXPECT_EQ(s.config().governor.dsm, governor::DsmType::OptimalLyapunov);
  ASSERT_EQ(apply_command(s, gov(0, "zeta_a", 0.45)).message, "");
  EXPECT_EQ(s.config().governor.zeta_a, 0.45);
  ASSERT_EQ(apply_command(s, gov(0, "enabled", 0.0)).message, "");
  EXPECT_FALSE(s.config().use_governor);
  // δ_w above ζ_w is refused by the governor; the configuration is kept.
  err = apply_command(s, gov(0, "delta_w", 0.5)).message;
  EXPECT_FALSE(err.empty());
  EXPECT_NE(err.find("delta_w"), std::string::npos) << err;
  EXPECT_EQ(s.config().governor.delta_w, sc.sim.governor.delta_w);
  err = apply_command(s, gov(0, "dsm", 4.0)).message;
  EXPECT_FALSE(err.empty());
  err = apply_command(s, action(0, CommandKind::Land, 5)).message;
  EXPECT_FALSE(err.empty());
  ASSERT_EQ(apply_command(s, action(0, CommandKind::EmergencyStop, 1)).message, "");
  EXPECT_EQ(s.mode(1), sim::FlightMode::Disarmed);
  // governor_changes lists exactly the settings that differ, in table order.
  governor::GovernorConfig g = s.config().governor;
  g.kappa = 0.9;
  g.protocol = governor::Protocol::Tubes;
  const auto ch = governor_changes(1.0, s.config(), false, g, true);
  ASSERT_EQ(ch.size(), 3u);
  EXPECT_EQ(std::string(kGovernorSettings[ch[0].setting]), "enabled");
  EXPECT_EQ(std::string(kGovernorSettings[ch[1].setting]), "protocol");
  EXPECT_EQ(std::string(kGovernorSettings[ch[2].setting]), "kappa");
  EXPECT_EQ(ch[2].value, 0.9);
}

// A run with targets, governor changes mid-flight, a landing, an emergency stop and a take-off,
// recorded with --record-inputs, replays from the file to the same final state bit for bit.
TEST(InputEvents, RecordedRunWithGovernorChangesReplaysBitIdentically) {
  test::TempDir dir("evrun");
  Error le;
  const Scenario sc = load_scenario_from_string(kTwo, "events.yaml", le);
  ASSERT_TRUE(le.ok()) << le.str();
  const std::vector<TargetCommand> session = {
      target(0.2, 0, Vec3(0.9, 0.1, 1.2)),  // the two drones swap
      target(0.2, 1, Vec3(-0.9, 0.0, 1.0)),
      gov(0.9, "kappa", 0.9),
      gov(1.3, "dsm", 2.0),  // trajectory DSM mid-flight
      gov(1.7, "protocol", 1.0),
      gov(2.1, "zeta_a", 0.4),
      gov(2.5, "enabled", 0.0),  // direct mode for a while
      target(2.6, 0, Vec3(0.5, 0.5, 1.0)),
      gov(3.0, "enabled", 1.0),
      gov(3.2, "dsm", 1.0),
      action(3.5, CommandKind::Land, 1),
      action(4.0, CommandKind::EmergencyStop, 0),
      action(6.0, CommandKind::Arm, 0),
      target(6.0, 0, Vec3(0.0, 0.5, 0.8)),
  };
  struct Final {
    std::vector<model::QuadState> x;
    std::vector<Vec3> r;
    governor::GovernorConfig g;
    bool on = false;
    std::vector<sim::FlightMode> modes;
  };
  auto grab = [](Final& f) {
    return [&f](const sim::Simulation& s) {
      f.x = s.states();
      f.r = s.targets();
      f.g = s.config().governor;
      f.on = s.config().use_governor;
      for (int i = 0; i < s.num_agents(); ++i) f.modes.push_back(s.mode(i));
    };
  };
  Final fa, fb, fc;
  RunOptions a;
  a.inputs = session;
  a.record_inputs = dir.file("rec.csv");
  a.on_finish = grab(fa);
  RunSummary sa;
  ASSERT_EQ(run_scenario(sc, a, sa).message, "");
  EXPECT_EQ(sa.commands_applied, session.size());
  EXPECT_EQ(fa.g.dsm, governor::DsmType::OptimalLyapunov);
  EXPECT_EQ(fa.g.protocol, governor::Protocol::Tubes);
  EXPECT_EQ(fa.g.kappa, 0.9);
  EXPECT_TRUE(fa.on);
  EXPECT_EQ(fa.modes[1], sim::FlightMode::Disarmed);  // landed
  EXPECT_TRUE(fa.x[1].landed);
  EXPECT_EQ(fa.modes[0], sim::FlightMode::Flying);  // stopped, then took off again
  EXPECT_GT(fa.x[0].p.z(), 0.5);

  const auto rec = read_inputs(a.record_inputs, 2, le);
  ASSERT_TRUE(le.ok()) << le.str();
  ASSERT_EQ(rec.size(), session.size());
  RunOptions b;
  b.inputs = rec;
  b.on_finish = grab(fb);
  RunSummary sb;
  ASSERT_EQ(run_scenario(sc, b, sb).message, "");
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(fb.x[i].p, fa.x[i].p);
    EXPECT_EQ(fb.x[i].v, fa.x[i].v);
    EXPECT_EQ(fb.x[i].q.coeffs(), fa.x[i].q.coeffs());
    EXPECT_EQ(fb.x[i].f, fa.x[i].f);
    EXPECT_EQ(fb.r[i], fa.r[i]);
    EXPECT_EQ(fb.modes[i], fa.modes[i]);
  }
  EXPECT_EQ(sb.violations, sa.violations);

  // The comparison can fail: without the governor changes the end state differs.
  RunOptions c;
  for (const auto& cmd : rec)
    if (cmd.kind != CommandKind::Governor) c.inputs.push_back(cmd);
  c.on_finish = grab(fc);
  RunSummary scs;
  ASSERT_EQ(run_scenario(sc, c, scs).message, "");
  EXPECT_NE(fc.x[0].p, fa.x[0].p);
}

// `script,off` / `script,on` (the GUI's "scenario's scripted targets" box): the script is not
// applied while off, and its backlog is applied at once when it comes back on.
TEST(InputEvents, ScriptOffAndOnGateTheScenarioScript) {
  const std::string yaml = std::string(kTwo) + R"(targets:
  - agent: a
    waypoints:
      - {t: 0.5, p: [-0.8, 1.0, 1.0]}
      - {t: 2.0, p: [-0.8, -1.0, 1.0]}
)";
  Error le;
  const Scenario sc = load_scenario_from_string(yaml, "script.yaml", le);
  ASSERT_TRUE(le.ok()) << le.str();
  const TargetCommand off = script_command(1.0, false), on = script_command(5.0, true);
  EXPECT_EQ(format_command(off), "1,script,off");
  EXPECT_EQ(format_command(on), "5,script,on");
  const auto back =
      read_inputs_from_string(std::string("t_s,agent,x_m,y_m,z_m\n") + format_command(off) + "\n", "x.csv", 2, le);
  ASSERT_TRUE(le.ok()) << le.str();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].kind, CommandKind::Script);
  EXPECT_EQ(back[0].value, 0.0);
  read_inputs_from_string("t_s,agent,x_m,y_m,z_m\n1,script,maybe\n", "x.csv", 2, le);
  EXPECT_FALSE(le.ok());
  EXPECT_NE(le.str().find("script"), std::string::npos) << le.str();

  auto final_target = [&](std::vector<TargetCommand> in, double duration) {
    Scenario s2 = sc;
    s2.duration = duration;
    RunOptions o;
    o.inputs = std::move(in);
    Vec3 r = Vec3::Zero();
    o.on_finish = [&r](const sim::Simulation& s) { r = s.targets()[0]; };
    RunSummary sum;
    EXPECT_EQ(run_scenario(s2, o, sum).message, "");
    return r;
  };
  EXPECT_EQ(final_target({}, 4.0), Vec3(-0.8, -1.0, 1.0));         // the whole script
  EXPECT_EQ(final_target({off}, 4.0), Vec3(-0.8, 1.0, 1.0));       // the 2 s waypoint is skipped
  EXPECT_EQ(final_target({off, on}, 6.0), Vec3(-0.8, -1.0, 1.0));  // its backlog applies at 5 s
}

}  // namespace
}  // namespace derg::scenario
