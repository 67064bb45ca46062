// The sampled-data and inflation conditions (core/governor/conditions.h, docs/robustness.md §2,
// §3): their values, and make_model() at and just beyond each bound.
#include "core/governor/conditions.h"
#include "core/governor/governor.h"
#include "core/governor/governor_settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>

using namespace derg;

namespace {

world::World room() {
  world::World w;
  w.room.min = Vec3(-3, -3, 0);
  w.room.max = Vec3(3, 3, 2.5);
  return w;
}

governor::ModelPtr build(const governor::GovernorConfig& g, double Ts, Error& err) {
  return governor::make_model(g, room(), model::VehicleParams{}, control::LeeGains{}, 0.1, err, Ts);
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

TEST(Conditions, LeastGrowthIsOneAndAHalfStepResponsePeaks) {
  const control::LeeGains g;  // k_p 7, k_d 4 on every axis: ζ = 0.756
  const double zeta = g.kd_xy / (2.0 * std::sqrt(g.kp_xy));
  const double peak = 1.0 + std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(governor::step_response_peak(g), peak, 1e-12);
  EXPECT_NEAR(governor::least_neighbour_growth(g), 1.5 * peak, 1e-12);
  EXPECT_GT(governor::least_neighbour_growth(g), 1.5);
  EXPECT_LT(governor::least_neighbour_growth(g), 1.6);
  // Critically damped or slower: no overshoot, the least growth is 1.5.
  control::LeeGains slow = g;
  slow.kd_xy = slow.kd_z = 2.0 * std::sqrt(g.kp_xy) + 0.1;
  EXPECT_DOUBLE_EQ(governor::least_neighbour_growth(slow), 1.5);
  std::printf("least neighbour_growth for the default gains: %.4f\n", governor::least_neighbour_growth(g));
}

TEST(Conditions, NeighbourGrowthAtTheBoundIsAcceptedJustBelowRejected) {
  const double g_min = governor::least_neighbour_growth(control::LeeGains{});
  governor::GovernorConfig c;  // tubes
  Error err;
  c.neighbour_growth = g_min;
  EXPECT_TRUE(build(c, 0.002, err)) << err.message;
  c.neighbour_growth = g_min * 0.999;
  EXPECT_FALSE(build(c, 0.002, err));
  EXPECT_TRUE(has(err.message, "governor.neighbour_growth")) << err.message;
  EXPECT_TRUE(has(err.message, num(c.neighbour_growth))) << err.message;
  EXPECT_TRUE(has(err.message, num(g_min))) << err.message;
  // Spheres do not use the growth factor: not checked.
  c.protocol = governor::Protocol::Spheres;
  EXPECT_TRUE(build(c, 0.002, err)) << err.message;
}

TEST(Conditions, SampledDataStepAtTheBoundIsAcceptedJustBeyondRejected) {
  for (const auto proto : {governor::Protocol::Tubes, governor::Protocol::Spheres}) {
    governor::GovernorConfig c;
    c.protocol = proto;
    c.kappa = 6.0;                // u = 9 m/s: the bound falls below the update's 0.02 s cap
    c.model_margin_auto = false;  // beyond the model-gap envelope (robustness §5); this is about §2 only
    Error err;
    governor::ModelPtr m = build(c, 0.001, err);
    ASSERT_TRUE(m) << err.message;
    const double h_max = governor::sampled_data_step_bound(*m);
    EXPECT_GT(h_max, 0.0);
    EXPECT_LE(h_max, c.dsm_length);
    const double Ts_max = h_max / (c.kappa * c.rho_max);
    ASSERT_LT(Ts_max, 0.02);
    EXPECT_TRUE(build(c, Ts_max * (1.0 - 1e-9), err)) << err.message;
    EXPECT_FALSE(build(c, Ts_max * 1.001, err));
    EXPECT_TRUE(has(err.message, "governor.kappa")) << err.message;
    EXPECT_TRUE(has(err.message, "governor.rho_max")) << err.message;
    EXPECT_TRUE(has(err.message, num(h_max))) << err.message;
    // A longer dsm_length moves the distance bound out.
    c.dsm_length = 0.3;
    governor::ModelPtr m2 = build(c, 0.001, err);
    ASSERT_TRUE(m2) << err.message;
    EXPECT_GT(governor::sampled_data_step_bound(*m2), h_max);
    std::printf("%s, kappa 6, rho_max 1.5: step bound %.4f m, least control rate %.0f Hz\n",
                proto == governor::Protocol::Tubes ? "tubes" : "spheres", h_max, 1.0 / Ts_max);
  }
}

TEST(Conditions, DefaultsHoldWithAMarginAtTheDefaultRate) {
  governor::GovernorConfig c;
  Error err;
  governor::ModelPtr m = build(c, 0.002, err);
  ASSERT_TRUE(m) << err.message;
  const double h = 0.002 * c.kappa * c.rho_max;
  EXPECT_LT(5.0 * h, governor::sampled_data_step_bound(*m));
  EXPECT_GT(c.neighbour_growth, governor::least_neighbour_growth(control::LeeGains{}));
}

// The span a GUI slider is limited to: its ends are accepted by make_model, a step beyond a
// refused end is refused, and every value inside is accepted (here kappa against the sampled-data
// bound at a slow control rate, and error_position against the own sphere's margin).
TEST(Conditions, AcceptedSpanEndsAtTheRefusedValues) {
  const double Ts = 0.02;  // 50 Hz: the sampled-data bound binds inside the kappa slider
  auto accepts = [&](const governor::GovernorConfig& c) {
    Error e;
    return build(c, Ts, e) != nullptr;
  };
  for (const char* name : {"kappa", "error_position"}) {
    governor::GovernorConfig g;
    g.kappa = 1.0;
    if (std::string_view(name) == "error_position") {  // spheres of 0.2 m: the position margin binds
      g.protocol = governor::Protocol::Spheres;
      g.sphere_radius = 0.2;
      g.error_velocity = 0.05;
    }
    const governor::Setting& s = governor::kSettings[static_cast<std::size_t>(governor::setting_index(name))];
    const double lo = s.slider.lo, hi = s.slider.hi, tol = 1e-4 * (hi - lo);
    const governor::SettingSpan span = governor::accepted_span(g, s, lo, hi, tol, accepts);
    std::printf("%s: slider [%g, %g] -> accepted [%g, %g]\n", name, lo, hi, span.lo, span.hi);
    EXPECT_LT(span.hi, hi) << name;  // the bound binds inside the slider
    governor::GovernorConfig c = g;
    s.set(c, span.hi);
    EXPECT_TRUE(accepts(c)) << name;
    s.set(c, span.hi + 2.0 * tol);
    EXPECT_FALSE(accepts(c)) << name;
    for (int k = 0; k <= 20; ++k) {
      s.set(c, span.lo + (span.hi - span.lo) * k / 20.0);
      EXPECT_TRUE(accepts(c)) << name << " at " << s.get(c);
    }
  }
}
