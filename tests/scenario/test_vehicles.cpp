// Vehicle types (docs/theory.md §16): the F450-class quadrotor and the tilted hexrotor fly the
// shipped scenarios with zero violations and arrive; the hexrotor's rotors never saturate under
// the governor, while without it they do; bad vehicle fields are refused by name.
#include "core/governor/governor.h"
#include "core/scenario/loader.h"
#include "core/scenario/session.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace derg::scenario {
namespace {

using governor::DsmType;
using governor::Protocol;

struct Flight {
  RunSummary s;
  std::uint64_t saturated = 0;  // flying agent-steps with a clamped motor command
  std::uint64_t rotor_out = 0;  // hexrotor: agent-steps whose command left [f_min, f_max] before clamping
  double min_pair = 1e9;        // m
  double worst_final = 0.0;     // largest ‖p − r‖ at the end, m
  Vec3 p_at5 = Vec3::Zero();    // agent 0 at 5 s
};

Flight fly(const Scenario& sc) {
  Flight f;
  Error err;
  const std::unique_ptr<Session> ses = Session::create(sc, SessionOptions{}, err);
  EXPECT_TRUE(ses) << err.message;
  if (!ses) return f;
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * sc.sim.control_rate - 1e-9));
  for (std::uint64_t k = 0; k < steps; ++k) {
    ses->step();
    const sim::StepRecord& r = ses->sim().record();
    for (const sim::AgentRecord& a : r.agents) {
      f.saturated += a.saturated && !a.landed ? 1 : 0;
      f.rotor_out += a.thrust_axis_exceeded ? 1 : 0;
    }
    for (std::size_t i = 0; i < r.agents.size(); ++i)  // every pair, however far (a few agents)
      for (std::size_t j = i + 1; j < r.agents.size(); ++j)
        f.min_pair = std::min(f.min_pair, (r.agents[i].p - r.agents[j].p).norm());
    if (std::abs(r.t - 5.0) < 1e-9) f.p_at5 = r.agents[0].p;
  }
  f.s = ses->summary();
  for (const sim::AgentRecord& a : ses->sim().record().agents)
    f.worst_final = std::max(f.worst_final, (a.p - a.r).norm());
  return f;
}

Scenario load(const std::string& name) {
  Error err;
  Scenario sc = load_scenario(test::asset(name), err);
  EXPECT_TRUE(err.ok()) << err.str();
  return sc;
}

// Keeps the first n agents and their commands.
Scenario first_agents(Scenario sc, int n) {
  sc.sim.agents.resize(static_cast<std::size_t>(n));
  std::vector<TargetCommand> kept;
  for (const TargetCommand& c : sc.script)
    if (c.agent < n) kept.push_back(c);
  sc.script = kept;
  return sc;
}

TEST(Vehicles, F450PairAndFourCrossWithoutContactAndArrive) {
  const Scenario base = load("f450_outdoor.yaml");
  ASSERT_EQ(base.sim.agents.front().params.type, model::VehicleType::F450);
  EXPECT_EQ(base.sim.gains.kp_xy, control::default_gains(model::VehicleType::F450).kp_xy);
  const double two_r = 2.0 * base.sim.agent_radius;
  for (int n : {2, 4})
    for (DsmType d : {DsmType::Trajectory, DsmType::OptimalLyapunov, DsmType::Invariance}) {
      Scenario sc = first_agents(base, n);
      sc.sim.governor.dsm = d;
      const Flight f = fly(sc);
      const char* dn = governor::kDsmTypeNames[static_cast<int>(d)];
      std::printf(
          "[vehicles] f450 x%d %s: violations %llu, min separation %.3f m, slowest settle %.2f s, final %.3f m\n", n,
          dn, static_cast<unsigned long long>(f.s.violations), f.min_pair,
          [&] {
            double w = 0;
            for (const AgentSummary& a : f.s.per_agent)
              for (const Settle& st : a.settles) w = std::max(w, st.time.value_or(1e9));
            return w;
          }(),
          f.worst_final);
      EXPECT_EQ(f.s.violations, 0u) << n << " " << dn;
      EXPECT_GE(f.min_pair, two_r) << n << " " << dn;
      EXPECT_LT(f.min_pair, 4.0) << n << " " << dn << ": the crossing paths must bring the F450s near each other";
      EXPECT_GE(f.s.min_clearance, 0.0) << n << " " << dn;
      EXPECT_LT(f.worst_final, 0.1) << n << " " << dn << ": not every F450 arrived";
      for (const AgentSummary& a : f.s.per_agent)
        for (const Settle& st : a.settles)
          EXPECT_TRUE(st.time.has_value()) << a.name << " never settled (" << dn << ")";
      EXPECT_EQ(f.s.torque_reserve_steps, 0u) << "the 1.5 N torque reserve must cover the attitude torques";
      EXPECT_EQ(f.saturated, 0u) << n << " " << dn;
    }
}

