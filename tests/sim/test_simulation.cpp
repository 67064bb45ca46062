// Swarm simulation: determinism (seed, thread count), motor limits, violation detection, channel.
#include "core/sim/simulation.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace derg;

namespace {

sim::SimConfig four_in_a_room(bool governor) {
  sim::SimConfig c;
  c.use_governor = governor;
  const Vec3 p[4] = {{-1.0, -1.0, 1.0}, {1.0, -1.0, 1.0}, {1.0, 1.0, 1.0}, {-1.0, 1.0, 1.0}};
  for (const Vec3& x : p) {
    sim::AgentSetup a;
    a.p0 = x;
    c.agents.push_back(a);
  }
  return c;
}

// Bytes of every agent's state, for bit-for-bit comparison.
std::vector<unsigned char> snapshot(const sim::Simulation& s) {
  std::vector<unsigned char> out;
  auto put = [&](const double* d, int n) {
    const auto* b = reinterpret_cast<const unsigned char*>(d);
    out.insert(out.end(), b, b + n * sizeof(double));
  };
  for (const auto& x : s.states()) {
    put(x.p.data(), 3);
    put(x.v.data(), 3);
    put(x.q.coeffs().data(), 4);
    put(x.w.data(), 3);
    put(x.f.data(), 4);
  }
  for (const auto& g : s.governor_states()) put(g.v.data(), 3);
  return out;
}

std::vector<unsigned char> run_noisy(int threads, std::uint64_t seed) {
  omp_set_num_threads(threads);
  sim::SimConfig c = four_in_a_room(true);
  for (int i = 0; i < 12; ++i) {  // 16 agents in all, on a grid
    sim::AgentSetup a;
    a.p0 = Vec3(-1.5 + 0.75 * (i % 4), -0.4 + 0.4 * (i / 4), 1.6);
    c.agents.push_back(a);
  }
  c.seed = seed;
  c.noise.position_std = 0.002;
  c.noise.velocity_std = 0.01;
  c.channel.loss = 0.2;
  c.channel.delay = 0.004;
  sim::Simulation s(c);
  for (int i = 0; i < s.num_agents(); ++i) s.set_target(i, -s.states()[i].p + Vec3(0, 0, 2.0));
  s.run_until(1.0);
  omp_set_num_threads(2);
  return snapshot(s);
}

// Sends every agent of both simulations to its mirror image through the vertical axis at height
// z: they fly across the swarm.
void mirror_targets(sim::Simulation& a, sim::Simulation& b, double z) {
  for (int i = 0; i < a.num_agents(); ++i) {
    const Vec3 r(-a.states()[i].p.x(), -a.states()[i].p.y(), z);
    a.set_target(i, r);
    b.set_target(i, r);
  }
}

// Agent i's inbox holds the same messages (sender, stamp, tube) in both simulations.
::testing::AssertionResult same_inbox(const sim::Simulation& a, const sim::Simulation& b, int i) {
  const auto& ia = a.inbox(i);
  const auto& ib = b.inbox(i);
  if (ia.size() != ib.size())
    return ::testing::AssertionFailure() << "agent " << i << ": " << ia.size() << " vs " << ib.size() << " messages";
  for (std::size_t m = 0; m < ia.size(); ++m)
    if (ia[m].sender != ib[m].sender || ia[m].stamp != ib[m].stamp || ia[m].p0 != ib[m].p0)
      return ::testing::AssertionFailure() << "agent " << i << ", message " << m;
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(Simulation, SameSeedGivesBitIdenticalRuns) {
  const auto a = run_noisy(2, 42), b = run_noisy(2, 42);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size()));
  const auto c = run_noisy(2, 43);
  EXPECT_NE(0, std::memcmp(a.data(), c.data(), a.size())) << "the seed must matter when there is noise";
}

TEST(Simulation, OneAndTwoThreadsGiveBitIdenticalRuns) {
  const auto a = run_noisy(1, 7), b = run_noisy(2, 7);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size()));
}

