// Scenario loader: every field reaches the configuration; every kind of error names
// file:line:column, the YAML path and what was expected.
#include "core/scenario/loader.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <unistd.h>

namespace derg::scenario {
namespace {

Scenario load_ok(const std::string& text, const std::string& base_dir = {}) {
  Error err;
  Scenario sc = load_scenario_from_string(text, "test.yaml", err, base_dir);
  EXPECT_TRUE(err.ok()) << err.str();
  return sc;
}

Error load_err(const std::string& text, const std::string& base_dir = {}) {
  Error err;
  load_scenario_from_string(text, "test.yaml", err, base_dir);
  EXPECT_FALSE(err.ok()) << "expected an error for:\n" << text;
  return err;
}

const char* kMinimal = R"(version: 1
agents:
  - {name: a, position: [0, 0, 1]}
)";

TEST(ScenarioLoader, MinimalUsesDefaults) {
  const Scenario sc = load_ok(kMinimal);
  const sim::SimConfig def;
  ASSERT_EQ(sc.sim.agents.size(), 1u);
  EXPECT_EQ(sc.sim.agents[0].name, "a");
  EXPECT_EQ(sc.sim.agents[0].p0, Vec3(0, 0, 1));
  EXPECT_FALSE(sc.sim.agents[0].landed);
  EXPECT_EQ(sc.sim.agent_radius, def.agent_radius);
  EXPECT_EQ(sc.sim.control_rate, def.control_rate);
  EXPECT_EQ(sc.sim.governor.kappa, governor::GovernorConfig{}.kappa);
  EXPECT_EQ(sc.duration, 10.0);
  EXPECT_EQ(sc.outputs.log_rate, 50.0);
  EXPECT_TRUE(sc.script.empty());
  EXPECT_EQ(sc.name, "test");
}

TEST(ScenarioLoader, EveryFieldIsRead) {
  const std::string text = R"(version: 1
name: full
description: every field
duration: 12.5
seed: 77
room: {min: [-3, -2.5, 0.1], max: [3, 2.5, 3.1]}
obstacles:
  - {type: cylinder, x: 1.5, y: -1.0, radius: 0.25}
  - {x: -1.5, y: 1.0, radius: 0.3}
agent_radius: 0.09
rates: {physics: 2000, control: 250}
noise: {position_std: 0.001, velocity_std: 0.002}
channel: {range: 3.5, delay: 0.004, loss: 0.1, timeout: 0.2}
vehicle: {mass: 0.031, arm_length: 0.047, inertia: [1.7e-5, 1.8e-5, 3.0e-5], f_min: 0.001,
          f_max: 0.14, thrust_to_torque: 0.006, motor_tau: 0.02, body_radius: 0.065, gravity: 9.8}
controller: {kp_xy: 8, kp_z: 9, kd_xy: 4.5, kd_z: 5, kR: [0.011, 0.012, 0.005],
             kw: [0.0007, 0.0008, 0.0006], yaw: 0.1}
governor:
  enabled: false
  dsm: trajectory
  protocol: spheres
  kappa: 1.2
  rho_max: 2.0
  dsm_length: 0.2
  epsilon: 0.4
  lyap_decay: 0.3
  motor_torque_reserve: 0.01
  eta: 0.05
  zeta_w: 0.5
  delta_w: 0.05
  zeta_o: 0.6
  delta_o: 0.06
  alpha_o: 0.2
  zeta_a: 0.45
  delta_a: 0.02
  alpha_a: 0.1
  sphere_radius: 0.25
  tube_radius_max: 0.35
  agent_xy_only: true
  agent_z_scale: 2.0
  pred_horizon: 1.5
  pred_dt: 0.005
  neighbour_timeout: 0.3
  neighbour_growth: 3.0
  model_margin_auto: false
  model_margin: 0.07
agents:
  - {name: one, position: [0, 0, 1], yaw: 0.5}
  - {name: two, position: [1, 0, 0], landed: true, vehicle: {mass: 0.033}}
takeoff: {height: 0.7, time: 0.5, enabled: true}
targets:
  - agent: one
    waypoints:
      - {t: 1.0, p: [0.5, 0.5, 1.0]}
      - {t: 2.0, p: [9, 0, 1]}
  - agent: 1
    waypoints:
      - {t: 3.0, p: [1, 1, 1]}
formations:
  - {t: 4.0, points: [[0, 1, 1], [0, -1, 1]]}
  - {t: 5.0, offset: [1, 0, 0.5], scale: 2, points: [[0, 0.5, 0.25], [0, -0.5, 0.25]]}
outputs: {log_rate: 25, settle_tolerance: 0.1, log_csv: false}
)";
  const Scenario sc = load_ok(text);
  EXPECT_EQ(sc.name, "full");
  EXPECT_EQ(sc.description, "every field");
  EXPECT_EQ(sc.duration, 12.5);
  EXPECT_EQ(sc.sim.seed, 77u);
  EXPECT_EQ(sc.sim.world.room.min, Vec3(-3, -2.5, 0.1));
  EXPECT_EQ(sc.sim.world.room.max, Vec3(3, 2.5, 3.1));
  ASSERT_EQ(sc.sim.world.cylinders.size(), 2u);
  EXPECT_EQ(sc.sim.world.cylinders[0].x, 1.5);
  EXPECT_EQ(sc.sim.world.cylinders[0].y, -1.0);
  EXPECT_EQ(sc.sim.world.cylinders[1].radius, 0.3);
  EXPECT_EQ(sc.sim.agent_radius, 0.09);
  EXPECT_EQ(sc.sim.physics_rate, 2000.0);
  EXPECT_EQ(sc.sim.control_rate, 250.0);
  EXPECT_EQ(sc.sim.noise.position_std, 0.001);
  EXPECT_EQ(sc.sim.noise.velocity_std, 0.002);
  EXPECT_EQ(sc.sim.channel.range, 3.5);
  EXPECT_EQ(sc.sim.channel.delay, 0.004);
  EXPECT_EQ(sc.sim.channel.loss, 0.1);
  EXPECT_EQ(sc.sim.channel.timeout, 0.2);
  const model::VehicleParams& p = sc.sim.agents[0].params;
  EXPECT_EQ(p.mass, 0.031);
  EXPECT_EQ(p.arm_length, 0.047);
  EXPECT_EQ(p.inertia, Vec3(1.7e-5, 1.8e-5, 3.0e-5));
  EXPECT_EQ(p.f_min, 0.001);
  EXPECT_EQ(p.f_max, 0.14);
  EXPECT_EQ(p.thrust_to_torque, 0.006);
  EXPECT_EQ(p.motor_tau, 0.02);
  EXPECT_EQ(p.body_radius, 0.065);
  EXPECT_EQ(p.gravity, 9.8);
  EXPECT_EQ(sc.sim.agents[1].params.mass, 0.033);  // per-agent override
  EXPECT_EQ(sc.sim.agents[1].params.f_max, 0.14);  // the rest from vehicle:
  const control::LeeGains& g = sc.sim.gains;
  EXPECT_EQ(g.kp_xy, 8);
  EXPECT_EQ(g.kp_z, 9);
  EXPECT_EQ(g.kd_xy, 4.5);
  EXPECT_EQ(g.kd_z, 5);
  EXPECT_EQ(g.kR, Vec3(0.011, 0.012, 0.005));
  EXPECT_EQ(g.kw, Vec3(0.0007, 0.0008, 0.0006));
  EXPECT_EQ(g.yaw, 0.1);
  const governor::GovernorConfig& gv = sc.sim.governor;
  EXPECT_FALSE(sc.sim.use_governor);
  EXPECT_EQ(gv.dsm, governor::DsmType::Trajectory);
  EXPECT_EQ(gv.protocol, governor::Protocol::Spheres);
  EXPECT_EQ(gv.kappa, 1.2);
  EXPECT_EQ(gv.rho_max, 2.0);
  EXPECT_EQ(gv.dsm_length, 0.2);
  EXPECT_EQ(gv.epsilon, 0.4);
  EXPECT_EQ(gv.lyap_decay, 0.3);
  EXPECT_EQ(gv.motor_torque_reserve, 0.01);
  EXPECT_EQ(gv.eta, 0.05);
  EXPECT_EQ(gv.zeta_w, 0.5);
  EXPECT_EQ(gv.delta_w, 0.05);
  EXPECT_EQ(gv.zeta_o, 0.6);
  EXPECT_EQ(gv.delta_o, 0.06);
  EXPECT_EQ(gv.alpha_o, 0.2);
  EXPECT_EQ(gv.zeta_a, 0.45);
  EXPECT_EQ(gv.delta_a, 0.02);
  EXPECT_EQ(gv.alpha_a, 0.1);
  EXPECT_EQ(gv.sphere_radius, 0.25);
  EXPECT_EQ(gv.tube_radius_max, 0.35);
  EXPECT_TRUE(gv.agent_xy_only);
  EXPECT_EQ(gv.agent_z_scale, 2.0);
  EXPECT_EQ(gv.pred_horizon, 1.5);
  EXPECT_EQ(gv.pred_dt, 0.005);
  EXPECT_EQ(gv.neighbour_timeout, 0.3);
  EXPECT_EQ(gv.neighbour_growth, 3.0);
  EXPECT_FALSE(gv.model_margin_auto);
  EXPECT_EQ(gv.model_margin, 0.07);
  EXPECT_EQ(sc.sim.agents[0].yaw0, 0.5);
  EXPECT_TRUE(sc.sim.agents[1].landed);
  EXPECT_EQ(sc.takeoff.height, 0.7);
  EXPECT_EQ(sc.takeoff.time, 0.5);
  EXPECT_EQ(sc.outputs.log_rate, 25.0);
  EXPECT_EQ(sc.outputs.settle_tolerance, 0.1);
  EXPECT_FALSE(sc.outputs.log_csv);

