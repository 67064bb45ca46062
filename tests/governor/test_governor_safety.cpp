// Closed-loop safety tests of the governor in sim::Simulation (seeded, deterministic):
// (i) target inside a wall, (ii) 3 m step: thrust within limits, (iii) head-on swaps,
// (iv) nine-agent letters, (vi) delayed and lossy channel, (vii) direct mode collides.
#include "core/governor/governor_model.h"
#include "tests/governor/sim_helpers.h"

#include <gtest/gtest.h>

using namespace derg;
using namespace derg::governor;
using namespace derg::govtest;

namespace {

constexpr std::array<DsmType, 4> kDsms{DsmType::Lyapunov, DsmType::OptimalLyapunov, DsmType::Trajectory,
                                       DsmType::Invariance};
constexpr std::array<Protocol, 2> kProtos{Protocol::Spheres, Protocol::Tubes};

std::string name(DsmType d, Protocol p) {
  return std::string(kDsmTypeNames[static_cast<int>(d)]) + "/" + kProtocolNames[static_cast<int>(p)];
}

}  // namespace

// (i) One agent, target inside the +x wall: v stops at the δ layer, the body never touches.
TEST(Safety, TargetInsideWallStopsAtDeltaLayer) {
  for (DsmType d : kDsms)
    for (Protocol p : {Protocol::Tubes}) {
      sim::SimConfig c = base_config(d, p, {Vec3(0.5, 0.0, 1.0)});
      sim::Simulation s(c);
      s.set_target(0, Vec3(2.6, 0.3, 1.0));  // beyond the wall at x = 2
      Metrics m;
      double max_vx = -1e9;
      while (s.time() < 4.0) {
        s.step();
        m.take(s);
        max_vx = std::max(max_vx, s.governor_states()[0].v.x());
      }
      const double layer = 2.0 - c.agent_radius - c.governor.delta_w;
      std::printf("(i) %s: max v_x %.4f (δ layer %.4f), final p_x %.4f, min clearance %.4f m\n", name(d, p).c_str(),
                  max_vx, layer, s.states()[0].p.x(), m.min_clear);
      EXPECT_EQ(m.violations, 0u) << name(d, p);
      EXPECT_GT(m.min_clear, 0.0) << name(d, p);
      // v never enters the δ layer; the target is clamped to the layer (§11 item 11), so v rests
      // where the linear attraction (r − v)/η balances the wall ramp: within η of the layer.
      // With the position margin μ_p (the model gap's, docs/robustness.md §5) the clamp box is
      // μ_p farther in, and so is where v rests.
      EXPECT_LE(max_vx, layer + 1e-6) << name(d, p);
      EXPECT_NEAR(s.states()[0].p.x(), layer - s.governor_model().err_p, c.governor.eta) << name(d, p);
    }
}

// (ii) A target 3 m away set in one step: every motor command within [f_min, f_max], the
// controller's requested total thrust stays inside the motor limits, and the agent arrives.
TEST(Safety, ThreeMetreStepKeepsThrustWithinLimits) {
  for (DsmType d : kDsms)
    for (Protocol p : kProtos) {
      sim::SimConfig c = base_config(d, p, {Vec3(-1.5, -1.0, 0.6)});
      const Vec3 goal(1.4, 0.2, 1.8);  // 3.3 m away, with a climb
      sim::Simulation s(c);
      s.set_target(0, goal);
      Metrics m;
      const double t = run_until_arrived(s, {goal}, 0.05, 12.0, m);
      const model::VehicleParams& prm = c.agents[0].params;
      std::printf("(ii) %s: arrived %.2f s, thrust [%.3f, %.3f] N (motors [%.3f, %.3f] N), saturated steps %d\n",
                  name(d, p).c_str(), t, m.min_thrust, m.max_thrust, m.min_fcmd, m.max_fcmd, m.saturated_steps);
      EXPECT_GT(t, 0.0) << name(d, p);
      EXPECT_EQ(m.violations, 0u) << name(d, p);
      EXPECT_GE(m.min_fcmd, prm.f_min) << name(d, p);
      EXPECT_LE(m.max_fcmd, prm.f_max) << name(d, p);
      EXPECT_LE(m.max_thrust, 4.0 * prm.f_max) << name(d, p);
      EXPECT_GE(m.min_thrust, 4.0 * prm.f_min) << name(d, p);
      EXPECT_EQ(m.saturated_steps, 0) << name(d, p);
    }
}