TEST(Vehicles, HexrotorRotorsStayInsideTheirLimitsUnderEveryDsm) {
  const Scenario base = load("hexrotor.yaml");
  ASSERT_EQ(base.sim.agents.front().params.type, model::VehicleType::Hexrotor);
  double moved[4] = {};
  for (DsmType d : {DsmType::Lyapunov, DsmType::OptimalLyapunov, DsmType::Trajectory, DsmType::Invariance}) {
    Scenario sc = base;
    sc.sim.governor.dsm = d;
    const Flight f = fly(sc);
    const char* dn = governor::kDsmTypeNames[static_cast<int>(d)];
    moved[static_cast<int>(d)] = (f.p_at5 - base.sim.agents[0].p0).norm();
    std::printf(
        "[vehicles] hexrotor %s: violations %llu, min separation %.3f m, saturated steps %llu, moved %.2f m in 5 s, "
        "final %.3f m\n",
        dn, static_cast<unsigned long long>(f.s.violations), f.min_pair, static_cast<unsigned long long>(f.saturated),
        moved[static_cast<int>(d)], f.worst_final);
    EXPECT_GE(f.min_pair, 2.0 * base.sim.agent_radius) << dn;
    EXPECT_EQ(f.s.violations, 0u) << dn;
    EXPECT_GE(f.s.min_clearance, 0.0) << dn;
    EXPECT_EQ(f.saturated, 0u) << dn << ": a rotor was clamped under the governor";
    EXPECT_EQ(f.rotor_out, 0u) << dn;
    if (d == DsmType::Trajectory || d == DsmType::Invariance) {
      EXPECT_LT(f.worst_final, 0.05) << dn << ": not every hexrotor arrived";
    }
  }
  // The level sets bound the rotors through the inscribed acceleration ball (§16.2): slower than
  // the trajectory DSM, which checks each predicted rotor command (the seed's Fig. 3c point).
  EXPECT_GT(moved[static_cast<int>(DsmType::Trajectory)], moved[static_cast<int>(DsmType::OptimalLyapunov)]);
  EXPECT_GT(moved[static_cast<int>(DsmType::OptimalLyapunov)], moved[static_cast<int>(DsmType::Lyapunov)]);

  // Without the governor the same targets saturate the rotors and the drones leave the room.
  Scenario off = base;
  off.sim.use_governor = false;
  const Flight f = fly(off);
  std::printf("[vehicles] hexrotor, no governor: violations %llu, saturated steps %llu\n",
              static_cast<unsigned long long>(f.s.violations), static_cast<unsigned long long>(f.saturated));
  EXPECT_GT(f.saturated, 1000u);
  EXPECT_GT(f.s.violations, 0u);
}

