// First contact on lossy and range-limited channels (docs/robustness.md, "First contact"): a
// neighbour once heard stays visible while its messages are lost (it ages and turns stale), and
// the delivery filter widens by the closing distance of the channel's discovery time.
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

using namespace derg;

namespace {

scenario::Scenario headon_loss() {
  Error err;
  scenario::Scenario sc = scenario::load_scenario(std::string(DERG_TEST_DATA) + "/scenarios/headon_loss.yaml", err);
  EXPECT_TRUE(err.message.empty()) << err.message;
  return sc;
}

struct Outcome {
  std::uint64_t violations = 0;
  double min_sep = 1e9;  // m (1e9: no pair within 0.5 m)
};

Outcome run(const scenario::Scenario& sc) {
  scenario::RunSummary s;
  EXPECT_EQ(scenario::run_scenario(sc, scenario::RunOptions{}, s).message, "");
  return Outcome{s.violations, s.min_separation};
}

}  // namespace

// The counterexample of the lossy head-on pair (seed 3): before the channel remembered unheard
// neighbours, the receiver's only message expired after 1 s unheard while the pair was 0.54 m
// apart, the neighbour vanished from its inbox for 0.19 s and the references ran into each other
// (3169 violation events, 0.193 m).
TEST(FirstContact, HeadOnLossScenarioKeepsTheBodiesApart) {
  const scenario::Scenario sc = headon_loss();
  ASSERT_EQ(sc.sim.seed, 3u);
  const Outcome o = run(sc);
  EXPECT_EQ(o.violations, 0u);
  EXPECT_GE(o.min_sep, 2.0 * sc.sim.agent_radius);
  std::printf("headon_loss seed 3: %llu violations, min separation %.4f m\n",
              static_cast<unsigned long long>(o.violations), o.min_sep);
}

// The same pair at loss 0.99 over many seeds: no violation with any of them.
TEST(FirstContact, HeadOnAtLoss099NoViolationOverSeeds) {
  scenario::Scenario sc = headon_loss();
  double worst = 1e9;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    sc.sim.seed = seed;
    const Outcome o = run(sc);
    EXPECT_EQ(o.violations, 0u) << "seed " << seed;
    EXPECT_GE(o.min_sep, 2.0 * sc.sim.agent_radius) << "seed " << seed;
    worst = std::min(worst, o.min_sep);
  }
  std::printf("head-on, loss 0.99, seeds 1-30: min separation %.4f m\n", worst);
}

// Four drones swap places across the room's centre (two crossing pairs) at loss 0.99, for 30 s
// (they creep together, often frozen by stale neighbours, and come within 0.4 m).
TEST(FirstContact, CrossingSwapAtLoss099NoViolation) {
  scenario::Scenario sc = headon_loss();
  sc.duration = 30.0;
  sc.sim.agents.resize(4);
  const Vec3 p[4] = {{-3, -1, 1.2}, {3, 1, 1.2}, {-3, 1, 1.2}, {3, -1, 1.2}};
  for (int i = 0; i < 4; ++i) {
    sc.sim.agents[i].p0 = p[i];
    sc.sim.agents[i].name = "cf" + std::to_string(i + 1);
  }
  sc.script.clear();
  for (int i = 0; i < 4; ++i) {
    scenario::TargetCommand c;
    c.t = 0.1;
    c.agent = i;
    c.r = Vec3(-p[i].x(), -p[i].y(), p[i].z());
    sc.script.push_back(c);
  }
  double worst = 1e9;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    sc.sim.seed = seed;
    const Outcome o = run(sc);
    EXPECT_EQ(o.violations, 0u) << "seed " << seed;
    EXPECT_GE(o.min_sep, 2.0 * sc.sim.agent_radius) << "seed " << seed;
    worst = std::min(worst, o.min_sep);
  }
  EXPECT_LT(worst, 0.5);  // they did come close
  std::printf("crossing swap, loss 0.99, seeds 1-10: min separation %.4f m\n", worst);
}