  // Script: take-off of agent 1 at 0.5 (floor 0.1 + 0.7), waypoints, formations; sorted by t.
  ASSERT_EQ(sc.script.size(), 1u + 3u + 4u);
  EXPECT_EQ(sc.script[0].t, 0.5);
  EXPECT_EQ(sc.script[0].agent, 1);
  EXPECT_NEAR(sc.script[0].r.z(), 0.8, 1e-12);
  EXPECT_EQ(sc.script[0].r.x(), 1.0);
  EXPECT_EQ(sc.script[1].t, 1.0);
  EXPECT_EQ(sc.script[2].r, Vec3(9, 0, 1));  // infeasible targets are allowed
  EXPECT_EQ(sc.script[3].agent, 1);
  EXPECT_EQ(sc.script[6].t, 5.0);
  EXPECT_EQ(sc.script[6].r, Vec3(1, 1, 1));  // offset + scale · point
  EXPECT_EQ(sc.script[7].r, Vec3(1, -1, 1));
  for (std::size_t i = 1; i < sc.script.size(); ++i) EXPECT_LE(sc.script[i - 1].t, sc.script[i].t);
}

TEST(ScenarioLoader, ChannelTimeoutFeedsGovernorUnlessSet) {
  const Scenario sc = load_ok(std::string(kMinimal) + "channel: {timeout: 0.25}\n");
  EXPECT_EQ(sc.sim.governor.neighbour_timeout, 0.25);
}

