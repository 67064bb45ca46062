// The governor's read-only Model: configuration plus everything precomputed from it
// (docs/theory.md §3.2–§3.5, §4.4). Internal to core/governor and its tests.
#pragma once

#include "core/governor/dsm_invariance.h"
#include "core/governor/dsm_lyapunov.h"
#include "core/governor/dsm_trajectory.h"
#include "core/governor/error_margin.h"
#include "core/governor/governor.h"

#include <algorithm>
#include <array>
#include <memory>

namespace derg::governor {

class Model {
 public:
  GovernorConfig cfg;
  world::World world;
  model::VehicleParams prm;
  control::LeeGains gains;
  double Ra = 0.1;                                // agent radius R_a, m
  std::array<world::Plane, 6> planes{};           // room planes (−x, +x, −y, +y, floor, ceiling)
  double floor_z = 0.0;                           // floor height, m
  Vec3 kp = Vec3::Constant(7.0);                  // per-axis position gains, s⁻²
  Vec3 kd = Vec3::Constant(4.0);                  // per-axis velocity gains, s⁻¹
  double T_min = 0.0, T_max = 0.6;                // total-thrust interval with torque reserve (§4.4), N
  double a_max = 1.0;                             // admissible ‖K_p e + K_d ė‖, m/s² (§3.2 thrust rows)
  LyapFamily thrust_fam;                          // P used for the thrust term (traditional or optimal)
  LyapFamily pos_fam;                             // P used for walls, obstacles, own sphere/ball
  double gamma_T = 1.0;                           // Γ of the thrust term in thrust_fam's scale
  double gamma_S = 1.0;                           // Γ of the own sphere ‖e‖ ≤ S in pos_fam's scale
  double gamma_tube = 1.0;                        // Γ of the level ball ‖e‖ ≤ S⊥_max in pos_fam's scale
  Vec3 r_lo = Vec3::Zero(), r_hi = Vec3::Zero();  // target clamp box: room minus (R_a + δ_w) (§11 item 11)
  double u_max = 2.25;                            // bound on ‖v̇‖ = κ · rho_max, m/s
  bool isotropic = true;                          // equal gains on all axes (capsule tubes under Lyapunov DSMs)
  Vec3 metric = Vec3::Ones();                     // agent metric weights W = diag(metric) (xy-only: z = 0)
  bool metric_euclidean = true;                   // W = I (the gradient direction is the separation itself)
  double interaction_base = 3.0;                  // interaction_radius() without the objects' extents, m
  double err_p = 0.0;  // μ_p: position margin of the measurement-error bound, m (robustness §4)
  double err_a = 0.0;  // μ_a: acceleration margin of that bound, m/s² (robustness §4)
  // The state-dependent part of the model-gap margin (robustness §5 "Cover"): min(gap_cap,
  // gap_gamma · s(x)) with s = governor::gap_scale(e, ė, gap_kp), added to μ_p wherever a term
  // certifies the linear loop from the state x; gap_gamma = 0: none.
  double gap_gamma = 0.0, gap_cap = 0.0;
  Vec3 gap_kp = Vec3::Ones();
  // Position margin of the trajectory DSM's predicted minima: the error margin μ_p (above, which
  // includes μ_model) plus μ_pred, the bound on the prediction's own error (robustness §6), m.
  double err_pred = 0.0;
  PredictionSetup pred;  // trajectory DSM prediction setup
  // Invariance DSM (§3.4): the invariant polygons of the thrust row (k_p, k_d) and of the
  // position row (1, 0), per loop (0: xy gains, 1: z gains), shared through the process-wide cache.
  bool invariance = false;
  std::array<std::shared_ptr<const PolygonResult>, 2> inv_thrust, inv_pos;
};

// The largest own set of the protocol: the tube radius S⊥_max or the sphere S, m.
inline double own_set_max(const GovernorConfig& c) {
  return c.protocol == Protocol::Tubes ? c.tube_radius_max : c.sphere_radius;
}

// The state-dependent model-gap margin above for the error e = p − v and velocity ė, m.
inline double gap_margin(const Model& m, const Vec3& e, const Vec3& ed) {
  if (m.gap_gamma == 0.0) return 0.0;
  return std::min(m.gap_cap, m.gap_gamma * gap_scale(e, ed, m.gap_kp));
}

// What the DSM in use certifies of the linear loop from e = p − v, ė with v frozen: the bound on
// the future n·e along a unit n (the wall rows), and on the future ‖e‖ (the own ball).
double certified_reach(const Model& m, const Vec3& e, const Vec3& ed, const Vec3& n);
double certified_ball(const Model& m, const Vec3& e, const Vec3& ed);

// Invariance DSM (§3.4), with v frozen: bounds on the future ‖K_p e + K_d ė‖ (thrust), on the
// future n·e (a wall or tangent half-space along the unit n) and on the future ‖e‖ (own ball).
double inv_thrust_bound(const Model& m, const Vec3& e, const Vec3& ed);
double inv_reach_along(const Model& m, const Vec3& e, const Vec3& ed, const Vec3& n);
double inv_reach_ball(const Model& m, const Vec3& e, const Vec3& ed);

// Normalised terminal margin of a predicted state x̂ for reference v (§3.5 last paragraph):
// min over the thrust level set, the wall and cylinder half-spaces and (spheres) the own ball.
double terminal_margin(const Model& m, const model::QuadState& x, const Vec3& v, bool floor_ignored);

}  // namespace derg::governor