// (iii) Two agents head-on, four agents swapping across the room: no pair ever closer than 2R,
// everybody arrives (circulation prevents deadlock).
TEST(Safety, HeadOnSwapsTwoAndFourAgents) {
  const std::vector<Vec3> two{Vec3(-1.2, 0.0, 1.0), Vec3(1.2, 0.0, 1.0)};
  const std::vector<Vec3> four{Vec3(-1.3, -1.3, 1.0), Vec3(1.3, -1.3, 1.0), Vec3(1.3, 1.3, 1.0), Vec3(-1.3, 1.3, 1.0)};
  for (DsmType d : kDsms)
    for (Protocol p : kProtos)
      for (const std::vector<Vec3>* set : std::array<const std::vector<Vec3>*, 2>{&two, &four}) {
        const std::vector<Vec3>& st = *set;
        const int n = static_cast<int>(st.size());
        sim::Simulation s(base_config(d, p, st));
        std::vector<Vec3> goal(n);
        for (int i = 0; i < n; ++i) goal[i] = st[(i + n / 2) % n];  // opposite position
        for (int i = 0; i < n; ++i) s.set_target(i, goal[i]);
        Metrics m;
        const double t = run_until_arrived(s, goal, 0.05, 25.0, m);
        std::printf("(iii) %d agents %s: arrived %.2f s, min separation %s, violations %llu\n", n, name(d, p).c_str(),
                    t, sep_text(m.min_sep).c_str(), static_cast<unsigned long long>(m.violations));
        EXPECT_EQ(m.violations, 0u) << n << " " << name(d, p);
        EXPECT_GE(m.min_sep, 0.2) << n << " " << name(d, p);
        EXPECT_GT(t, 0.0) << n << " " << name(d, p);
      }
}

// (vii) Direct mode (no governor) on the same swaps collides: the scenario is hard.
TEST(Safety, DirectModeCollidesOnHeadOnSwap) {
  const std::vector<Vec3> two{Vec3(-1.2, 0.0, 1.0), Vec3(1.2, 0.0, 1.0)};
  sim::SimConfig c = base_config(DsmType::OptimalLyapunov, Protocol::Tubes, two);
  c.use_governor = false;
  sim::Simulation s(c);
  s.set_target(0, two[1]);
  s.set_target(1, two[0]);
  Metrics m;
  run(s, 4.0, m);
  std::printf("(vii) direct mode: min separation %s, violations %llu\n", sep_text(m.min_sep).c_str(),
              static_cast<unsigned long long>(m.violations));
  EXPECT_GT(m.violations, 0u);
  EXPECT_LT(m.min_sep, 0.2);
}

