// The stall diagnostic (sim::StallConfig, AgentRecord::stalled): a governed agent whose reference
// stops approaching a target it has not reached is reported after StallConfig::time, and not
// before; free flight, arrival and direct mode never report a stall.
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

using namespace derg;

namespace {

// Agent 0 aims through agent 1, which hovers in its way on the same line: 0's reference stops
// at 1's influence margin, short of the target.
sim::SimConfig blocked_pair() {
  sim::SimConfig c;
  c.world.room.min = Vec3(-3, -1, 0);
  c.world.room.max = Vec3(3, 1, 2.5);
  sim::AgentSetup a, b;
  a.p0 = Vec3(-1.0, 0.0, 1.2);
  b.p0 = Vec3(0.5, 0.0, 1.2);
  c.agents = {a, b};
  c.governor.alpha_a = 0.0;  // no circulation: it cannot go round
  return c;
}

TEST(Stall, ABlockedAgentIsReportedAfterTheStallTime) {
  sim::SimConfig c = blocked_pair();
  sim::Simulation s(c);
  s.set_target(0, Vec3(0.5, 0.0, 1.2));  // inside agent 1
  double first = -1, far_at_first = 0;
  bool ever1 = false;
  while (s.time() < 8.0) {
    s.step();
    const sim::AgentRecord& a = s.record().agents[0];
    ever1 = ever1 || s.record().agents[1].stalled;
    if (a.stalled && first < 0) {
      first = s.record().t;
      far_at_first = (a.v - a.gov.r_clamped).norm();
      // Reported once StallConfig::time has passed without progress, never sooner.
      EXPECT_GT(a.stalled_for, c.stall.time);
      EXPECT_LE(a.stalled_for, c.stall.time + 0.0021);
    }
  }
  ASSERT_GT(first, 0.0) << "the blocked agent was never reported";
  EXPECT_GT(far_at_first, c.stall.away);
  EXPECT_TRUE(s.record().agents[0].stalled);  // still blocked at the end
  EXPECT_FALSE(ever1) << "the hovering agent has reached its target";
  // A new target it can reach clears the report at once, and it arrives without one.
  s.set_target(0, Vec3(-1.5, 0.0, 1.2));
  bool stalled_again = false;
  for (int k = 0; k < 2500; ++k) {
    s.step();
    stalled_again = stalled_again || s.record().agents[0].stalled;
  }
  EXPECT_FALSE(stalled_again);
  EXPECT_LT((s.states()[0].p - Vec3(-1.5, 0.0, 1.2)).norm(), 0.05);
}

TEST(Stall, DirectModeAndFreeFlightAreNeverStalled) {
  for (bool governed : {true, false}) {
    sim::SimConfig c = blocked_pair();
    c.use_governor = governed;
    sim::Simulation s(c);
    s.set_target(0, Vec3(-1.0, 0.8 - 0.2, 2.0));  // free path
    s.set_target(1, Vec3(2.5, 0.0, 1.2));
    for (int k = 0; k < 3000; ++k) {
      s.step();
      for (const sim::AgentRecord& a : s.record().agents) ASSERT_FALSE(a.stalled) << "t = " << s.record().t;
    }
  }
}

TEST(Stall, TheStallTimeIsASetting) {
  sim::SimConfig c = blocked_pair();
  c.stall.time = 3.0;
  sim::Simulation s(c);
  s.set_target(0, Vec3(0.5, 0.0, 1.2));
  double first = -1;
  // 12 s: with the model-gap margin (docs/robustness.md §5) the blocked reference creeps towards
  // its limit for longer before it stops making progress.
  while (s.time() < 12.0 && first < 0) {
    s.step();
    if (s.record().agents[0].stalled) first = s.record().agents[0].stalled_for;
  }
  ASSERT_GT(first, 0.0);
  EXPECT_GT(first, 3.0);
  c.stall.time = 0.0;
  EXPECT_NE(c.validate().message.find("stall.time"), std::string::npos);
}

}  // namespace
