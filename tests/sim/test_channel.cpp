// The simulated radio channel on its own (core/sim/channel.h): delay in whole steps, loss
// probability, range, the delivery filter, memory of unheard neighbours, determinism. The
// agents do not fly here: the test sets their references, positions and messages by hand.
#include "core/sim/channel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace derg;

namespace {

constexpr double kTs = 0.002;  // governor period of these tests, s

// A hand-driven swarm: governor states and true states, and the channel's view of them.
struct Swarm {
  governor::ModelPtr model;
  std::vector<governor::State> gov;
  std::vector<model::QuadState> states;

  Swarm(const std::vector<Vec3>& p, governor::Protocol protocol = governor::Protocol::Tubes) {
    governor::GovernorConfig g;
    g.protocol = protocol;
    g.zeta_a = 0.3;  // the tests' neighbours, 0.5 m apart, within reach of each other
    world::World w;
    w.room.min = Vec3(-50, -50, 0);
    w.room.max = Vec3(50, 50, 3);
    Error err;
    model = governor::make_model(g, w, model::VehicleParams{}, control::LeeGains{}, 0.1, err);
    EXPECT_TRUE(model) << err.message;
    gov.resize(p.size());
    states.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      governor::reset(*model, gov[i], p[i]);
      states[i].p = p[i];
      stamp(static_cast<int>(i), 0);
    }
  }
  // Agent i broadcasts at governor step k from where it is.
  void stamp(int i, std::uint64_t k) {
    governor::Message& m = gov[i].last_msg;
    m.sender = i;
    m.stamp = static_cast<double>(k) * kTs;
    m.v = m.p = m.p0 = m.p1 = gov[i].v;
  }
  void move(int i, const Vec3& p) {
    gov[i].v = p;
    states[i].p = p;
  }
  sim::ChannelInput input() const { return sim::ChannelInput{model.get(), gov, states}; }
  // Every agent broadcasts at step k; the channel exchanges.
  void exchange(sim::Channel& ch, std::uint64_t k) {
    for (int i = 0; i < static_cast<int>(gov.size()); ++i) stamp(i, k);
    ch.exchange(input(), k);
  }
};

// The stamp of receiver i's message from sender j (-1: none).
double stamp_from(const sim::Channel& ch, int i, int j) {
  for (const governor::Message* m : ch.inbox(i))
    if (m->sender == j) return m->stamp;
  return -1.0;
}

}  // namespace

TEST(RadioChannel, DelaysMessagesByWholeGovernorSteps) {
  Swarm s({Vec3(0, 0, 1), Vec3(0.5, 0, 1)});
  sim::ChannelConfig c;
  c.delay = 0.01;  // 5 steps
  sim::RadioChannel ch(c, kTs, 1);
  EXPECT_EQ(ch.delay_steps(), 5);
  ch.reset(2);
  ch.seed(s.input(), 0);
  EXPECT_EQ(stamp_from(ch, 0, 1), 0.0);      // the seed: everyone's message at t = 0
  for (std::uint64_t k = 0; k <= 40; ++k) {  // the simulation exchanges from step 0 on
    s.exchange(ch, k);
    // After the exchange of step k the receivers hold what was sent at k − 5 (the seed before).
    const double want = k >= 5 ? static_cast<double>(k - 5) * kTs : 0.0;
    ASSERT_EQ(stamp_from(ch, 0, 1), want) << "step " << k;
    ASSERT_EQ(stamp_from(ch, 1, 0), want) << "step " << k;
    ASSERT_EQ(stamp_from(ch, 0, 0), -1.0);  // no message to oneself
  }
}

TEST(RadioChannel, LosesEachMessageWithTheConfiguredProbability) {
  for (const double loss : {0.0, 0.3, 0.9}) {
    SCOPED_TRACE(loss);
    Swarm s({Vec3(0, 0, 1), Vec3(0.5, 0, 1), Vec3(0.25, 0.433, 1)});  // 0.5 m apart: all can act
    sim::ChannelConfig c;
    c.loss = loss;
    sim::RadioChannel ch(c, kTs, 7);
    ch.reset(3);
    ch.seed(s.input(), 0);
    int fresh = 0, links = 0;
    const int steps = 4000;
    for (int k = 0; k <= steps; ++k) {
      s.exchange(ch, static_cast<std::uint64_t>(k));
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          if (i == j) continue;
          ++links;
          fresh += stamp_from(ch, i, j) == k * kTs;
          // A lost message leaves the last one heard (memory), never nothing.
          ASSERT_GE(stamp_from(ch, i, j), 0.0);
        }
    }
    const double heard = static_cast<double>(fresh) / links;
    // Binomial: 24000 draws, 4 σ ≤ 0.013.
    EXPECT_NEAR(heard, 1.0 - loss, 0.015);
  }
}