TEST(Simulation, TimeAdvancesByFixedStepsWhateverTheWallClock) {
  sim::Simulation s(four_in_a_room(true));
  for (int k = 0; k < 1000; ++k) s.step();
  EXPECT_EQ(s.step_count(), 1000u);
  EXPECT_DOUBLE_EQ(s.time(), 2.0);
  EXPECT_DOUBLE_EQ(s.record().t, 2.0);
}

TEST(Simulation, MotorCommandsNeverLeaveTheirLimitsInDirectMode) {
  sim::SimConfig c = four_in_a_room(false);
  c.agents[0].params.motor_tau = 0.015;
  sim::Simulation s(c);
  // Far, fast targets: 2 m jumps that saturate the motors.
  s.set_target(0, Vec3(1.0, 1.0, 1.5));
  s.set_target(1, Vec3(-1.0, 1.0, 0.5));
  s.set_target(2, Vec3(-1.0, -1.0, 1.8));
  s.set_target(3, Vec3(1.0, -1.0, 0.6));
  bool saturated_once = false;
  for (int k = 0; k < 1500; ++k) {
    s.step();
    for (int i = 0; i < s.num_agents(); ++i) {
      const auto& a = s.record().agents[i];
      const auto& prm = c.agents[i].params;
      for (int m = 0; m < 4; ++m) {
        ASSERT_GE(a.f_cmd[m], prm.f_min);
        ASSERT_LE(a.f_cmd[m], prm.f_max);
        ASSERT_GE(a.f[m], prm.f_min - 1e-12);
        ASSERT_LE(a.f[m], prm.f_max + 1e-12);
      }
      saturated_once |= a.saturated;
    }
  }
  EXPECT_TRUE(saturated_once) << "the test must actually push the motors to their limits";
}

TEST(Simulation, DirectModeHeadOnSwapCollidesAndIsRecorded) {
  sim::SimConfig c;
  c.use_governor = false;
  sim::AgentSetup a;
  a.p0 = Vec3(-1.0, 0.0, 1.0);
  c.agents.push_back(a);
  a.p0 = Vec3(1.0, 0.0, 1.0);
  c.agents.push_back(a);
  sim::Simulation s(c);
  s.set_target(0, Vec3(1.0, 0.0, 1.0));
  s.set_target(1, Vec3(-1.0, 0.0, 1.0));
  bool seen = false;
  double min_sep = 1e9;
  for (int k = 0; k < 2000 && !seen; ++k) {
    s.step();
    min_sep = std::min(min_sep, s.record().min_separation);
    for (const auto& v : s.record().violations) {
      if (v.b >= 0) {
        EXPECT_EQ(v.a, 0);
        EXPECT_EQ(v.b, 1);
        EXPECT_LT(v.distance, 2.0 * c.agent_radius);
        seen = true;
      }
    }
  }
  EXPECT_TRUE(seen);
  EXPECT_LT(min_sep, 2.0 * c.agent_radius);
  EXPECT_GT(s.violation_count(), 0u);
  EXPECT_TRUE(s.record().agents[0].violation || seen);
}

TEST(Simulation, DirectModeTargetBeyondTheWallIsRecordedAsAViolation) {
  sim::SimConfig c = four_in_a_room(false);
  sim::Simulation s(c);
  s.set_target(0, Vec3(-2.5, -1.0, 1.0));  // 0.5 m beyond the −x wall
  bool seen = false;
  for (int k = 0; k < 1500; ++k) {
    s.step();
    for (const auto& v : s.record().violations) seen |= (v.a == 0 && v.b == -1 && v.distance < 0.0);
  }
  EXPECT_TRUE(seen);
  EXPECT_LT(s.record().agents[0].wall_clearance, 0.0);
}

TEST(Simulation, HoveringIsNoViolationAndRecordsDistances) {
  sim::Simulation s(four_in_a_room(true));
  s.run_until(1.0);
  EXPECT_EQ(s.violation_count(), 0u);
  // Agents 2 m apart: beyond the 1 m nearest-neighbour radius.
  EXPECT_GE(s.record().agents[0].nearest, 1.0);
  EXPECT_NEAR(s.record().agents[0].wall_clearance, 1.0 - 0.1, 1e-6);  // 1 m from the floor minus R
}

