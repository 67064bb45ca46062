// The model gap (docs/robustness.md §5, §6): the full closed loop against the linear model over
// the envelope, the trajectory DSM's prediction error against its bound, and the inner-loop flags
// of the step record.
#include "core/governor/error_margin.h"
#include "core/governor/governor_model.h"
#include "core/sim/model_gap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

using namespace derg;

namespace {

sim::SimConfig one_agent(double kappa, double motor_tau, governor::DsmType dsm = governor::DsmType::OptimalLyapunov) {
  sim::SimConfig c;
  c.governor.dsm = dsm;
  c.governor.kappa = kappa;
  sim::AgentSetup a;
  a.p0 = Vec3(0.0, 0.0, 1.25);
  a.params.motor_tau = motor_tau;
  c.agents.push_back(a);
  return c;
}

// The worst of every envelope manoeuvre (gaps, flags and extrema summed or maximised).
struct Worst {
  sim::ModelGapResult r;
  std::string name;  // manoeuvre of the largest gap
};

// `windows`: when given, every window of every manoeuvre is appended, with the manoeuvre's name.
using NamedWindow = std::pair<std::string, sim::ModelGapResult::Window>;
Worst worst_over_envelope(const sim::SimConfig& c, const sim::ModelGapOptions& o = {},
                          const std::vector<sim::ModelGapManoeuvre>& ms = sim::envelope_manoeuvres(),
                          std::vector<NamedWindow>* windows = nullptr) {
  Worst w;
  for (const sim::ModelGapManoeuvre& m : ms) {
    const sim::ModelGapResult r = sim::measure_model_gap(c, m, o);
    if (windows)
      for (const sim::ModelGapResult::Window& win : r.windows) windows->emplace_back(m.name, win);
    EXPECT_EQ(r.violations, 0u) << m.name;
    sim::ModelGapResult acc = w.r;
    if (r.gap() > w.r.gap()) {
      acc.moving = r.moving;
      acc.frozen = r.frozen;
      acc.worst_at = r.worst_at;
      w.name = m.name;
    }
    acc.prediction = std::max(acc.prediction, r.prediction);
    acc.torque_share_max = std::max(acc.torque_share_max, r.torque_share_max);
    acc.axis_angle_max = std::max(acc.axis_angle_max, r.axis_angle_max);
    acc.speed_max = std::max(acc.speed_max, r.speed_max);
    acc.ref_speed_max = std::max(acc.ref_speed_max, r.ref_speed_max);
    acc.torque_flags += r.torque_flags;
    acc.axis_flags += r.axis_flags;
    acc.saturated_steps += r.saturated_steps;
    w.r = acc;
  }
  return w;
}

void print(const char* what, const Worst& w) {
  std::printf(
      "[model-gap] %s: frozen %.4f m, moving %.4f m (%s, window at %.2f s); torque share %.4f N, axis %.3f "
      "rad; speed %.2f m/s, reference %.2f m/s; flags torque %d axis %d; saturated %d\n",
      what, w.r.frozen, w.r.moving, w.name.c_str(), w.r.worst_at, w.r.torque_share_max, w.r.axis_angle_max,
      w.r.speed_max, w.r.ref_speed_max, w.r.torque_flags, w.r.axis_flags, w.r.saturated_steps);
}

}  // namespace