// (iv) Nine agents forming letters one after another (3x3 start grid, formations in the
// vertical x-z plane and the horizontal plane).
// Runs the four letters for the given protocols; returns letters formed per (dsm, protocol).
void nine_agent_letters(const std::vector<Protocol>& protos, int expect_formed) {
  std::vector<Vec3> start;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) start.push_back(Vec3(-0.9 + 0.9 * i, -0.9 + 0.9 * j, 0.8));
  // Letters of nine points on a 0.8 m grid in the vertical plane y = 0 (columns x = −1.6 … 1.6,
  // rows z = 0.5, 1.3, 2.1): spacing ≥ 0.8 m > 2R + 2S + δ_a, so every protocol can form them.
  auto vert = [](std::initializer_list<std::pair<int, int>> pts) {
    std::vector<Vec3> out;
    for (auto [col, row] : pts) out.push_back(Vec3(-1.6 + 0.8 * col, 0.0, 0.5 + 0.8 * row));
    return out;
  };
  const std::vector<Vec3> H = vert({{0, 0}, {0, 1}, {0, 2}, {4, 0}, {4, 1}, {4, 2}, {1, 1}, {2, 1}, {3, 1}});
  const std::vector<Vec3> U = vert({{0, 2}, {0, 1}, {0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {4, 1}, {4, 2}});
  const std::vector<Vec3> E = vert({{1, 0}, {1, 1}, {1, 2}, {2, 2}, {3, 2}, {2, 1}, {3, 1}, {2, 0}, {3, 0}});
  // Horizontal "O": a ring of eight at 1.2 m height plus its centre.
  std::vector<Vec3> O;
  for (int k = 0; k < 9; ++k) {
    const double a = 2.0 * M_PI * k / 8.0;
    O.push_back(k < 8 ? Vec3(1.3 * std::cos(a), 1.3 * std::sin(a), 1.2) : Vec3(0, 0, 1.2));
  }
  for (DsmType d : kDsms)
    for (Protocol p : protos) {
      sim::Simulation s(base_config(d, p, start));
      Metrics m;
      int arrived = 0;
      for (const std::vector<Vec3>* letter : std::array<const std::vector<Vec3>*, 4>{&H, &U, &E, &O}) {
        for (int i = 0; i < 9; ++i) s.set_target(i, (*letter)[i]);
        const double t0 = s.time();
        const double t = run_until_arrived(s, *letter, 0.08, t0 + 15.0, m, 0.2);
        arrived += t > 0.0;
        if (t < 0.0) {
          double worst = 0.0;
          int wi = -1;
          for (int i = 0; i < 9; ++i) {
            const double e = (s.states()[i].p - (*letter)[i]).norm();
            if (e > worst) worst = e, wi = i;
          }
          const Diagnostics& g = s.record().agents[wi].gov;
          std::printf(
              "    letter not formed in 15 s: agent %d is %.3f m from its target (v %.2f %.2f %.2f), "
              "active DSM %s, delta %.3f, |rho| %.3f, projected %d (%d), worst neighbour %d slack %.3f\n",
              wi, worst, g.v.x(), g.v.y(), g.v.z(), g.active >= 0 ? kDsmNames[g.active] : "none", g.delta, g.rho.norm(),
              g.projected, g.n_projection, g.active_neighbour, g.min_agent_slack);
        }
      }
      std::printf("(iv) 9 agents %s: %d/4 letters formed by %.1f s, min separation %s, violations %llu\n",
                  name(d, p).c_str(), arrived, s.time(), sep_text(m.min_sep).c_str(),
                  static_cast<unsigned long long>(m.violations));
      EXPECT_EQ(m.violations, 0u) << name(d, p);
      EXPECT_GE(arrived, expect_formed) << name(d, p);
    }
}

TEST(Safety, NineAgentLettersTubesNoViolationAllFormed) { nine_agent_letters({Protocol::Tubes}, 4); }

// The sphere protocol forms all four letters too. The U is the hard one: it swaps the top and
// bottom of the column next to the −x wall, where §2.4's xy circulation vanishes for a neighbour
// straight above (without nf_agent_circulation_dir's pole blend the two sit in a limit cycle),
// and a neighbour leaving the delivery radius must not leave a message that ages into a stale one.
TEST(Safety, NineAgentLettersSpheresNoViolationAllFormed) { nine_agent_letters({Protocol::Spheres}, 4); }