TEST(RadioChannel, DeliversOnlyWithinRange) {
  // 0.4 m apart along x, 0.6 m along y: a range of 0.5 m hears the first pair only.
  Swarm s({Vec3(0, 0, 1), Vec3(0.4, 0, 1), Vec3(0, 0.6, 1)});
  sim::ChannelConfig c;
  c.range = 0.5;
  sim::RadioChannel ch(c, kTs, 1);
  ch.reset(3);
  ch.seed(s.input(), 0);
  for (std::uint64_t k = 0; k <= 10; ++k) s.exchange(ch, k);
  EXPECT_EQ(stamp_from(ch, 0, 1), 10 * kTs);
  EXPECT_EQ(stamp_from(ch, 1, 0), 10 * kTs);
  EXPECT_EQ(stamp_from(ch, 0, 2), -1.0);
  EXPECT_EQ(stamp_from(ch, 2, 0), -1.0);
  EXPECT_EQ(stamp_from(ch, 1, 2), -1.0);
}

TEST(RadioChannel, SpheresFilterOutWhatCannotAct) {
  // With spheres a message is delivered iff it can act in the receiver's next update
  // (governor::neighbour_can_act): near yes, far no; moving the far one closer delivers it.
  Swarm s({Vec3(0, 0, 1), Vec3(0.6, 0, 1), Vec3(6.0, 0, 1)}, governor::Protocol::Spheres);
  sim::RadioChannel ch(sim::ChannelConfig{}, kTs, 1);
  ch.reset(3);
  ch.seed(s.input(), 0);
  for (std::uint64_t k = 0; k <= 5; ++k) s.exchange(ch, k);
  const double t_read = 6 * kTs;
  for (int j : {1, 2}) {
    const bool acts = governor::neighbour_can_act(*s.model, s.gov[0].v, s.gov[j].last_msg.v, s.gov[j].last_msg.stamp,
                                                  t_read, kTs, false);
    EXPECT_EQ(stamp_from(ch, 0, j) >= 0.0, acts) << "sender " << j;
  }
  EXPECT_GE(stamp_from(ch, 0, 1), 0.0);
  EXPECT_EQ(stamp_from(ch, 0, 2), -1.0);
  s.move(2, Vec3(0.0, 0.6, 1));
  s.exchange(ch, 6);
  EXPECT_EQ(stamp_from(ch, 0, 2), 6 * kTs);
}

TEST(RadioChannel, TubesFilterByTheCapsules) {
  // Tubes (governor::TubeReach): delivered iff the midpoints of the receiver's newest capsule and
  // the sender's lie within the reach of the two capsules at the message's age. A point object
  // just inside the reach is heard, one just outside is not; a far sender whose long capsule
  // comes close is heard, and so is everyone once the filter delivers all within the radius.
  Swarm probe({Vec3(0, 0, 1)});
  const governor::TubeReach tr = governor::tube_reach(*probe.model, kTs, false);
  ASSERT_TRUE(tr.exact);
  const governor::TubeObject point = tr.object(probe.gov[0].last_msg);
  const double r = tr.reach(point, point, kTs);  // stamped at step 1, read by the update of step 2
  EXPECT_GT(r, 2 * 0.1 + 0.3);                   // 2R + ζ_a and the inflation
  EXPECT_LT(r, 0.6);
  for (const bool all : {false, true}) {
    SCOPED_TRACE(all);
    Swarm s({Vec3(0, 0, 1), Vec3(r - 0.01, 0, 1), Vec3(0, r + 0.01, 1), Vec3(0, -3.0, 1)});
    sim::RadioChannel ch(sim::ChannelConfig{}, kTs, 1, sim::RadioOptions{false, all});
    ch.reset(4);
    ch.seed(s.input(), 0);
    for (int i = 0; i < 4; ++i) s.stamp(i, 1);
    // Agent 3's capsule reaches from its position to 0.2 m of agent 0.
    s.gov[3].last_msg.p1 = Vec3(0, -0.2, 1);
    ch.exchange(s.input(), 1);
    EXPECT_EQ(stamp_from(ch, 0, 1), kTs);
    EXPECT_EQ(stamp_from(ch, 0, 2), all ? kTs : -1.0);
    EXPECT_EQ(stamp_from(ch, 0, 3), kTs);
  }
}

TEST(RadioChannel, SameSeedSameDeliveriesOtherSeedOthers) {
  auto run = [](std::uint64_t seed) {
    Swarm s({Vec3(0, 0, 1), Vec3(0.5, 0, 1), Vec3(0, 0.5, 1), Vec3(0.5, 0.5, 1)});
    sim::ChannelConfig c;
    c.loss = 0.5;
    c.delay = 0.004;
    sim::RadioChannel ch(c, kTs, seed);
    ch.reset(4);
    ch.seed(s.input(), 0);
    std::vector<double> out;
    for (std::uint64_t k = 0; k <= 300; ++k) {
      s.exchange(ch, k);
      for (int i = 0; i < 4; ++i)
        for (const governor::Message* m : ch.inbox(i)) out.push_back(m->stamp + 1000.0 * m->sender);
    }
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}