TEST(Simulation, LandedAgentsStayDownThenTakeOffWithoutAFloorViolation) {
  sim::SimConfig c = four_in_a_room(false);
  for (auto& a : c.agents) a.landed = true;
  sim::Simulation s(c);
  s.run_until(0.5);
  for (const auto& x : s.states()) {
    EXPECT_TRUE(x.landed);
    EXPECT_DOUBLE_EQ(x.p.z(), 0.0);
  }
  for (int i = 0; i < 4; ++i) s.set_target(i, s.states()[i].p + Vec3(0, 0, 0.8));
  s.run_until(6.0);
  for (const auto& x : s.states()) {
    EXPECT_FALSE(x.landed);
    EXPECT_NEAR(x.p.z(), 0.8, 0.01);
  }
  EXPECT_EQ(s.violation_count(), 0u);
}

// The clearance metric leaves the floor out during take-off (its clearance is 0 by construction
// when the body clears it) and counts it again once the climb has ended: a later descent
// towards the floor shows up.
TEST(Simulation, TakeOffIsNoFloorNearMissButALaterDescentIs) {
  sim::SimConfig c = four_in_a_room(true);
  for (auto& a : c.agents) a.landed = true;
  sim::Simulation s(c);
  for (int i = 0; i < 4; ++i) s.set_target(i, s.states()[i].p + Vec3(0, 0, 0.8));
  double min_clear = 1e9;
  while (s.time() < 6.0) {
    s.step();
    min_clear = std::min(min_clear, s.record().min_clearance);
  }
  // Walls 1 m away minus R, floor 0.8 m minus R: nothing near the take-off's 0.
  EXPECT_GT(min_clear, 0.6);
  // Down to 0.15 m: the floor counts again (the target is clamped to R + δ_w + μ_p, μ_p the
  // model-gap cover's floor of docs/robustness.md §5: a body clearance of a few cm, against more
  // than 0.6 m during the take-off).
  for (int i = 0; i < 4; ++i) s.set_target(i, Vec3(s.states()[i].p.x(), s.states()[i].p.y(), 0.15));
  while (s.time() < 12.0) {
    s.step();
    min_clear = std::min(min_clear, s.record().min_clearance);
  }
  EXPECT_LT(min_clear, 0.15);
  EXPECT_GT(min_clear, 0.0);
  EXPECT_EQ(s.violation_count(), 0u);
}

TEST(Simulation, SixtySecondsWithNoiseStayFinite) {
  sim::SimConfig c = four_in_a_room(true);
  c.noise.position_std = 0.005;
  c.noise.velocity_std = 0.02;
  sim::Simulation s(c);
  for (int k = 0; k < 30000; ++k) {
    if (k % 2500 == 0)
      for (int i = 0; i < 4; ++i) s.set_target(i, s.states()[(i + 1) % 4].p);
    s.step();
  }
  for (const auto& x : s.states()) {
    ASSERT_TRUE(x.p.allFinite() && x.v.allFinite() && x.w.allFinite() && x.q.coeffs().allFinite());
    EXPECT_NEAR(x.q.norm(), 1.0, 1e-9);
  }
}

TEST(Simulation, RejectsNonFiniteTargets) {
  sim::Simulation s(four_in_a_room(true));
  EXPECT_FALSE(s.set_target(0, Vec3(std::nan(""), 0, 1)));
  EXPECT_FALSE(s.set_target(9, Vec3(0, 0, 1)));
  EXPECT_TRUE(s.set_target(0, Vec3(0, 0, 1)));
}