// The envelopes of docs/robustness.md §5 (governor::kModelGapCovers, ρ_max = 1.5): at each
// envelope's largest reference speed and motor lags up to its largest, with every DSM and both
// protocols, the full loop's frozen-reference positions leave the sets the DSM certifies for the
// linear loop (the wall rows' reach along every direction, the own ball, the broadcast sphere or
// capsule) by at most the cover's μ_model(x) / 1.5 of the window's start state; and no flag is
// raised. The whole gap (‖p_full − p_linear‖, much larger: the certified sets absorb most of it) is
// printed for the table of §5.
TEST(ModelGap, WithinTheEnvelopeTheGapIsBoundedAndNothingIsFlagged) {
  using governor::DsmType;
  using governor::Protocol;
  for (int row = 0; row < governor::kModelGapCoverCount; ++row) {
    const governor::ModelGapCover& cv = governor::kModelGapCovers[row];
    const Protocol proto = cv.protocol;  // each cover is its protocol's
    for (DsmType dsm : {DsmType::Lyapunov, DsmType::OptimalLyapunov, DsmType::Trajectory, DsmType::Invariance})
      for (double tau : {0.0, 0.015, 0.03, 0.05}) {
        if (tau > cv.motor_tau_max + 1e-12) continue;
        sim::SimConfig c = one_agent(cv.ref_speed_max / 1.5, tau, dsm);
        c.governor.protocol = proto;
        c.governor.model_margin_auto = false;  // the gap itself, measured without any margin
        std::vector<NamedWindow> windows;
        const Worst w = worst_over_envelope(c, {}, sim::envelope_manoeuvres(), &windows);
        char what[160];
        std::snprintf(what, sizeof what, "%s/%s, kappa %.2f (u %.2f m/s), motor_tau %.3f s",
                      governor::kDsmTypeNames[static_cast<int>(dsm)], governor::kProtocolNames[static_cast<int>(proto)],
                      cv.ref_speed_max / 1.5, cv.ref_speed_max, tau);
        // The excess beyond each certified set, and the cover's margin at the window's start.
        double dir = -1.0, ball = -1.0, own = -1.0, worst_ratio = 0.0;
        for (const auto& [name, win] : windows) {
          dir = std::max(dir, win.dir_excess);
          ball = std::max(ball, win.ball_excess);
          own = std::max(own, win.own_excess);
          const double mu = cv.floor + std::min(cv.margin - cv.floor, cv.gamma * win.scale);
          const double need = 1.5 * std::max({win.dir_excess, win.ball_excess, win.own_excess});
          worst_ratio = std::max(worst_ratio, need / mu);
          EXPECT_LE(need, mu) << what << ", " << name << ", window at " << win.t0 << " s (s = " << win.scale << " m)";
        }
        print(what, w);
        std::printf(
            "[model-gap] %s: beyond the certified sets: wall rows %.4f m, own ball %.4f m, broadcast %.4f "
            "m; 1.5 x excess / margin at most %.3f\n",
            what, dir, ball, own, worst_ratio);
        EXPECT_GT(w.r.frozen, 0.005) << what
                                     << ": the loop is not the linear model; a zero gap means nothing was compared";
        EXPECT_EQ(w.r.torque_flags, 0) << what;
        EXPECT_EQ(w.r.axis_flags, 0) << what;
        EXPECT_LT(w.r.torque_share_max, 0.02) << what;
        EXPECT_LT(w.r.axis_angle_max, sim::kThrustAxisAllowance) << what;
      }
  }
}

// Beyond the envelope's motor lag (0.1 s, the scenario format accepts up to 0.2 s) the attitude
// loop of the default gains loses its phase margin: the drone tumbles, the gap is metres and
// both flags are raised. This is why the default refuses such lags (docs/robustness.md §5).
TEST(ModelGap, MotorLagBeyondTheEnvelopeLosesTheAttitudeLoop) {
  sim::SimConfig c = one_agent(1.5, 0.1);
  c.governor.model_margin_auto = false;
  sim::ModelGapManoeuvre m = sim::envelope_manoeuvres().front();
  const sim::ModelGapResult r = sim::measure_model_gap(c, m);
  std::printf(
      "[model-gap] kappa 1.5, motor_tau 0.100 s, %s: frozen %.3f m, moving %.3f m, axis %.2f rad, flags %d %d\n",
      m.name.c_str(), r.frozen, r.moving, r.axis_angle_max, r.torque_flags, r.axis_flags);
  EXPECT_GT(r.gap(), 0.5);
  EXPECT_GT(r.torque_flags, 0);
  EXPECT_GT(r.axis_flags, 0);
}

