// Simulation snapshots (core/sim/snapshot.h, docs/history.md): restoring one and stepping on
// gives the step records the run gave from there, bit for bit, on a lossy, delayed,
// range-limited channel with measurement noise, landing, re-arming, a DSM change and the
// governor switched off and on.
#include "core/sim/simulation.h"
#include "tests/sim/record_bytes.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

using namespace derg;

namespace {

sim::SimConfig swarm(governor::Protocol protocol) {
  sim::SimConfig c;
  c.world.room.min = Vec3(-4.0, -4.0, 0.0);
  c.world.room.max = Vec3(4.0, 4.0, 3.0);
  for (int i = 0; i < 16; ++i) {  // a 4 × 4 grid at 0.5 m, at two heights
    sim::AgentSetup a;
    a.p0 = Vec3(-0.75 + 0.5 * (i % 4), -0.75 + 0.5 * (i / 4 % 4), i % 2 ? 1.0 : 1.5);
    c.agents.push_back(a);
  }
  c.governor.protocol = protocol;
  c.seed = 11;
  c.noise.position_std = 0.002;
  c.noise.velocity_std = 0.01;
  c.channel.loss = 0.3;
  c.channel.delay = 0.004;
  c.channel.range = 2.0;  // the swarm spreads out of range and of reach: the memory is used
  return c;
}

// The operator's commands before step k (the same for every run that flies step k).
void commands(sim::Simulation& s, std::uint64_t k) {
  const int n = s.num_agents();
  if (k == 20)  // spreading out: neighbours leave each other's reach and range
    for (int i = 0; i < n; ++i) s.set_target(i, Vec3(7.0 * s.states()[i].p.x(), 7.0 * s.states()[i].p.y(), 1.25));
  if (k == 300) s.land(3);
  if (k == 500) {
    governor::GovernorConfig g = s.config().governor;
    g.dsm = governor::DsmType::OptimalLyapunov;
    ASSERT_EQ(s.set_governor_config(g).message, "");
  }
  if (k == 700) {
    s.arm(3);
    s.set_target(3, Vec3(0.3, 0.2, 1.4));
  }
  if (k == 950) s.set_use_governor(false);
  if (k == 965) s.set_use_governor(true);
  if (k == 1000) s.set_target(5, Vec3(0.0, 0.0, 1.0));
}

// Other commands: a future that is discarded.
void other_commands(sim::Simulation& s, std::uint64_t k) {
  if (k % 40 == 0) s.set_target(static_cast<int>(k / 40) % s.num_agents(), Vec3(0.0, 0.0, 2.0));
  if (k == 1000) s.emergency_stop(5);
}

class SnapshotTest : public ::testing::TestWithParam<governor::Protocol> {};

TEST_P(SnapshotTest, RestoredRunContinuesBitForBit) {
  const sim::SimConfig cfg = swarm(GetParam());
  constexpr std::uint64_t kT = 1250, kT0 = 900, kT1 = 1150;
  // Run A: straight through.
  sim::Simulation a(cfg);
  std::vector<std::vector<unsigned char>> rec_a;
  for (std::uint64_t k = 0; k < kT; ++k) {
    commands(a, k);
    a.step();
    rec_a.push_back(test::record_bytes(a.record()));
  }
  // Run B: the same to kT0 (snapshot there), then another future up to kT1.
  sim::Simulation b(cfg);
  sim::SimSnapshot snap;
  for (std::uint64_t k = 0; k < kT1; ++k) {
    if (k == kT0) b.save(snap);
    if (k < kT0) commands(b, k);
    else other_commands(b, k);
    b.step();
  }
  ASSERT_NE(test::record_bytes(b.record()), rec_a[kT1 - 1]) << "the discarded future must differ";
  // The snapshot holds the channel's whole state: kept copies and memory are in use.
  EXPECT_FALSE(snap.channel.held.empty());
  EXPECT_FALSE(snap.channel.mem.empty());
  ASSERT_EQ(b.restore(snap).message, "");
  EXPECT_EQ(b.step_count(), kT0);
  // Restored into a fresh simulation too: nothing outside the snapshot matters.
  sim::Simulation c(cfg);
  ASSERT_EQ(c.restore(snap).message, "");
  for (std::uint64_t k = kT0; k < kT; ++k) {
    commands(b, k);
    commands(c, k);
    b.step();
    c.step();
    ASSERT_EQ(test::record_bytes(b.record()), rec_a[k]) << "step " << k;
    ASSERT_EQ(test::record_bytes(c.record()), rec_a[k]) << "step " << k << " (fresh simulation)";
  }
  EXPECT_EQ(b.violation_count(), a.violation_count());
  EXPECT_EQ(b.config().governor.dsm, governor::DsmType::OptimalLyapunov);
  for (int i = 0; i < a.num_agents(); ++i) {
    ASSERT_EQ(a.inbox(i).size(), b.inbox(i).size()) << "agent " << i;
    for (std::size_t m = 0; m < a.inbox(i).size(); ++m) {
      EXPECT_EQ(a.inbox(i)[m].sender, b.inbox(i)[m].sender);
      EXPECT_EQ(a.inbox(i)[m].stamp, b.inbox(i)[m].stamp);
      EXPECT_EQ(a.inbox(i)[m].p1, b.inbox(i)[m].p1);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Protocols, SnapshotTest,
                         ::testing::Values(governor::Protocol::Spheres, governor::Protocol::Tubes),
                         [](const ::testing::TestParamInfo<governor::Protocol>& p) {
                           return std::string(p.param == governor::Protocol::Spheres ? "Spheres" : "Tubes");
                         });

TEST(Snapshot, RestoringAnotherSwarmIsRefusedWithAMessage) {
  sim::SimConfig small = swarm(governor::Protocol::Tubes);
  small.agents.resize(4);
  sim::Simulation a(swarm(governor::Protocol::Tubes)), b(small);
  a.step();
  sim::SimSnapshot s;
  a.save(s);
  const Vec3 p = b.states()[0].p;
  const Error e1 = b.restore(s);
  EXPECT_NE(e1.message.find("16 agents"), std::string::npos) << e1.message;
  EXPECT_EQ(b.states()[0].p, p);  // unchanged
  EXPECT_EQ(b.step_count(), 0u);
  // Another channel delay: a ring of another length.
  sim::SimConfig slow = swarm(governor::Protocol::Tubes);
  slow.channel.delay = 0.02;
  sim::Simulation d(slow);
  const Error e2 = d.restore(s);
  EXPECT_NE(e2.message.find("channel"), std::string::npos) << e2.message;
  EXPECT_GT(s.bytes(), 16 * sizeof(sim::AgentRecord));
}

}  // namespace