TEST(Simulation, InvalidConfigurationIsRefusedNamingTheField) {
  sim::SimConfig c = four_in_a_room(true);
  c.physics_rate = 750.0;
  Error e;
  EXPECT_EQ(sim::Simulation::create(c, e), nullptr);
  EXPECT_NE(e.message.find("physics_rate"), std::string::npos) << e.message;
  c = four_in_a_room(true);
  c.agents[1].p0 = c.agents[0].p0 + Vec3(0.05, 0, 0);
  EXPECT_EQ(sim::Simulation::create(c, e), nullptr);
  EXPECT_FALSE(e.ok());
  c = four_in_a_room(true);
  c.agents[2].p0 = Vec3(2.5, 0, 1);
  EXPECT_EQ(sim::Simulation::create(c, e), nullptr);
  EXPECT_NE(e.message.find("agent 2"), std::string::npos) << e.message;
  c = four_in_a_room(true);
  EXPECT_NE(sim::Simulation::create(c, e), nullptr);
  EXPECT_TRUE(e.ok()) << e.message;
}

TEST(Channel, DelayRangeAndLossShapeWhatNeighboursHear) {
  sim::SimConfig c = four_in_a_room(true);
  for (auto& a : c.agents) a.p0 *= 0.15;  // a 0.3 m square: every neighbour's message can act
  for (auto& a : c.agents) a.p0.z() = 1.0;
  c.channel.delay = 0.01;  // 5 governor steps
  {
    sim::Simulation s(c);
    s.run_until(0.1);  // 50 steps
    // After step k (0-based, last = 49) receivers hold the messages made at step k − 5.
    ASSERT_EQ(s.inbox(0).size(), 3u);
    for (const auto& m : s.inbox(0)) EXPECT_NEAR(m.stamp, 44 * 0.002, 1e-12);
  }
  c.channel.delay = 0.0;
  c.channel.range = 0.36;  // neighbours along the sides (0.3 m) but not across the diagonal (0.42 m)
  {
    sim::Simulation s(c);
    s.run_until(0.1);
    ASSERT_EQ(s.inbox(0).size(), 2u);
    EXPECT_EQ(s.inbox(0)[0].sender, 1);
    EXPECT_EQ(s.inbox(0)[1].sender, 3);
    for (const auto& m : s.inbox(0)) EXPECT_NEAR(m.stamp, 49 * 0.002, 1e-12);
  }
  c.channel.range = 1e9;
  c.channel.loss = 0.5;
  {
    sim::Simulation s(c);
    int stale = 0, fresh = 0;
    for (int k = 0; k < 200; ++k) {
      s.step();
      for (const auto& m : s.inbox(0)) (m.stamp < s.time() - 0.0021 ? stale : fresh)++;
    }
    // Half the messages lost: about half of the inbox entries are older than one step.
    EXPECT_GT(stale, 200);
    EXPECT_GT(fresh, 200);
  }
}

// A neighbour that flies beyond the interaction radius leaves no message behind on a complete
// channel (a fresh one would have been delivered and could not interact): nothing ages into a
// stale neighbour that freezes the receiver. With a limited range the last message is kept
// (what was heard before contact was lost), as §6.3's conservative handling needs.
TEST(Channel, ANeighbourBeyondTheInteractionRadiusLeavesNoStaleMessage) {
  sim::SimConfig c;
  for (const Vec3& p : {Vec3(-1.35, 0.0, 1.0), Vec3(-1.0, 0.0, 1.0)}) {  // 0.35 m: their messages act
    sim::AgentSetup a;
    a.p0 = p;
    c.agents.push_back(a);
  }
  for (const double range : {1e9, 0.8}) {  // 0.8 m: wider than where their messages can act
    SCOPED_TRACE(range);
    c.channel.range = range;
    sim::Simulation s(c);
    s.run_until(0.1);
    ASSERT_EQ(s.inbox(0).size(), 1u);  // heard while close
    s.set_target(1, Vec3(1.7, 0.0, 1.0));
    int stale_steps = 0;
    while (s.time() < 4.0) {
      s.step();
      stale_steps += s.record().agents[0].gov.n_stale > 0;
    }
    ASSERT_GT(s.states()[1].p.x(), 1.5);  // 3 m away: beyond the interaction radius and the range
    if (range > 1e8) {
      EXPECT_EQ(s.inbox(0).size(), 0u);
      EXPECT_EQ(stale_steps, 0);
    } else {
      // Out of range: the old message is kept until it expires (1 s), and it is stale.
      EXPECT_GT(stale_steps, 0);
    }
  }
}