// Outside the envelope (κ doubled, 50 ms motor lag) diagonal reversals need more torque than the
// reserve and tilt further than the allowance: the step record says so.
TEST(ModelGap, OutsideTheEnvelopeTheFlagsAreRaised) {
  sim::SimConfig c = one_agent(3.0, 0.05);
  c.governor.model_margin_auto = false;
  const Worst w = worst_over_envelope(c);
  print("kappa 3, motor_tau 0.050 s", w);
  EXPECT_GT(w.r.torque_flags, 0);
  EXPECT_GT(w.r.axis_flags, 0);
  EXPECT_GT(w.r.torque_share_max, 0.02);
  EXPECT_GT(w.r.gap(), 0.041) << "outside the envelope the gap exceeds the envelope's largest (docs/robustness.md §5)";
}

// docs/robustness.md §6: the trajectory DSM's coarse-hold prediction stays within
// governor::prediction_error_bound(pred_dt) of the real 2 ms loop, both with v frozen, from every
// state of closed-loop flights through the envelope.
TEST(ModelGap, PredictionStaysWithinItsBound) {
  for (double pdt : {0.005, 0.01, 0.02}) {
    for (double tau : {0.0, 0.03}) {
      sim::ModelGapOptions o;
      o.pred_dt = pdt;
      const Worst w = worst_over_envelope(one_agent(1.5, tau, governor::DsmType::Trajectory), o);
      std::printf(
          "[model-gap] trajectory DSM, pred_dt %.3f s, motor_tau %.3f s: prediction error %.5f m, bound %.5f m\n", pdt,
          tau, w.r.prediction, governor::prediction_error_bound(pdt));
      EXPECT_LE(w.r.prediction, governor::prediction_error_bound(pdt));
      EXPECT_GT(w.r.prediction, 0.0);
    }
  }
}

namespace {

// Closed-loop runs under the full dynamics: the smallest wall clearance and pair distance seen.
struct Flight {
  double clearance = 1e9;   // smallest body clearance to the room's planes, m
  double separation = 1e9;  // smallest centre distance of the pair, m
  std::uint64_t violations = 0;
  double final_error = 0.0;  // distance of agent 0 from its clamped target at the end, m
};

// Agent 0 from `a` sent to `target` (outside the room: clamped onto the room shrunk by R + δ_w);
// with `b` a second agent hovering there, or sent to `b_target`.
Flight fly(const sim::SimConfig& base, const Vec3& a, const Vec3& target, const Vec3* b = nullptr,
           const Vec3* b_target = nullptr, double duration = 8.0) {
  sim::SimConfig c = base;
  sim::AgentSetup s = c.agents.front();
  c.agents.clear();
  s.p0 = a;
  c.agents.push_back(s);
  if (b) {
    s.p0 = *b;
    c.agents.push_back(s);
  }
  sim::Simulation sim(c);
  sim.set_target(0, target);
  if (b && b_target) sim.set_target(1, *b_target);
  Flight f;
  while (sim.time() < duration) {
    sim.step();
    const sim::StepRecord& r = sim.record();
    f.clearance = std::min(f.clearance, r.min_clearance);
    f.separation = std::min(f.separation, r.min_separation);
  }
  f.violations = sim.violation_count();
  const governor::Model& m = sim.governor_model();
  const Vec3 goal = target.cwiseMax(m.r_lo).cwiseMin(m.r_hi);
  f.final_error = (sim.states()[0].p - goal).norm();
  return f;
}

}  // namespace