// A channel with delay (s) and loss (probability), a 0.1 s timeout the governor uses too, and a seed.
sim::SimConfig lossy_config(DsmType d, Protocol p, const std::vector<Vec3>& starts, double delay, double loss,
                            std::uint64_t seed) {
  sim::SimConfig c = base_config(d, p, starts);
  c.channel.delay = delay;
  c.channel.loss = loss;
  c.channel.timeout = 0.1;
  c.governor.neighbour_timeout = c.channel.timeout;
  c.seed = seed;
  return c;
}

// (vi) Delay and loss on the channel: zero violations with the conservative handling (§6.3).
TEST(Safety, DelayAndLossStaySafe) {
  const std::vector<Vec3> four{Vec3(-1.3, -1.3, 1.0), Vec3(1.3, -1.3, 1.0), Vec3(1.3, 1.3, 1.0), Vec3(-1.3, 1.3, 1.0)};
  for (DsmType d : kDsms)
    for (Protocol p : kProtos) {
      sim::Simulation s(lossy_config(d, p, four, 0.03, 0.3, 7));
      std::vector<Vec3> goal(4);
      for (int i = 0; i < 4; ++i) goal[i] = four[(i + 2) % 4];
      for (int i = 0; i < 4; ++i) s.set_target(i, goal[i]);
      Metrics m;
      const double t = run_until_arrived(s, goal, 0.05, 25.0, m);
      std::printf("(vi) delay 30 ms, loss 30%% %s: arrived %.2f s, min separation %s, violations %llu\n",
                  name(d, p).c_str(), t, sep_text(m.min_sep).c_str(), static_cast<unsigned long long>(m.violations));
      EXPECT_EQ(m.violations, 0u) << name(d, p);
    }
}

// (vi b) A nearly dead channel (95 % loss, 20 ms delay): neighbours often go stale (older than
// the 0.1 s timeout) and the stale rule freezes the references nearby; still no violation.
TEST(Safety, NearlyDeadChannelStaysSafe) {
  const std::vector<Vec3> four{Vec3(-1.0, -1.0, 1.0), Vec3(1.0, -1.0, 1.0), Vec3(1.0, 1.0, 1.0), Vec3(-1.0, 1.0, 1.0)};
  for (DsmType d : kDsms)
    for (Protocol p : kProtos) {
      sim::Simulation s(lossy_config(d, p, four, 0.02, 0.95, 11));
      for (int i = 0; i < 4; ++i) s.set_target(i, four[(i + 2) % 4]);
      Metrics m;
      int stale_steps = 0;
      while (s.time() < 8.0) {
        s.step();
        m.take(s);
        for (const sim::AgentRecord& a : s.record().agents) stale_steps += a.gov.n_stale > 0;
      }
      std::printf("(vi b) loss 95%% %s: steps with a stale neighbour %d, min separation %s, violations %llu\n",
                  name(d, p).c_str(), stale_steps, sep_text(m.min_sep).c_str(),
                  static_cast<unsigned long long>(m.violations));
      EXPECT_EQ(m.violations, 0u) << name(d, p);
      EXPECT_GT(stale_steps, 0) << name(d, p);  // the stale path was exercised
    }
}

// A vertical cylinder between the agent and its target, and a target inside the cylinder:
// circulation takes the reference around it, the body never touches it. Without and with the
// model-gap cover (its position margin moves the field's δ_o layer out, docs/robustness.md §5.1).
TEST(Safety, CylinderObstacleIsAvoided) {
  for (DsmType d : kDsms)
    for (Protocol p : kProtos)
      for (bool cover : {false, true}) {
        sim::SimConfig c = base_config(d, p, {Vec3(-1.5, 0.02, 1.0)});
        c.world.cylinders.push_back(world::Cylinder{0.0, 0.0, 0.3});
        c.governor.model_margin_auto = cover;
        sim::Simulation s(c);
        const Vec3 goal(1.5, 0.0, 1.0);
        s.set_target(0, goal);
        Metrics m;
        const double t = run_until_arrived(s, {goal}, 0.05, 20.0, m);
        // Then a target inside the cylinder: the reference stops outside it.
        s.set_target(0, Vec3(0.1, 0.0, 1.0));
        run(s, s.time() + 4.0, m);
        std::printf("cylinder %s, cover %s: around in %.2f s, min clearance %.3f m, violations %llu\n",
                    name(d, p).c_str(), cover ? "on" : "off", t, m.min_clear,
                    static_cast<unsigned long long>(m.violations));
        EXPECT_GT(t, 0.0) << name(d, p) << " cover " << cover;
        EXPECT_EQ(m.violations, 0u) << name(d, p) << " cover " << cover;
        EXPECT_GT(m.min_clear, 0.0) << name(d, p) << " cover " << cover;
      }
}