namespace {

// The head-on pair on a range-limited channel with loss 0.5, from 8 m apart (out of range).
std::string limited_yaml(double range) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9f", range);
  return std::string(R"(version: 1
name: headon_range
duration: 10
seed: 1
agent_radius: 0.1
room: {min: [-5, -1.5, 0], max: [5, 1.5, 2.5]}
channel: {loss: 0.5, timeout: 0.1, delay: 0.004, range: )") +
         b + R"(}
governor: {dsm: lyapunov, protocol: tubes, kappa: 2.5, rho_max: 1.5, model_margin_auto: false}
agents:
  - {name: a, position: [-4, 0, 1.2]}
  - {name: b, position: [4, 0.05, 1.2]}
targets:
  - {agent: a, waypoints: [{t: 0.1, p: [4.5, 0, 1.2]}]}
  - {agent: b, waypoints: [{t: 0.1, p: [-4.5, 0, 1.2]}]}
)";
}

double least_range_of(const scenario::Scenario& sc) {
  Error err;
  const sim::SimConfig& c = sc.sim;
  governor::ModelPtr m =
      governor::make_model(c.governor, c.world, c.agents.front().params, c.gains, c.agent_radius, err);
  EXPECT_TRUE(m) << err.message;
  return sim::least_range(*m, c.channel, 1.0 / c.control_rate);
}

}  // namespace

// A range below the least range is rejected naming channel.range, its value and the least range;
// at the least range the pair, coming into range of each other at full speed, flies safely.
TEST(FirstContact, RangeAtTheLimitFliesSafelyAndBelowIsRejected) {
  Error err;
  const scenario::Scenario probe = scenario::load_scenario_from_string(limited_yaml(1e7), "probe", err);
  ASSERT_TRUE(err.ok()) << err.message;
  const double least = least_range_of(probe);
  ASSERT_GT(least, 1.0);
  ASSERT_LT(least, 6.0);  // the pair starts out of range
  std::printf("least range (tubes, loss 0.5, delay 4 ms, u_max 3.75 m/s): %.3f m\n", least);

  scenario::load_scenario_from_string(limited_yaml(least * 0.99), "below", err);
  EXPECT_FALSE(err.ok());
  EXPECT_EQ(err.field, "channel.range") << err.message;
  EXPECT_NE(err.message.find("channel.range"), std::string::npos) << err.message;
  char want[32];
  std::snprintf(want, sizeof want, "%g", least);
  EXPECT_NE(err.message.find(want), std::string::npos) << err.message << " (least " << want << ")";

  const scenario::Scenario sc = scenario::load_scenario_from_string(limited_yaml(least * 1.0000001), "at", err);
  ASSERT_TRUE(err.ok()) << err.message;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    scenario::Scenario s = sc;
    s.sim.seed = seed;
    sim::Simulation sim(s.sim);
    double speed_at_contact = -1.0, min_sep = 1e9;
    bool moved = false;
    while (sim.time() < 10.0 - 1e-9) {
      if (!moved && sim.time() >= 0.1 - 1e-9) {
        sim.set_target(0, Vec3(4.5, 0, 1.2));
        sim.set_target(1, Vec3(-4.5, 0, 1.2));
        moved = true;
      }
      sim.step();
      const double d = (sim.states()[0].p - sim.states()[1].p).norm();
      min_sep = std::min(min_sep, d);
      if (speed_at_contact < 0.0 && !sim.inbox(0).empty()) {
        speed_at_contact = sim.states()[0].v.norm() + sim.states()[1].v.norm();
        EXPECT_GT(d, 1.0) << "seed " << seed << ": first heard at " << d << " m";
      }
    }
    EXPECT_EQ(sim.violation_count(), 0u) << "seed " << seed;
    EXPECT_GE(min_sep, 2.0 * s.sim.agent_radius) << "seed " << seed;
    // They came into range of each other at cruise speed (about 0.77 m/s each with these settings,
    // reached within 1.2 s of the start), not from rest.
    EXPECT_GT(speed_at_contact, 1.0) << "seed " << seed;
    if (seed == 1)
      std::printf("range at the limit, seed 1: closing speed at first contact %.2f m/s, min separation %.3f m\n",
                  speed_at_contact, min_sep);
  }
}
