// The model gap (docs/robustness.md §5, §6): the full closed loop against the linear model over
// the envelope, the trajectory DSM's prediction error against its bound, and the inner-loop flags
// of the step record.
#include "core/governor/error_margin.h"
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

Worst worst_over_envelope(const sim::SimConfig& c, const sim::ModelGapOptions& o = {}) {
  Worst w;
  for (const sim::ModelGapManoeuvre& m : sim::envelope_manoeuvres()) {
    const sim::ModelGapResult r = sim::measure_model_gap(c, m, o);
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

// The envelope of docs/robustness.md §5: default κ = 1.5, ρ_max = 1.5, motor lag up to 50 ms.
// The gap stays below what a margin of 0.055 m covers with the stated factor 1.5 (frozen
// reference, the certificate's case) and the whole moving-reference gap, and no flag is raised.
TEST(ModelGap, WithinTheEnvelopeTheGapIsBoundedAndNothingIsFlagged) {
  for (double tau : {0.0, 0.015, 0.03, 0.05}) {
    const Worst w = worst_over_envelope(one_agent(1.5, tau));
    char what[64];
    std::snprintf(what, sizeof what, "kappa 1.5, motor_tau %.3f s", tau);
    print(what, w);
    EXPECT_LE(1.5 * w.r.frozen, 0.055) << what;
    EXPECT_LE(w.r.moving, 0.055) << what;
    EXPECT_GT(w.r.frozen, 0.005) << what << ": the loop is not the linear model; a zero gap means nothing was compared";
    EXPECT_EQ(w.r.torque_flags, 0) << what;
    EXPECT_EQ(w.r.axis_flags, 0) << what;
    EXPECT_LT(w.r.torque_share_max, 0.02) << what;
    EXPECT_LT(w.r.axis_angle_max, sim::kThrustAxisAllowance) << what;
  }
}

// Beyond the envelope's motor lag (0.1 s, the scenario format accepts up to 0.2 s) the attitude
// loop of the default gains loses its phase margin: the drone tumbles, the gap is metres and
// both flags are raised. This is why the default refuses such lags (docs/robustness.md §5).
TEST(ModelGap, MotorLagBeyondTheEnvelopeLosesTheAttitudeLoop) {
  sim::SimConfig c = one_agent(1.5, 0.1);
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
  const Worst w = worst_over_envelope(c);
  print("kappa 3, motor_tau 0.050 s", w);
  EXPECT_GT(w.r.torque_flags, 0);
  EXPECT_GT(w.r.axis_flags, 0);
  EXPECT_GT(w.r.torque_share_max, 0.02);
  EXPECT_GT(w.r.gap(), 0.055 / 1.5) << "outside the envelope the gap exceeds what the recommended margin covers";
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