// docs/robustness.md §5 "Cover": with the cover on (model_margin_auto) at the edge of the
// default envelope (κ·ρ_max = 2.25 m/s, motor lag 0 and 50 ms), drones driven at full speed into a
// wall, a corner, the ceiling, onto a hovering neighbour and head-on into another under the full
// quadrotor dynamics keep their bodies out of the room's planes and 2R apart. Without the margin
// (model_margin_auto: false) the same flights come closer by about the gap; both are printed.
TEST(ModelMargin, CoverKeepsWallsAndNeighboursUnderTheFullDynamics) {
  const double R = 0.1;
  struct Case {
    const char* name;
    Vec3 a, target;
    bool pair;
    Vec3 b, b_target;
    bool binds = false;  // the wall margin decides where the drone stops (not the field's corner balance)
  };
  const Case cases[] = {
      {"into the +x wall", {-1.5, 0.0, 1.25}, {3.0, 0.0, 1.25}, false, {}, {}, true},
      {"into a corner", {-1.5, -1.5, 0.5}, {3.0, 3.0, 3.0}, false, {}, {}},
      {"up into the ceiling", {0.0, 0.0, 0.3}, {0.0, 0.0, 4.0}, false, {}, {}, true},
      {"down to the floor", {0.5, 0.5, 2.2}, {0.5, 0.5, -1.0}, false, {}, {}, true},
      {"onto a hovering neighbour", {-1.5, 0.0, 1.25}, {1.0, 0.0, 1.25}, true, {1.0, 0.0, 1.25}, {1.0, 0.0, 1.25}},
      {"head-on", {-1.5, 0.02, 1.25}, {1.5, 0.02, 1.25}, true, {1.5, -0.02, 1.25}, {-1.5, -0.02, 1.25}},
  };
  for (double tau : {0.0, 0.05}) {
    sim::SimConfig c = one_agent(1.5, tau);
    ASSERT_TRUE(c.governor.model_margin_auto) << "the cover is on by default (docs/robustness.md §5)";
    sim::SimConfig off = c;
    off.governor.model_margin_auto = false;
    for (const Case& k : cases) {
      const Vec3* b = k.pair ? &k.b : nullptr;
      const Vec3* bt = k.pair ? &k.b_target : nullptr;
      const Flight f = fly(c, k.a, k.target, b, bt);
      const Flight g = fly(off, k.a, k.target, b, bt);
      std::printf(
          "[model-margin] motor_tau %.2f s, %s: clearance %.4f m, separation %.4f m, from the clamped target %.4f m "
          "(without the margin %.4f m, %.4f m, %.4f m)\n",
          tau, k.name, f.clearance, k.pair ? f.separation : 0.0, f.final_error, g.clearance,
          k.pair ? g.separation : 0.0, g.final_error);
      EXPECT_EQ(f.violations, 0u) << k.name << ", motor_tau " << tau;
      EXPECT_GE(f.clearance, 0.0) << k.name << ", motor_tau " << tau;
      if (k.pair) {
        EXPECT_GE(f.separation, 2.0 * R) << k.name << ", motor_tau " << tau;
      } else {
        // The margin is applied: the drone stops about μ_model farther out than without it, at
        // rest the cover's floor (docs/robustness.md §5 "Cover") (the
        // field's static layers move out with the margin, docs/robustness.md §5.1, so also in the
        // corner); against a wall it reaches its clamped target. In the corner the three walls'
        // ramps sum to more than the unit attraction at the clamped target, with the margin as
        // without it, so there it stops as far short as without the margin.
        EXPECT_GT(f.clearance, g.clearance + 0.9 * governor::model_gap_cover(2.25, tau, c.governor.protocol)->floor)
            << k.name << ", motor_tau " << tau;
        if (k.binds) EXPECT_LT(f.final_error, 0.1) << k.name << ": stopped short of the clamped target";
        else EXPECT_LT(f.final_error, g.final_error + 0.01) << k.name << ": farther from the clamped target";
      }
    }
  }
}