TEST(ScenarioLoader, TakeoffSkippedWhenScriptCommandsAtStart) {
  const Scenario sc = load_ok(R"(version: 1
agents:
  - {name: a, position: [0, 0, 0], landed: true}
  - {name: b, position: [1, 0, 0], landed: true}
targets:
  - agent: a
    waypoints: [{t: 0, p: [0, 0, 1.5]}]
)");
  ASSERT_EQ(sc.script.size(), 2u);
  EXPECT_EQ(sc.script[0].agent, 0);
  EXPECT_EQ(sc.script[0].r, Vec3(0, 0, 1.5));  // the script's, not the take-off target
  EXPECT_EQ(sc.script[1].agent, 1);
  EXPECT_EQ(sc.script[1].r, Vec3(1, 0, 0.5));  // default take-off height 0.5 m
}

TEST(ScenarioLoader, EmbeddedDefaultLoadsAndMatchesAsset) {
  Error err;
  const Scenario sc = load_default_scenario(err);
  ASSERT_TRUE(err.ok()) << err.str();
  EXPECT_EQ(sc.sim.agents.size(), 4u);
  EXPECT_GT(sc.script.size(), 4u);
  EXPECT_EQ(std::string(default_scenario_text()), test::read_file(test::asset("default.yaml")));
}

