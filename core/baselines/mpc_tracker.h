// A linear MPC position tracker for one drone (docs/theory.md §8.2): the baseline the D-ERG is
// compared with. It plans the set-point v that the same Lee controller tracks (zero feed-forward),
// so its prediction model is the closed loop of that controller, per axis:
//
//   state x = (p, ṗ, v),  input w = v̇ (the rate of the set-point), piecewise constant over dt
//   p̈ = k_p (v − p) − k_d ṗ ,  v̇ = w                     (exact zero-order-hold discretisation)
//
// and per axis one dense QP over the inputs w_0 … w_{H−1}, held constant over `blocks` blocks:
//
//   min  Σ_k q_k (p_k − g)² + r Σ_k w_k² + r_Δ Σ_k (w_k − w_{k−1})²   (q_H = q_terminal)
//   s.t. ws_min ≤ p_k ≤ ws_max,  |ṗ_k| ≤ speed_max,  |p̈_k| ≤ accel_max   (k = 1 … H)
//        |w_k| ≤ ref_speed_max · scale                                  (scale: speed scaling, xy)
//
// solved with NLopt's SLSQP after the change of variables z = Lᵀw (LLᵀ the cost Hessian), so that
// SLSQP's initial quasi-Newton matrix (the identity) is the exact Hessian and its first step is
// the QP's solution. When the state constraints cannot all hold (a disturbed start), the QP is
// solved again with the input and workspace bounds only (counted in MpcStats::relaxed).
#pragma once

#include "core/common/error.h"
#include "core/common/types.h"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace derg::baselines {

struct MpcConfig {
  double dt = 0.1;     // prediction step, s; valid (0, 1]
  int horizon = 25;    // H, prediction steps (horizon H·dt = 2.5 s); valid [2, 80]
  int blocks = 8;      // decision variables per axis (move blocking: w held over blocks of steps
                       // 1, 2, 2, 3, 3, 4, 4, 6 for H = 25, nb = 8); valid [1, horizon]
  double kp_xy = 7.0;  // closed-loop model: the Lee position gains per unit mass, s⁻²; valid (0, 100]
  double kd_xy = 4.0;  // ... and velocity gains, s⁻¹; valid (0, 50]
  double kp_z = 7.0;
  double kd_z = 4.0;
  double speed_max = 1.0;             // |ṗ| per axis, m/s; valid (0, 10]
  double ref_speed_max = 1.0;         // |w| = |v̇| per axis before speed scaling, m/s; valid (0, 10]
  double accel_max = 2.0;             // |p̈| per axis, m/s²; valid (0, 20]
  double q_track = 1.0;               // weight of (p_k − g)², 1/m²; valid (0, 1e4]
  double q_terminal = 10.0;           // weight of (p_H − g)², 1/m²; valid (0, 1e4]
  double r_rate = 0.05;               // weight of w_k², s²/m²; valid [0, 1e4]
  double r_change = 0.5;              // weight of (w_k − w_{k−1})², s²/m²; valid [0, 1e4]
  Vec3 ws_min = Vec3(-10, -10, 0.3);  // workspace of the position p, m (the room minus R and a margin)
  Vec3 ws_max = Vec3(10, 10, 3.0);
  int max_evaluations = 60;  // SLSQP evaluations per QP; valid [5, 10000]
  // No error when valid, else a message naming the fields and their values ("mpc.dt …").
  Error validate() const;
};

struct MpcStats {
  std::uint64_t qps = 0;          // QPs solved (three per solve)
  std::uint64_t evaluations = 0;  // SLSQP objective evaluations, summed
  std::uint64_t relaxed = 0;      // QPs re-solved without the speed and acceleration bounds
  std::uint64_t failed = 0;       // QPs whose answer still violates its bounds (by > 1e-4)
};

// One per-axis QP (its matrices depend only on the configuration; built once).
struct AxisQp;

class MpcTracker {
 public:
  // The tracker of cfg, or null with `err` naming the bad field.
  static std::unique_ptr<MpcTracker> create(const MpcConfig& cfg, Error& err);
  ~MpcTracker();
  MpcTracker(const MpcTracker&) = delete;
  MpcTracker& operator=(const MpcTracker&) = delete;

  // Starts at rest: the set-point at p, zero planned inputs, the plan standing at p.
  void reset(const Vec3& p);
  // Moves the applied set-point (e.g. to p + (k_d/k_p)·ṗ, the set-point that holds a velocity ṗ).
  void set_reference(const Vec3& v) { v_ = v; }
  // Solves the three per-axis QPs from the drone's position p and velocity vel and the tracker's
  // own set-point, towards goal; xy_scale ∈ (0, 1] scales the horizontal bound on w (speed
  // scaling). The plan and the first inputs are replaced.
  void solve(const Vec3& p, const Vec3& vel, const Vec3& goal, double xy_scale);
  // Advances the applied set-point by Ts with the first planned input; returns it.
  const Vec3& advance(double Ts);
  const Vec3& reference() const { return v_; }
  // The planned inputs w_0 … w_{H−1} of one axis (0 x, 1 y, 2 z) from the last solve, m/s.
  const std::vector<double>& inputs(int axis) const { return w_[static_cast<std::size_t>(axis)]; }
  // Predicted positions p_0 … p_H (p_0 the position at the solve) of the last solve, dt apart.
  const std::vector<Vec3>& plan() const { return plan_; }
  // Predicted velocities and accelerations of the last solve, k = 1 … H (index k − 1).
  const std::vector<Vec3>& plan_velocity() const { return plan_vel_; }
  const std::vector<Vec3>& plan_acceleration() const { return plan_acc_; }
  const MpcConfig& config() const { return cfg_; }
  const MpcStats& stats() const { return stats_; }

 private:
  explicit MpcTracker(const MpcConfig& cfg);
  MpcConfig cfg_;
  std::array<std::unique_ptr<AxisQp>, 3> qp_;
  std::array<std::vector<double>, 3> w_;  // planned inputs per axis and step
  std::array<Eigen::VectorXd, 3> u_;      // the QP's block inputs per axis
  Vec3 v_ = Vec3::Zero();                 // applied set-point
  std::vector<Vec3> plan_, plan_vel_, plan_acc_;
  MpcStats stats_;
};

}  // namespace derg::baselines