TEST(Simulation, CollisionsAreDetectedAtPhysicsSubstepsNotOnlyAtStepEnds) {
  sim::SimConfig c;
  c.use_governor = false;
  c.physics_rate = 10000.0;  // 20 substeps per control step
  sim::AgentSetup a;
  a.p0 = Vec3(-1.5, 0.0, 1.0);
  c.agents.push_back(a);
  a.p0 = Vec3(1.5, 0.0, 1.0);
  c.agents.push_back(a);
  sim::Simulation s(c);
  s.set_target(0, Vec3(1.5, 0.0, 1.0));
  s.set_target(1, Vec3(-1.5, 0.0, 1.0));
  double first = -1.0;
  for (int k = 0; k < 2000 && first < 0; ++k) {
    s.step();
    for (const auto& v : s.record().violations)
      if (v.b >= 0 && first < 0) first = v.t;
  }
  ASSERT_GT(first, 0.0);
  // Brute force: the same flight, checked after every physics substep from outside.
  sim::Simulation ref(c);
  ref.set_target(0, Vec3(1.5, 0.0, 1.0));
  ref.set_target(1, Vec3(-1.5, 0.0, 1.0));
  double prev_sep = 1e9;
  while (ref.time() < first - 1e-9) {
    ref.step();
    prev_sep = (ref.states()[0].p - ref.states()[1].p).norm();
  }
  // At the end of the control step before the detection they were still apart, so the
  // violation was found at a substep inside the step.
  EXPECT_GE(prev_sep, 2.0 * c.agent_radius - 0.2) << "sanity";
  const double steps = first / 0.002;
  EXPECT_GT(std::abs(steps - std::round(steps)), 1e-6) << "detected only at a step end: t = " << first;
}

// The neighbour list (built through the grid, reused while agents move less than its skin)
// gives exactly what the naive O(N²) loop gives: states, inboxes, distances and violations, step
// by step, while agents cross the lattice so the list must be rebuilt several times.
TEST(NeighbourList, MatchesTheNaiveLoopStepByStepWhileAgentsCrossTheSwarm) {
  // Direct mode, and the governor with tubes (a list over positions) and with spheres (a list
  // over the references).
  for (const int mode : {0, 1, 2}) {
    SCOPED_TRACE(mode);
    const bool governor = mode > 0;
    sim::SimConfig c;
    c.use_governor = governor;
    if (mode == 2) c.governor.protocol = governor::Protocol::Spheres;
    c.channel.delay = 0.004;
    c.channel.loss = 0.1;
    c.channel.range = 1.5;
    c.world.room.min = Vec3(-3.5, -3.5, 0.0);
    c.world.room.max = Vec3(3.5, 3.5, 2.5);
    for (int i = 0; i < 144; ++i) {
      sim::AgentSetup a;
      a.p0 = Vec3(-3.0 + 0.5 * (i % 12), -3.0 + 0.5 * ((i / 12) % 12), 1.2);
      c.agents.push_back(a);
    }
    sim::SimConfig naive_cfg = c;
    naive_cfg.brute_force_neighbours = true;
    sim::Simulation a(c), b(naive_cfg);
    mirror_targets(a, b, 1.2);  // direct mode: they collide
    std::uint64_t violations = 0;
    for (int k = 0; k < 600; ++k) {
      a.step();
      b.step();
      ASSERT_EQ(snapshot(a), snapshot(b)) << "step " << k;
      for (int i = 0; i < a.num_agents(); ++i) {
        const auto& ra = a.record().agents[i];
        const auto& rb = b.record().agents[i];
        ASSERT_EQ(ra.nearest, rb.nearest);
        ASSERT_EQ(ra.nearest_id, rb.nearest_id);
        ASSERT_EQ(ra.violation, rb.violation);
        ASSERT_TRUE(same_inbox(a, b, i)) << "step " << k;
      }
      ASSERT_EQ(a.record().violations.size(), b.record().violations.size());
      for (std::size_t v = 0; v < a.record().violations.size(); ++v) {
        EXPECT_EQ(a.record().violations[v].a, b.record().violations[v].a);
        EXPECT_EQ(a.record().violations[v].b, b.record().violations[v].b);
        EXPECT_EQ(a.record().violations[v].t, b.record().violations[v].t);
      }
      violations += a.record().violations.size();
    }
    // The list was rebuilt as agents moved, but far from every step.
    EXPECT_GT(a.neighbour_list_builds(), 2u);
    EXPECT_LT(a.neighbour_list_builds(), 200u);
    if (!governor) EXPECT_GT(violations, 0u);  // direct mode: the crossing collides
    else EXPECT_EQ(violations, 0u);
  }
}