// ---- errors ---------------------------------------------------------------------------------

struct ErrCase {
  const char* what;
  std::string text;
  int line, column;
  std::string field;
  std::string message_part;
};

TEST(ScenarioLoader, EveryErrorKindNamesPositionAndField) {
  const std::string head = "version: 1\nagents:\n  - {name: a, position: [0, 0, 1]}\n";
  const std::vector<ErrCase> cases = {
      {"unknown top field", head + "governr: {kappa: 1}\n", 4, 1, "governr", "unknown field"},
      {"unknown nested field", head + "governor:\n  kapa: 1\n", 5, 3, "governor.kapa", "kappa"},
      {"wrong type", head + "governor:\n  kappa: fast\n", 5, 10, "governor.kappa", "expected a number"},
      {"quoted number", head + "duration: \"5\"\n", 4, 11, "duration", "quoted"},
      {"out of range", head + "governor:\n  kappa: 50\n", 5, 10, "governor.kappa", "(0, 10]"},
      {"nan", head + "agent_radius: .nan\n", 4, 15, "agent_radius", "NaN"},
      {"inf", head + "duration: .inf\n", 4, 11, "duration", "infinity"},
      {"huge", head + "duration: 1e999\n", 4, 11, "duration", "too large"},
      {"duration cap", head + "duration: 1e7\n", 4, 11, "duration", "(0, 3600]"},
      {"bool", head + "governor: {enabled: maybe}\n", 4, 21, "governor.enabled", "true or false"},
      {"enum", head + "governor: {dsm: magic}\n", 4, 17, "governor.dsm", "optimal_lyapunov"},
      {"vec3 length", head + "room: {min: [0, 0]}\n", 4, 13, "room.min", "three numbers"},
      {"duplicate key", head + "duration: 5\nduration: 6\n", 5, 1, "duration", "duplicate"},
      {"version", "version: 2\nagents: []\n", 1, 10, "version", "unsupported version"},
      {"no version", "agents:\n  - {position: [0, 0, 1]}\n", 1, 1, "version", "missing required"},
      {"syntax", head + "room: {min: [0, 0, 0]\n", 0, 0, "", "YAML syntax error"},
      {"inside wall", "version: 1\nagents:\n  - {name: a, position: [1.95, 0, 1]}\n", 3, 25, "agents[0].position",
       "inside a wall"},
      {"below floor", "version: 1\nagents:\n  - {name: a, position: [0, 0, 0.05]}\n", 3, 25, "agents[0].position",
       "inside a wall"},
      {"inside cylinder", "version: 1\nobstacles: [{x: 0, y: 0, radius: 0.3}]\nagents:\n  - {position: [0.2, 0, 1]}\n",
       4, 16, "agents[0].position", "obstacle"},
      {"overlap", "version: 1\nagents:\n  - {name: a, position: [0, 0, 1]}\n  - {name: b, position: [0.15, 0, 1]}\n", 4,
       25, "agents[1].position", "overlaps agent 'a'"},
      {"same name", head + "  - {name: a, position: [1, 0, 1]}\n", 4, 5, "agents[1]", "used twice"},
      {"unknown agent", head + "targets:\n  - agent: zz\n    waypoints: [{t: 1, p: [0, 0, 1]}]\n", 5, 12,
       "targets[0].agent", "unknown agent"},
      {"agent index", head + "targets:\n  - agent: 3\n    waypoints: [{t: 1, p: [0, 0, 1]}]\n", 5, 12,
       "targets[0].agent", "[0, 0]"},
      {"waypoint after end", head + "duration: 5\ntargets:\n  - agent: a\n    waypoints: [{t: 6, p: [0, 0, 1]}]\n", 7,
       21, "targets[0].waypoints[0].t", "[0, 5]"},
      {"formation size", head + "formations:\n  - {t: 1, points: [[0, 0, 1], [1, 1, 1]]}\n", 5, 20,
       "formations[0].points", "one per agent"},
      {"physics multiple", head + "rates: {physics: 1000, control: 300}\n", 4, 8, "rates", "whole multiple"},
      {"vehicle cannot lift", head + "vehicle: {f_max: 0.05}\n", 4, 10, "vehicle", "cannot lift"},
      {"governor cross-field", head + "governor: {zeta_w: 0.1, delta_w: 0.2}\n", 4, 34, "governor.delta_w",
       "must be below zeta_w"},
      {"governor model", head + "governor: {lyap_decay: 50}\n", 4, 11, "governor", "invalid governor configuration"},
      {"log rate", head + "outputs: {log_rate: 600}\n", 4, 21, "outputs.log_rate", "above rates.control"},
      {"no agents", "version: 1\n", 1, 1, "", "no agents"},
      {"missing crazyflies", "version: 1\ncrazyflies: {file: nope/crazyflies.yaml}\n", 2, 20, "crazyflies.file",
       "cannot open crazyflies file"},
      {"empty", "", 0, 0, "", "empty"},
  };
  for (const ErrCase& c : cases) {
    SCOPED_TRACE(c.what);
    const Error e = load_err(c.text);
    EXPECT_EQ(e.file, "test.yaml");
    if (c.line > 0) {
      EXPECT_EQ(e.line, c.line) << e.str();
      EXPECT_EQ(e.column, c.column) << e.str();
    } else if (std::string(c.what) == "syntax") {
      EXPECT_GT(e.line, 0) << e.str();
    }
    EXPECT_EQ(e.field, c.field) << e.str();
    EXPECT_NE(e.message.find(c.message_part), std::string::npos) << e.str();
    // The printed form starts with file:line:column.
    if (e.line > 0) {
      EXPECT_EQ(e.str().rfind("test.yaml:" + std::to_string(e.line) + ":" + std::to_string(e.column) + ": ", 0), 0u)
          << e.str();
    }
  }
}

TEST(ScenarioLoader, MissingScenarioFileIsAnError) {
  Error err;
  load_scenario("/nonexistent/derg/scenario.yaml", err);
  ASSERT_FALSE(err.ok());
  EXPECT_EQ(err.file, "/nonexistent/derg/scenario.yaml");
  EXPECT_NE(err.message.find("cannot open"), std::string::npos);
}

TEST(ScenarioLoader, RejectsDeepNestingBeforeParsing) {
  const std::string text = "version: 1\nagents: " + std::string(100000, '[') + "\n";
  const Error e = load_err(text);
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 8 + 65);  // the 65th bracket
  EXPECT_NE(e.message.find("nested"), std::string::npos) << e.str();
}

TEST(ScenarioLoader, RejectsHugeAgentListBeforeBuilding) {
  std::string text = "version: 1\nagents:\n";
  for (int i = 0; i < kMaxAgents + 1; ++i) text += "  - {position: [0, 0, 1]}\n";
  const Error e = load_err(text);
  EXPECT_EQ(e.field, "agents");
  EXPECT_NE(e.message.find("at most"), std::string::npos) << e.str();
}

}  // namespace
}  // namespace derg::scenario