// Outside every measured envelope the default refuses the configuration, naming the setting.
TEST(ModelMargin, OutsideTheMeasuredEnvelopeTheCoverRefuses) {
  for (const auto& [kappa, tau] : {std::pair{3.0, 0.0}, std::pair{1.5, 0.2}}) {
    sim::SimConfig c = one_agent(kappa, tau);
    c.governor.model_margin_auto = true;
    Error e;
    EXPECT_EQ(sim::Simulation::create(c, e), nullptr) << "kappa " << kappa << ", motor_tau " << tau;
    EXPECT_NE(e.message.find("outside the measured model-gap envelope"), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("governor.model_margin_auto"), std::string::npos) << e.message;
    // The user's own margin (auto off) is accepted.
    c.governor.model_margin_auto = false;
    c.governor.model_margin = 0.08;
    e.clear();
    EXPECT_NE(sim::Simulation::create(c, e), nullptr) << e.message;
  }
  // Every agent's vehicle is checked, not only the first one's (which the governor model uses).
  sim::SimConfig c = one_agent(1.5, 0.0);
  c.governor.model_margin_auto = true;
  sim::AgentSetup b = c.agents.front();
  b.p0 = Vec3(1.0, 0.0, 1.25);
  b.params.motor_tau = 0.1;
  c.agents.push_back(b);
  Error e;
  EXPECT_EQ(sim::Simulation::create(c, e), nullptr);
  EXPECT_NE(e.message.find("agent 1"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("outside the measured model-gap envelope"), std::string::npos) << e.message;
  // A cover whose largest margin (floor and state part) leaves nothing of the own set is refused,
  // naming the field.
  sim::SimConfig t = one_agent(1.5, 0.0);
  t.governor.protocol = governor::Protocol::Spheres;
  const governor::ModelGapCover* cv = governor::model_gap_cover(2.25, 0.0, governor::Protocol::Spheres);
  ASSERT_NE(cv, nullptr);
  t.governor.sphere_radius = 0.99 * cv->margin;
  e.clear();
  EXPECT_EQ(sim::Simulation::create(t, e), nullptr);
  EXPECT_NE(e.message.find("governor.sphere_radius"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("model-gap margin"), std::string::npos) << e.message;
}

// docs/theory.md §16.5: the F450 and the hexrotor, through the same envelope manoeuvres at the
// reference speed of their shipped scenarios (κ·ρ_max = 3 and 3.75 m/s), in a room twice the
// size. The F450's gap is what f450_outdoor.yaml's governor.model_margin (0.16 m) covers, with
// its torque reserve (1.5 N) never exceeded; the hexrotor's feedback-linearised loop is the
// linear model up to the control hold, with no rotor clamped.
TEST(ModelGap, TheF450AndHexrotorGapsAreMeasuredAndCovered) {
  for (model::VehicleType t : {model::VehicleType::F450, model::VehicleType::Hexrotor}) {
    const bool hex = t == model::VehicleType::Hexrotor;
    sim::SimConfig c;
    c.agent_radius = hex ? 0.4 : 0.35;
    c.gains = control::default_gains(t);
    c.governor.kappa = 2.5;
    c.governor.rho_max = hex ? 1.5 : 1.2;
    c.governor.motor_torque_reserve = hex ? 0.3 : 1.5;
    c.governor.dsm = hex ? governor::DsmType::Trajectory : governor::DsmType::OptimalLyapunov;
    c.governor.model_margin_auto = false;
    c.governor.zeta_w = 0.5;
    c.governor.delta_w = 0.1;
    c.world.room.min = Vec3(-5, -5, 0);
    c.world.room.max = Vec3(5, 5, 6);
    sim::AgentSetup a;
    a.params = model::vehicle_preset(t);
    c.agents.push_back(a);
    // The Crazyflie's manoeuvres doubled in size (and lifted 0.5 m): the larger airframes' room.
    std::vector<sim::ModelGapManoeuvre> ms = sim::envelope_manoeuvres();
    auto big = [](const Vec3& p) { return Vec3(2.0 * p.x(), 2.0 * p.y(), 2.0 * p.z() + 0.5); };
    for (sim::ModelGapManoeuvre& m : ms) {
      m.start = big(m.start);
      for (auto& [time, r] : m.targets) r = big(r);
      m.duration *= 1.5;
    }
    const Worst w = worst_over_envelope(c, {}, ms);
    print(model::kVehicleTypeNames[static_cast<int>(t)], w);
    EXPECT_EQ(w.r.torque_flags, 0);
    EXPECT_EQ(w.r.saturated_steps, 0);
    if (hex) {
      EXPECT_LT(w.r.frozen, 0.005);
      EXPECT_LT(w.r.moving, 0.005);
      EXPECT_EQ(w.r.axis_flags, 0) << "a rotor left its limits";
    } else {
      EXPECT_GT(w.r.frozen, 0.005) << "a zero gap means nothing was compared";
      EXPECT_LE(1.5 * w.r.frozen, 0.16);
      EXPECT_LE(w.r.moving, 0.16);
    }
  }
}
