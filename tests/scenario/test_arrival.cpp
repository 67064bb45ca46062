// Liveness: the shipped scenarios complete with both exchange protocols, and the antipodal-swap
// workload (core/scenario/swap_workload.h) arrives, with zero violations, measured in the closed
// loop with full Crazyflie dynamics.
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/scenario/swap_workload.h"
#include "core/sim/simulation.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <tuple>

namespace derg::scenario {
namespace {

using governor::DsmType;
using governor::Protocol;

// ---- shipped scenarios, both protocols --------------------------------------------------------

class ShippedArrival : public ::testing::TestWithParam<std::tuple<const char*, Protocol>> {};

TEST_P(ShippedArrival, EveryTargetIsReachedWithZeroViolations) {
  const auto [file, protocol] = GetParam();
  Error err;
  Scenario sc = load_scenario(test::asset(file), err);
  ASSERT_TRUE(err.ok()) << err.str();
  sc.sim.governor.protocol = protocol;
  // The scripts end soon after their last target (the default scenario 4 s after a jump across
  // the room): fly on long enough to see whether every agent gets there.
  sc.duration += 20.0;
  RunOptions o;
  RunSummary s;
  ASSERT_EQ(run_scenario(sc, o, s).message, "");
  std::printf("%s", summary_text(s).c_str());
  EXPECT_EQ(s.violations, 0u) << "min separation " << s.min_separation << " m";
  // Every agent reaches its last target before the end (within the settle tolerance, for good).
  for (const AgentSummary& a : s.per_agent) {
    ASSERT_FALSE(a.settles.empty()) << a.name;
    const Settle& last = a.settles.back();
    EXPECT_TRUE(last.time.has_value()) << a.name << " never settled at its last target (" << last.target.transpose()
                                       << "), set at " << last.t_change << " s";
  }
}

INSTANTIATE_TEST_SUITE_P(Assets, ShippedArrival,
                         ::testing::Combine(::testing::Values("default.yaml", "letters9.yaml", "swap16.yaml",
                                                              "swap32.yaml"),
                                            ::testing::Values(Protocol::Spheres, Protocol::Tubes)),
                         [](const ::testing::TestParamInfo<std::tuple<const char*, Protocol>>& i) {
                           std::string n = std::get<0>(i.param);
                           n = n.substr(0, n.find('.'));
                           return n + "_" + governor::kProtocolNames[static_cast<int>(std::get<1>(i.param))];
                         });

// A start that fixed spheres cannot leave is refused, naming the agents and the spacing needed;
// adaptive spheres (the default) fly it.
TEST(ShippedArrivalStart, FixedSpheresInsideEachOthersLayerAreRefused) {
  Error err;
  Scenario sc = load_scenario(test::asset("swap16.yaml"), err);
  ASSERT_TRUE(err.ok()) << err.str();
  sc.sim.governor.protocol = Protocol::Spheres;
  EXPECT_EQ(sc.sim.validate_start().message, "");
  sc.sim.governor.sphere_adaptive = false;
  sc.sim.governor.sphere_radius = 0.2;       // ring spacing 0.624 m < 2·0.1 + 2·0.2 + 0.03 + 1.5·1.5/500
  EXPECT_EQ(sc.sim.validate().message, "");  // the Simulation itself accepts it (to study it)
  const std::string e = sc.sim.validate_start().message;
  EXPECT_NE(e.find("agents 0 and 1 start 0.62"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 0.634"), std::string::npos) << e;
  EXPECT_NE(e.find("sphere_adaptive"), std::string::npos) << e;
  sc.sim.governor.sphere_radius = 0.19;  // 0.6145 m needed: fits
  EXPECT_EQ(sc.sim.validate_start().message, "");
  // derg validate (the loader) refuses the file, naming the pair.
  test::TempDir dir("fixed");
  std::string text = test::read_file(test::asset("swap16.yaml"));
  text += "governor: {protocol: spheres, sphere_adaptive: false, sphere_radius: 0.2}\n";
  Error lerr;
  load_scenario(dir.write("s.yaml", text), lerr);
  EXPECT_NE(lerr.str().find("inside each other's delta_a layer"), std::string::npos) << lerr.str();
}

// The stall settings are a scenario section, range-checked like every other.
TEST(StallSection, LoadsAndNamesAnOutOfRangeField) {
  const std::string base = "version: 1\nagents:\n  - {position: [0, 0, 1]}\n";
  Error err;
  Scenario sc = load_scenario_from_string(base + "stall: {time: 2.5, progress: 0.02, away: 0.3}\n", "s.yaml", err);
  ASSERT_TRUE(err.ok()) << err.str();
  EXPECT_EQ(sc.sim.stall.time, 2.5);
  EXPECT_EQ(sc.sim.stall.progress, 0.02);
  EXPECT_EQ(sc.sim.stall.away, 0.3);
  sc = load_scenario_from_string(base + "stall: {time: 0}\n", "s.yaml", err);
  EXPECT_FALSE(err.ok());
  EXPECT_EQ(err.field, "stall.time") << err.str();
  sc = load_scenario_from_string(base + "stall: {tme: 1}\n", "s.yaml", err);
  EXPECT_FALSE(err.ok());
  EXPECT_NE(err.str().find("tme"), std::string::npos) << err.str();
}

// ---- the swap workload ------------------------------------------------------------------------

TEST(SwapWorkload, SphereLayoutFollowsTheDefinition) {
  SwapSpec spec;
  spec.layout = SwapLayout::Sphere;
  spec.agents = 512;
  const SwapWorkload w = make_swap(spec);
  ASSERT_EQ(w.sim.agents.size(), 512u);
  const double rs = std::sqrt(512 * 0.36 / (4 * M_PI));
  EXPECT_NEAR(w.sphere_radius, rs, 1e-12);
  const Vec3 c = 0.5 * (w.sim.world.room.min + w.sim.world.room.max);
  EXPECT_NEAR(w.sim.world.room.min.z(), 0.0, 1e-12);
  double min_d = 1e9;
  for (std::size_t i = 0; i < w.sim.agents.size(); ++i) {
    const Vec3 p = w.sim.agents[i].p0;
    EXPECT_NEAR((p - c).norm(), rs, 1e-9);               // on the sphere
    EXPECT_LT((w.goals[i] + p - 2.0 * c).norm(), 1e-9);  // goal antipodal
    // 1.5 m from every side of the room.
    EXPECT_NEAR(w.sim.world.room.max.x() - c.x(), rs + 1.5, 1e-9);
    for (std::size_t j = 0; j < i; ++j) min_d = std::min(min_d, (p - w.sim.agents[j].p0).norm());
  }
  EXPECT_GT(min_d, 2.0 * spec.agent_radius);  // no agent starts overlapping another
  // Point 0: z = 1 − 1/N at azimuth 0.
  EXPECT_NEAR(w.sim.agents[0].p0.z() - c.z(), rs * (1.0 - 1.0 / 512), 1e-9);
  EXPECT_NEAR(w.sim.agents[0].p0.y(), 0.0, 1e-12);
}

TEST(SwapWorkload, SmallSwarmsUseASphereOfOneMetre) {
  SwapSpec spec;
  spec.agents = 8;
  EXPECT_DOUBLE_EQ(make_swap(spec).sphere_radius, 1.0);
}

TEST(SwapWorkload, RoomLayoutIsAFullLatticeReflectedThroughItsCentre) {
  SwapSpec spec;
  spec.layout = SwapLayout::Room;
  spec.agents = 60;  // rounded up to 4 × 4 × 4
  const SwapWorkload w = make_swap(spec);
  ASSERT_EQ(w.sim.agents.size(), 64u);
  const Vec3 c = 0.5 * (w.sim.world.room.min + w.sim.world.room.max);
  for (std::size_t i = 0; i < w.sim.agents.size(); ++i) {
    const Vec3 p = w.sim.agents[i].p0;
    EXPECT_LT((w.goals[i] + p - 2.0 * c).norm(), 1e-9);
    for (int a = 0; a < 3; ++a) {
      const double k = (p[a] - c[a]) / 0.6 + 1.5;  // lattice index 0..3
      EXPECT_NEAR(k, std::round(k), 1e-9);
    }
  }
  EXPECT_NEAR(w.sim.world.room.max.x() - c.x(), 0.9 + 1.5, 1e-9);
}

TEST(SwapWorkload, ScenarioFileLoadsBackToTheSameSwap) {
  SwapSpec spec;
  spec.layout = SwapLayout::Sphere;
  spec.agents = 16;
  spec.protocol = Protocol::Spheres;
  spec.dsm = DsmType::OptimalLyapunov;
  const SwapWorkload w = make_swap(spec);
  test::TempDir dir("swap");
  const std::string path = dir.write("swap.yaml", swap_scenario_yaml(spec, w, 40.0));
  Error err;
  const Scenario sc = load_scenario(path, err);
  ASSERT_TRUE(err.ok()) << err.str();
  ASSERT_EQ(sc.sim.agents.size(), w.sim.agents.size());
  EXPECT_EQ(sc.duration, 40.0);
  EXPECT_EQ(sc.sim.agent_radius, spec.agent_radius);
  EXPECT_EQ(sc.sim.governor.protocol, Protocol::Spheres);
  EXPECT_EQ(sc.sim.governor.dsm, DsmType::OptimalLyapunov);
  EXPECT_EQ(sc.sim.governor.kappa, 1.0);
  EXPECT_EQ(sc.sim.world.room.min, w.sim.world.room.min);
  EXPECT_EQ(sc.sim.world.room.max, w.sim.world.room.max);
  for (std::size_t i = 0; i < w.sim.agents.size(); ++i) EXPECT_EQ(sc.sim.agents[i].p0, w.sim.agents[i].p0);
  ASSERT_EQ(sc.script.size(), w.goals.size());
  for (const TargetCommand& c : sc.script) {
    EXPECT_EQ(c.t, 0.0);
    EXPECT_EQ(c.r, w.goals[static_cast<std::size_t>(c.agent)]);
  }
}

struct SwapResult {
  double makespan = -1;  // s (< 0: not all arrived)
  std::uint64_t violations = 0;
  double min_separation = 1e9;
  double stalled_time = 0;  // agent-seconds stalled
};

// `cover`: the model-gap cover (docs/robustness.md §5) switched on or off; unset, the default.
SwapResult fly_swap(const SwapSpec& spec, double t_max, std::optional<bool> cover = std::nullopt) {
  SwapWorkload w = make_swap(spec);
  if (cover) w.sim.governor.model_margin_auto = *cover;
  sim::Simulation s(w.sim);
  for (int i = 0; i < s.num_agents(); ++i) s.set_target(i, w.goals[static_cast<std::size_t>(i)]);
  SwapResult r;
  while (s.time() < t_max) {
    s.step();
    r.min_separation = std::min(r.min_separation, s.record().min_separation);
    for (const sim::AgentRecord& a : s.record().agents) r.stalled_time += a.stalled ? 0.002 : 0.0;
    int in = 0;
    for (int i = 0; i < s.num_agents(); ++i)
      in += (s.states()[i].p - w.goals[static_cast<std::size_t>(i)]).norm() <= 0.1;
    if (in == s.num_agents()) {
      r.makespan = s.time();
      break;
    }
  }
  r.violations = s.violation_count();
  return r;
}

// Eight agents, both layouts: with tubes every agent arrives sooner than ORCA's makespan on the
// same benchmark (9.8 s, kinematic agents); with spheres within twice the tube makespan.
TEST(SwapArrival, EightAgentsArriveWithBothProtocols) {
  for (SwapLayout layout : {SwapLayout::Sphere, SwapLayout::Room}) {
    SwapSpec spec;
    spec.layout = layout;
    spec.agents = 8;
    spec.protocol = Protocol::Tubes;
    const SwapResult tubes = fly_swap(spec, 30.0);
    spec.protocol = Protocol::Spheres;
    // Spheres with the default settings (no model-gap cover; with it see
    // SwapArrival.RoomSpheresWithTheModelGapCoverArriveWithin30s, docs/robustness.md §5 "Cost").
    const SwapResult spheres = fly_swap(spec, 30.0);
    const char* name = kSwapLayoutNames[static_cast<int>(layout)];
    std::printf("%s: tubes %.2f s (min separation %.3f m), spheres %.2f s (%.3f m)\n", name, tubes.makespan,
                tubes.min_separation, spheres.makespan, spheres.min_separation);
    EXPECT_EQ(tubes.violations, 0u) << name;
    EXPECT_EQ(spheres.violations, 0u) << name;
    EXPECT_GE(tubes.min_separation, 0.3) << name;
    EXPECT_GE(spheres.min_separation, 0.3) << name;
    EXPECT_GT(tubes.makespan, 0.0) << name << ": not every agent arrived with tubes within 30 s";
    EXPECT_LE(tubes.makespan, 9.8) << name;
    EXPECT_GT(spheres.makespan, 0.0) << name << ": not every agent arrived with spheres within 30 s";
    EXPECT_LE(spheres.makespan, 2.0 * tubes.makespan) << name;
  }
}

// The model-gap cover on (docs/robustness.md §5): the eight-agent room swap with spheres arrives
// within 30 s with zero violations, and within twice the makespan of tubes under the same cover.
// (Against tubes without the cover, 7.3 s, it is slower than 2×: the cover's cost, §5 "Cost".)
TEST(SwapArrival, RoomSpheresWithTheModelGapCoverArriveWithin30s) {
  SwapSpec spec;
  spec.layout = SwapLayout::Room;
  spec.agents = 8;
  spec.protocol = Protocol::Spheres;
  const SwapResult r = fly_swap(spec, 30.0, true);
  spec.protocol = Protocol::Tubes;
  const SwapResult tubes = fly_swap(spec, 30.0, true);
  std::printf("room, cover on: spheres %.2f s (min separation %.3f m, %.1f agent-s stalled), tubes %.2f s\n",
              r.makespan, r.min_separation, r.stalled_time, tubes.makespan);
  EXPECT_EQ(r.violations, 0u);
  EXPECT_EQ(tubes.violations, 0u);
  EXPECT_GE(r.min_separation, 0.3);
  EXPECT_GT(r.makespan, 0.0) << "not every agent arrived with spheres within 30 s";
  EXPECT_GT(tubes.makespan, 0.0) << "not every agent arrived with tubes within 30 s";
  EXPECT_LE(r.makespan, 2.0 * tubes.makespan);
}

// Sixty-four agents on the sphere with tubes: everyone arrives, nobody touches.
TEST(SwapArrival, SixtyFourAgentsOnASphereArriveWithTubes) {
  SwapSpec spec;
  spec.layout = SwapLayout::Sphere;
  spec.agents = 64;
  spec.protocol = Protocol::Tubes;
  const SwapResult r = fly_swap(spec, 40.0);
  std::printf("64 on the sphere, tubes: makespan %.2f s, min separation %.3f m, %.1f agent-s stalled\n", r.makespan,
              r.min_separation, r.stalled_time);
  EXPECT_EQ(r.violations, 0u);
  EXPECT_GE(r.min_separation, 0.3);
  EXPECT_GT(r.makespan, 0.0) << "not every agent arrived within 40 s";
}

// Sixty-four agents, both layouts, both protocols (the sliding field, docs/theory.md §2.6): with
// tubes everyone arrives within 25 s; with spheres within twice the tube makespan.
TEST(SwapArrival, SixtyFourAgentsArriveWithBothProtocolsOnBothLayouts) {
  for (SwapLayout layout : {SwapLayout::Sphere, SwapLayout::Room}) {
    SwapSpec spec;
    spec.layout = layout;
    spec.agents = 64;
    spec.protocol = Protocol::Tubes;
    const SwapResult tubes = fly_swap(spec, 25.0);
    spec.protocol = Protocol::Spheres;
    const SwapResult spheres = fly_swap(spec, 60.0);
    const char* name = kSwapLayoutNames[static_cast<int>(layout)];
    std::printf("64 %s: tubes %.2f s (min separation %.3f m), spheres %.2f s (%.3f m)\n", name, tubes.makespan,
                tubes.min_separation, spheres.makespan, spheres.min_separation);
    EXPECT_EQ(tubes.violations, 0u) << name;
    EXPECT_EQ(spheres.violations, 0u) << name;
    EXPECT_GE(tubes.min_separation, 0.3) << name;
    EXPECT_GE(spheres.min_separation, 0.3) << name;
    EXPECT_GT(tubes.makespan, 0.0) << name << ": not every agent arrived with tubes within 25 s";
    EXPECT_GT(spheres.makespan, 0.0) << name << ": not every agent arrived with spheres within 60 s";
    EXPECT_LE(spheres.makespan, 2.0 * tubes.makespan) << name;
  }
}

// ---- the invariance DSM against the optimally aligned level sets (docs/theory.md §3.4) --------

namespace {

struct Arrivals {
  double makespan_sum = 0.0;     // Σ over the target changes of the last agent's settle time, s
  double settle_mean = 0.0;      // mean settle time over every agent and target change, s
  std::uint64_t violations = 0;  // safety violations
  int unsettled = 0;             // target changes never settled
};

// Flies a scenario file with the given DSM (the file's protocol) and reads its settle times.
Arrivals fly_with(const std::string& path, DsmType dsm) {
  Error err;
  Scenario sc = load_scenario(path, err);
  EXPECT_TRUE(err.ok()) << err.str();
  sc.sim.governor.dsm = dsm;
  RunOptions o;
  RunSummary s;
  EXPECT_EQ(run_scenario(sc, o, s).message, "");
  Arrivals a;
  a.violations = s.violations;
  std::vector<double> last;  // per target change, across agents
  int n = 0;
  for (const AgentSummary& ag : s.per_agent)
    for (std::size_t k = 0; k < ag.settles.size(); ++k) {
      if (last.size() <= k) last.resize(k + 1, 0.0);
      if (!ag.settles[k].time) {
        ++a.unsettled;
        continue;
      }
      last[k] = std::max(last[k], *ag.settles[k].time);
      a.settle_mean += *ag.settles[k].time;
      ++n;
    }
  for (double t : last) a.makespan_sum += t;
  if (n > 0) a.settle_mean /= n;
  return a;
}

}  // namespace

// The step scenario (one drone, a 2 m step, tubes) and letters9 (nine drones, four letters,
// tubes): with dsm: invariance every target is reached sooner, with zero violations in both runs.
TEST(InvarianceArrival, StepAndLettersArriveSoonerThanOptimalLyapunov) {
  const std::string files[2] = {std::string(DERG_SOURCE_DIR) + "/tests/data/scenarios/step2m.yaml",
                                test::asset("letters9.yaml")};
  for (const std::string& f : files) {
    const Arrivals opt = fly_with(f, DsmType::OptimalLyapunov);
    const Arrivals inv = fly_with(f, DsmType::Invariance);
    const std::string name = f.substr(f.rfind('/') + 1);
    std::printf(
        "%s: optimal_lyapunov Σ makespan %.3f s, mean settle %.3f s, %llu violations; invariance %.3f s, "
        "%.3f s, %llu violations: %.3f s (%.1f %%) sooner\n",
        name.c_str(), opt.makespan_sum, opt.settle_mean, static_cast<unsigned long long>(opt.violations),
        inv.makespan_sum, inv.settle_mean, static_cast<unsigned long long>(inv.violations),
        opt.makespan_sum - inv.makespan_sum, 100.0 * (opt.makespan_sum - inv.makespan_sum) / opt.makespan_sum);
    EXPECT_EQ(opt.violations, 0u) << name;
    EXPECT_EQ(inv.violations, 0u) << name;
    EXPECT_EQ(opt.unsettled, 0) << name;
    EXPECT_EQ(inv.unsettled, 0) << name;
    EXPECT_LT(inv.makespan_sum, opt.makespan_sum) << name;
    EXPECT_LT(inv.settle_mean, opt.settle_mean) << name;
  }
}
}  // namespace
}  // namespace derg::scenario