// With spheres the channel delivers only the messages that can act in the receiver's next update
// (governor::neighbour_can_act). Leaving the others out changes nothing but the inboxes: the same
// flight as with every message in the interaction radius delivered, bit for bit, on a delayed
// channel with a run-time change of the governor and an agent landed and re-armed mid-flight (both
// make the last delivery again for the new references), and on a lossy one. (On a lossy channel
// the two may part when a message that could not act is followed by more than ten lost ones in a
// row: the full inbox keeps the old message, inflated, and the filtered one has nothing; here, as
// in most flights, that does not happen.)
// Asserts that every message in a's inboxes is in b's, from the same sender with the same stamp.
void assert_inboxes_within(const sim::Simulation& a, const sim::Simulation& b, int k) {
  for (int i = 0; i < a.num_agents(); ++i) {
    const auto& ia = a.inbox(i);
    const auto& ib = b.inbox(i);
    std::size_t m = 0;
    for (const auto& msg : ia) {
      while (m < ib.size() && ib[m].sender < msg.sender) ++m;
      ASSERT_LT(m, ib.size()) << "agent " << i << " step " << k;
      ASSERT_EQ(ib[m].sender, msg.sender) << "agent " << i << " step " << k;
      ASSERT_EQ(ib[m].stamp, msg.stamp) << "agent " << i << " step " << k;
    }
  }
}