// Agents starting landed on the floor take off to targets above (the floor DSM is ignored
// until the body clears the floor, §11 item 5), without any violation.
TEST(Safety, LandedAgentsTakeOff) {
  for (DsmType d : kDsms)
    for (Protocol p : kProtos) {
      const std::vector<Vec3> st{Vec3(-0.5, 0.0, 0.0), Vec3(0.5, 0.0, 0.0)};
      sim::SimConfig c = base_config(d, p, st);
      for (sim::AgentSetup& a : c.agents) a.landed = true;
      sim::Simulation s(c);
      const std::vector<Vec3> goal{Vec3(-0.5, 0.0, 1.2), Vec3(0.5, 0.0, 1.2)};
      for (int i = 0; i < 2; ++i) s.set_target(i, goal[i]);
      Metrics m;
      const double t = run_until_arrived(s, goal, 0.05, 10.0, m);
      std::printf("take-off %s: at 1.2 m after %.2f s, violations %llu\n", name(d, p).c_str(), t,
                  static_cast<unsigned long long>(m.violations));
      EXPECT_GT(t, 0.0) << name(d, p);
      EXPECT_EQ(m.violations, 0u) << name(d, p);
    }
}

// The DSM type and protocol switched at run time (make_model again, States kept): the swap
// continues without violation and completes.
TEST(Safety, RunTimeDsmSwitchKeepsStatesValid) {
  const std::vector<Vec3> four{Vec3(-1.3, -1.3, 1.0), Vec3(1.3, -1.3, 1.0), Vec3(1.3, 1.3, 1.0), Vec3(-1.3, 1.3, 1.0)};
  sim::SimConfig c = base_config(DsmType::Lyapunov, Protocol::Tubes, four);
  sim::Simulation s(c);
  std::vector<Vec3> goal(4);
  for (int i = 0; i < 4; ++i) goal[i] = four[(i + 2) % 4], s.set_target(i, goal[i]);
  Metrics m;
  GovernorConfig g = c.governor;
  const std::array<std::pair<DsmType, Protocol>, 7> seq{{{DsmType::Trajectory, Protocol::Tubes},
                                                         {DsmType::OptimalLyapunov, Protocol::Spheres},
                                                         {DsmType::Trajectory, Protocol::Spheres},
                                                         {DsmType::OptimalLyapunov, Protocol::Tubes},
                                                         {DsmType::Lyapunov, Protocol::Spheres},
                                                         {DsmType::Invariance, Protocol::Tubes},
                                                         {DsmType::Invariance, Protocol::Spheres}}};
  for (const auto& [d, p] : seq) {
    run(s, s.time() + 0.7, m);
    g.dsm = d;
    g.protocol = p;
    ASSERT_EQ(s.set_governor_config(g).message, "");
  }
  g.dsm = DsmType::OptimalLyapunov;
  g.protocol = Protocol::Tubes;
  ASSERT_EQ(s.set_governor_config(g).message, "");
  const double t = run_until_arrived(s, goal, 0.05, s.time() + 20.0, m);
  std::printf("run-time switches: arrived %.2f s, violations %llu\n", t, static_cast<unsigned long long>(m.violations));
  EXPECT_EQ(m.violations, 0u);
  EXPECT_GT(t, 0.0);
}