TEST(Vehicles, HexrotorArrivesWithTheLevelSetsOnAShortStep) {
  Scenario sc = first_agents(load("hexrotor.yaml"), 1);
  sc.script.clear();
  TargetCommand c;
  c.t = 0.1;
  c.agent = 0;
  c.r = sc.sim.agents[0].p0 + Vec3(1.0, 0.5, 0.5);
  sc.script.push_back(c);
  sc.duration = 14.0;
  for (DsmType d : {DsmType::Lyapunov, DsmType::OptimalLyapunov}) {
    sc.sim.governor.dsm = d;
    const Flight f = fly(sc);
    EXPECT_EQ(f.s.violations, 0u);
    EXPECT_EQ(f.saturated, 0u);
    EXPECT_LT(f.worst_final, 0.05) << governor::kDsmTypeNames[static_cast<int>(d)] << " did not arrive in 14 s";
  }
}

std::string scenario_with(const std::string& vehicle, const std::string& agents_extra = "",
                          const std::string& governor = "") {
  return "version: 1\nroom: {min: [-3, -3, 0], max: [3, 3, 3]}\nagent_radius: 0.35\n" + vehicle +
         (governor.empty() ? "" : governor + "\n") + "agents:\n  - {name: a, position: [0, 0, 1.5]" + agents_extra +
         "}\n  - {name: b, position: [1.5, 0, 1.5]}\n";
}

TEST(Vehicles, BadVehicleFieldsAreRefusedByName) {
  test::TempDir dir("veh");
  auto refuses = [&](const std::string& text, const std::string& needle) {
    Error err;
    (void)load_scenario(dir.write("s.yaml", text), err);
    EXPECT_FALSE(err.ok()) << text;
    EXPECT_NE(err.str().find(needle), std::string::npos) << err.str();
  };
  refuses(scenario_with("vehicle: {type: octorotor}\n"), "unknown vehicle type 'octorotor'");
  refuses(scenario_with("vehicle: {type: f450}\n", ", vehicle: {type: hexrotor}"), "every agent flies");
  refuses(scenario_with("vehicle: {type: f450, tilt: 0.3}\n"), "hexrotor only");
  refuses(scenario_with("vehicle: {type: hexrotor, tilt: 0}\n"), "tilt");
  refuses(scenario_with("vehicle: {type: hexrotor, mass: 9}\n"), "cannot hover");
  refuses(scenario_with("vehicle: {type: f450}\n", "", "governor: {model_margin_auto: true, motor_torque_reserve: 1}"),
          "governor.model_margin_auto");
  // The cover is on by default, so an F450 that does not switch it off is refused too.
  refuses(scenario_with("vehicle: {type: f450}\n", "", "governor: {motor_torque_reserve: 1}"),
          "governor.model_margin_auto");
  refuses(scenario_with("vehicle: {type: f450}\n", "", "governor: {motor_torque_reserve: 6, model_margin_auto: false}"),
          "motor_torque_reserve");
  // A type's preset and gains, and fields over them.
  Error err;
  const Scenario sc = load_scenario(
      dir.write("ok.yaml", scenario_with("vehicle: {type: f450, mass: 1.9}\ncontroller: {kp_xy: 3}\n", "",
                                         "governor: {motor_torque_reserve: 1, model_margin_auto: false}")),
      err);
  ASSERT_TRUE(err.ok()) << err.str();
  const model::VehicleParams p = sc.sim.agents[1].params;
  EXPECT_EQ(p.type, model::VehicleType::F450);
  EXPECT_EQ(p.mass, 1.9);
  EXPECT_EQ(p.f_max, model::vehicle_preset(model::VehicleType::F450).f_max);
  EXPECT_EQ(sc.sim.gains.kp_xy, 3.0);
  EXPECT_EQ(sc.sim.gains.kR, control::default_gains(model::VehicleType::F450).kR);
  // The Crazyflie named explicitly is exactly the default.
  const Scenario cf = load_scenario(
      dir.write("cf.yaml", "version: 1\nvehicle: {type: crazyflie}\nagents:\n  - {position: [0, 0, 1]}\n"), err);
  ASSERT_TRUE(err.ok()) << err.str();
  EXPECT_EQ(cf.sim.agents[0].params.mass, model::VehicleParams{}.mass);
  EXPECT_EQ(cf.sim.gains.kR, control::LeeGains{}.kR);
}

}  // namespace
}  // namespace derg::scenario