// Flies an antipodal crossing of 144 agents twice, with the channel's filter and with everything
// in the interaction radius delivered (c: protocol, DSM, loss), and asserts the same states and no
// violation at every step. With `events`: ζ_a widened to `zeta` at steps/3, a landing at steps/2
// and a re-arm at 2·steps/3. each(a, b, k) sees both flights after every step; in_a and in_b count
// their inbox entries.
template <class Fn>
void fly_crossing_filtered_and_all(sim::SimConfig c, int steps, bool events, double zeta, std::size_t& in_a,
                                   std::size_t& in_b, Fn&& each) {
  c.channel.delay = 0.004;
  c.world.room.min = Vec3(-3.5, -3.5, 0.0);
  c.world.room.max = Vec3(3.5, 3.5, 2.5);
  for (int i = 0; i < 144; ++i) {
    sim::AgentSetup a;
    a.p0 = Vec3(-3.0 + 0.5 * (i % 12), -3.0 + 0.5 * ((i / 12) % 12), 0.8 + 0.4 * (i % 3));
    c.agents.push_back(a);
  }
  sim::SimConfig all_cfg = c;
  all_cfg.deliver_all_in_radius = true;
  sim::Simulation a(c), b(all_cfg);
  for (int i = 0; i < a.num_agents(); ++i) {
    const Vec3 r(-a.states()[i].p.x(), -a.states()[i].p.y(), 2.0 - a.states()[i].p.z() + 0.4);
    a.set_target(i, r);
    b.set_target(i, r);
  }
  in_a = in_b = 0;
  for (int k = 0; k < steps; ++k) {
    if (events && k == steps / 3) {  // a run-time change that widens the influence margin
      governor::GovernorConfig g = c.governor;
      g.zeta_a = zeta;
      ASSERT_EQ(a.set_governor_config(g).message, "");
      ASSERT_EQ(b.set_governor_config(g).message, "");
    }
    if (events && k == steps / 2) {  // land one agent, then re-arm it where it is
      a.land(5);
      b.land(5);
    }
    if (events && k == 2 * steps / 3) {
      a.arm(5);
      b.arm(5);
      a.set_target(5, Vec3(0.0, 0.0, 1.5));
      b.set_target(5, Vec3(0.0, 0.0, 1.5));
    }
    a.step();
    b.step();
    ASSERT_EQ(snapshot(a), snapshot(b)) << "step " << k;
    ASSERT_EQ(a.record().violations.size(), 0u) << "step " << k;
    for (int i = 0; i < a.num_agents(); ++i) {
      in_a += a.inbox(i).size();
      in_b += b.inbox(i).size();
    }
    each(a, b, k);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// Fixed spheres (docs/theory.md §6.1): what is delivered is a subset of everything within the
// interaction radius. Adaptive spheres (§6.4) bound the reach by the broadcast radii instead, which
// is not a subset of the interaction radius (nor the reverse); the flight is the same either way.
TEST(Channel, SpheresDeliverOnlyWhatCanActAndFlyTheSameAsWithEverythingDelivered) {
  for (const bool adaptive : {false, true}) {
    for (const double loss : {0.0, 0.1}) {
      SCOPED_TRACE(loss);
      SCOPED_TRACE(adaptive);
      sim::SimConfig c;
      c.governor.protocol = governor::Protocol::Spheres;
      c.governor.sphere_adaptive = adaptive;
      c.governor.sphere_radius = adaptive ? 0.4 : 0.2;
      c.channel.loss = loss;
      std::size_t in_a = 0, in_b = 0;
      fly_crossing_filtered_and_all(c, 600, loss == 0.0, 0.5, in_a, in_b,
                                    [&](const sim::Simulation& a, const sim::Simulation& b, int k) {
                                      // What was delivered is a subset of everything in radius.
                                      if (!adaptive) assert_inboxes_within(a, b, k);
                                    });
      // Fixed spheres: the filter leaves out most of the interaction radius, but not everything.
      // Adaptive spheres of up to 0.4 m around moving references reach about as far as the
      // interaction radius: no saving is claimed for them.
      EXPECT_GT(in_a, 0u);
      if (!adaptive) {
        EXPECT_LT(2 * in_a, in_b) << in_a << " of " << in_b;
      }
      std::printf("adaptive %d, loss %.1f: %zu of %zu messages delivered\n", adaptive, loss, in_a, in_b);
    }
  }
}

// Tubes (governor::TubeReach, docs/theory.md §6.3): the filter by the capsules' midpoints and
// reaches leaves out most of what the interaction radius of the mean extent delivers, and the
// flight is the same bit for bit, every DSM, on a complete and a lossy, delayed channel, through
// the crossing, a run-time change of ζ_a, a landing and a re-arm.
TEST(Channel, TubesDeliverOnlyWhatCanActAndFlyTheSameAsWithEverythingDelivered) {
  for (const governor::DsmType dsm :
       {governor::DsmType::Lyapunov, governor::DsmType::Trajectory, governor::DsmType::Invariance}) {
    for (const double loss : {0.0, 0.1}) {
      SCOPED_TRACE(loss);
      SCOPED_TRACE(governor::kDsmTypeNames[static_cast<int>(dsm)]);
      sim::SimConfig c;
      c.governor.protocol = governor::Protocol::Tubes;
      c.governor.dsm = dsm;
      c.channel.loss = loss;
      const int steps = dsm == governor::DsmType::Trajectory ? 300 : 600;
      std::size_t in_a = 0, in_b = 0;
      fly_crossing_filtered_and_all(c, steps, loss == 0.0, 0.4, in_a, in_b,
                                    [](const sim::Simulation&, const sim::Simulation&, int) {});
      EXPECT_GT(in_a, 0u);
      EXPECT_LT(2 * in_a, in_b) << in_a << " of " << in_b;
      std::printf("%s, loss %.1f: %zu of %zu messages delivered\n", governor::kDsmTypeNames[static_cast<int>(dsm)],
                  loss, in_a, in_b);
    }
  }
}

// On a complete channel (no loss, unlimited range) the delivery skips merging with the old inbox.
// The same flight with a finite range that every pair is within (which takes the merge) gives the
// same states, step by step, and the same messages: a finite range widens the filter by the time
// allowed to hear a newcomer (governor::TubeReach), so its inboxes hold those of the complete
// channel, with the same stamps, and a few more that cannot act.
TEST(Channel, ACompleteChannelNeedsNoMerge) {
  sim::SimConfig c;  // tubes
  c.channel.delay = 0.004;
  c.world.room.min = Vec3(-2.5, -2.5, 0.0);
  c.world.room.max = Vec3(2.5, 2.5, 2.5);
  for (int i = 0; i < 64; ++i) {
    sim::AgentSetup a;
    a.p0 = Vec3(-2.0 + 0.35 * (i % 8), -2.0 + 0.35 * (i / 8), 1.0 + 0.3 * (i % 2));
    c.agents.push_back(a);
  }
  sim::SimConfig merged = c;
  merged.channel.range = 1e7;  // finite, but beyond every pair
  sim::Simulation a(c), b(merged);
  mirror_targets(a, b, 1.2);
  std::size_t total = 0;
  for (int k = 0; k < 400; ++k) {
    a.step();
    b.step();
    ASSERT_EQ(snapshot(a), snapshot(b)) << "step " << k;
    assert_inboxes_within(a, b, k);
    if (HasFatalFailure()) return;
    for (int i = 0; i < a.num_agents(); ++i) total += a.inbox(i).size();
  }
  EXPECT_GT(total, 400u * 64u);  // neighbours were heard
}

// The landing column check counts a neighbour's tube along its whole axis below the landing body,
// not only at its ends and position.
TEST(Landing, ColumnCheckSeesATubePassingUnderneath) {
  governor::Message m;
  m.sender = 1;
  m.stamp = 0.0;
  m.radius = 0.05;
  m.p = m.v = Vec3(0.8, 0.0, 0.3);
  m.p0 = Vec3(-0.8, 0.0, 0.3);  // axis from -0.8 to 0.8 m in x, right under the column at x = 0
  m.p1 = Vec3(0.8, 0.0, 0.3);
  const governor::Message* box[1] = {&m};
  const Vec3 ref(0.0, 0.0, 0.4);
  EXPECT_FALSE(sim::landing_column_clear(ref, 0.5, 0.1, 0, box));
  // The same tube above the landing body's top does not block the descent.
  m.p0.z() = m.p1.z() = m.p.z() = m.v.z() = 0.7;
  EXPECT_TRUE(sim::landing_column_clear(ref, 0.5, 0.1, 0, box));
  // A slanted tube: only its part below the top counts (here it leaves the column's reach).
  m.p0 = Vec3(-0.1, 0.0, 0.9);
  m.p1 = Vec3(1.0, 0.0, 0.1);
  m.p = m.v = m.p1;
  EXPECT_TRUE(sim::landing_column_clear(ref, 0.5, 0.1, 0, box));
  m.p0 = Vec3(0.0, 0.0, 0.1);  // now its low end is under the column
  EXPECT_FALSE(sim::landing_column_clear(ref, 0.5, 0.1, 0, box));
  // Far to the side: clear; its own message: skipped.
  m.p0 = m.p1 = m.p = m.v = Vec3(0.0, 0.6, 0.2);
  EXPECT_TRUE(sim::landing_column_clear(ref, 0.5, 0.1, 0, box));
  m.p0 = m.p1 = m.p = m.v = Vec3(0.0, 0.1, 0.2);
  EXPECT_FALSE(sim::landing_column_clear(ref, 0.5, 0.1, 0, box));
  EXPECT_TRUE(sim::landing_column_clear(ref, 0.5, 0.1, 1, box));
}
