#include "core/baselines/mpc_tracker.h"

#include <nlopt.h>
#include <Eigen/Cholesky>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace derg::baselines {

namespace {
using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
using MatXR = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double kRelaxed = 1e6;   // a bound that never binds (the relaxed QP), m/s or m/s²
constexpr double kFeasTol = 1e-4;  // a QP answer is accepted when its bounds hold within this
}  // namespace

// One axis: model p̈ = k_p (v − p) − k_d ṗ, v̇ = w; QP in z = Lᵀw (docs/theory.md §8.2).
struct AxisQp {  // decision u (nb block inputs); LLᵀ the cost Hessian in u
  int H = 0, nb = 0;
  MatX T;           // move blocking: w = T u (H×nb)
  MatX Fp, Fv, Fa;  // free response of p_k, ṗ_k, p̈_k to x_0 (H×3), k = 1 … H
  MatX Pp, Pv, Pa;  // forced response to u (H×nb)
  MatXR Gt;         // constraint matrix in z: [Pp; −Pp; Pv; −Pv; Pa; −Pa; I; −I] L⁻ᵀ ((6H + 2nb)×nb)
  MatX LinvT;       // u = L⁻ᵀ z
  MatX LinvAc;  // L⁻¹ PpᵀQ Fp   (the linear cost term: b = L⁻¹c, c = PpᵀQ(Fp x_0 − g1) − r_Δ w_prev e_1)
  VecX Linvag;  // L⁻¹ PpᵀQ 1
  VecX Linve1;  // L⁻¹ (DT)ᵀe_1
  double r_change = 0;
  VecX h, b, z;  // this solve's right-hand side, linear cost term and solution
  nlopt_opt opt = nullptr;
  int evaluations = 0;
  ~AxisQp() {
    if (opt) nlopt_destroy(opt);
  }
};

namespace {

double objective(unsigned n, const double* x, double* grad, void* data) {
  AxisQp& q = *static_cast<AxisQp*>(data);
  ++q.evaluations;
  const Eigen::Map<const VecX> z(x, n);
  if (grad) Eigen::Map<VecX>(grad, n) = z + q.b;
  return 0.5 * z.squaredNorm() + q.b.dot(z);
}

void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const AxisQp& q = *static_cast<const AxisQp*>(data);
  const Eigen::Map<const VecX> z(x, n);
  Eigen::Map<VecX>(result, m) = q.Gt * z - q.h;
  if (grad) std::memcpy(grad, q.Gt.data(), sizeof(double) * m * n);
}

// Block lengths growing with the index (short blocks first, where the plan is applied), sum H.
std::vector<int> block_lengths(int H, int nb) {
  std::vector<int> len(static_cast<std::size_t>(nb), 1);
  int left = H - nb;
  const double total = 0.5 * nb * (nb + 1);
  for (int b = nb - 1; b >= 0 && left > 0; --b) {
    const int add = std::min(left, static_cast<int>(std::lround((H - nb) * (b + 1) / total)));
    len[static_cast<std::size_t>(b)] += add;
    left -= add;
  }
  for (int b = nb - 1; left > 0; b = (b + nb - 1) % nb, --left) ++len[static_cast<std::size_t>(b)];
  return len;
}

std::unique_ptr<AxisQp> build_axis(const MpcConfig& c, double kp, double kd) {
  auto q = std::make_unique<AxisQp>();
  const int H = c.horizon;
  q->H = H;
  // Exact zero-order hold: exp([[A, B], [0, 0]] dt).
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -kp;
  M(1, 1) = -kd;
  M(1, 2) = kp;
  M(2, 3) = 1.0;
  const Eigen::Matrix4d E = (M * c.dt).exp();
  const Eigen::Matrix3d Ad = E.topLeftCorner<3, 3>();
  const Eigen::Vector3d Bd = E.topRightCorner<3, 1>();
  const Eigen::RowVector3d Cp(1, 0, 0), Cv(0, 1, 0), Ca(-kp, -kd, kp);
  q->Fp = q->Fv = q->Fa = MatX::Zero(H, 3);
  MatX Pp = MatX::Zero(H, H), Pv = MatX::Zero(H, H), Pa = MatX::Zero(H, H);
  // Ad^k for k = 0 … H.
  std::vector<Eigen::Matrix3d> Apow(static_cast<std::size_t>(H) + 1);
  Apow[0].setIdentity();
  for (int k = 1; k <= H; ++k) Apow[k] = Ad * Apow[k - 1];
  for (int k = 1; k <= H; ++k) {
    q->Fp.row(k - 1) = Cp * Apow[k];
    q->Fv.row(k - 1) = Cv * Apow[k];
    q->Fa.row(k - 1) = Ca * Apow[k];
    for (int j = 0; j < k; ++j) {
      const Eigen::Vector3d g = Apow[k - 1 - j] * Bd;
      Pp(k - 1, j) = Cp * g;
      Pv(k - 1, j) = Cv * g;
      Pa(k - 1, j) = Ca * g;
    }
  }
  // Move blocking: w = T u, u the nb decision variables, each held over its block of steps.
  const int nb = c.blocks;
  q->nb = nb;
  q->T = MatX::Zero(H, nb);
  const std::vector<int> len = block_lengths(H, nb);
  for (int b = 0, k = 0; b < nb; ++b)
    for (int s = 0; s < len[static_cast<std::size_t>(b)]; ++s) q->T(k++, b) = 1.0;
  q->Pp = Pp * q->T;
  q->Pv = Pv * q->T;
  q->Pa = Pa * q->T;
  // Cost Hessian (halved): PpᵀQPp + r TᵀT + r_Δ (DT)ᵀ(DT), D the first difference of w (row 0: w_0).
  VecX Qd = VecX::Constant(H, c.q_track);
  Qd(H - 1) = c.q_terminal;
  MatX D = MatX::Identity(H, H);
  for (int k = 1; k < H; ++k) D(k, k - 1) = -1.0;
  const MatX DT = D * q->T;
  const MatX PtQ = q->Pp.transpose() * Qd.asDiagonal();
  const MatX Hm = PtQ * q->Pp + c.r_rate * q->T.transpose() * q->T + c.r_change * DT.transpose() * DT;
  const Eigen::LLT<MatX> llt(Hm);
  const MatX L = llt.matrixL();
  const MatX Linv = L.triangularView<Eigen::Lower>().solve(MatX::Identity(nb, nb));
  q->LinvT = Linv.transpose();
  q->LinvAc = Linv * (PtQ * q->Fp);
  q->Linvag = Linv * (PtQ * VecX::Ones(H));
  q->Linve1 = Linv * DT.row(0).transpose();
  q->r_change = c.r_change;
  MatX G(6 * H + 2 * nb, nb);
  G << q->Pp, -q->Pp, q->Pv, -q->Pv, q->Pa, -q->Pa, MatX::Identity(nb, nb), -MatX::Identity(nb, nb);
  q->Gt = G * q->LinvT;
  const int m = 6 * H + 2 * nb;
  q->h = VecX::Zero(m);
  q->b = VecX::Zero(nb);
  q->z = VecX::Zero(nb);
  q->opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(nb));
  nlopt_set_min_objective(q->opt, objective, q.get());
  const std::vector<double> tol(static_cast<std::size_t>(m), 1e-9);
  nlopt_add_inequality_mconstraint(q->opt, static_cast<unsigned>(m), constraints, q.get(), tol.data());
  nlopt_set_xtol_rel(q->opt, 1e-5);
  nlopt_set_ftol_abs(q->opt, 1e-8);
  nlopt_set_maxeval(q->opt, c.max_evaluations);
  return q;
}

// Fills q.h for state x0 (p, ṗ, v) and the bounds; relaxed: the speed and acceleration rows never bind.
void set_rhs(AxisQp& q, const Eigen::Vector3d& x0, double pmin, double pmax, double vmax, double amax, double wmax,
             bool relaxed) {
  const int H = q.H;
  const VecX p = q.Fp * x0, v = q.Fv * x0, a = q.Fa * x0;
  const double vm = relaxed ? kRelaxed : vmax, am = relaxed ? kRelaxed : amax;
  q.h.segment(0, H) = VecX::Constant(H, pmax) - p;
  q.h.segment(H, H) = p - VecX::Constant(H, pmin);
  q.h.segment(2 * H, H) = VecX::Constant(H, vm) - v;
  q.h.segment(3 * H, H) = VecX::Constant(H, vm) + v;
  q.h.segment(4 * H, H) = VecX::Constant(H, am) - a;
  q.h.segment(5 * H, H) = VecX::Constant(H, am) + a;
  q.h.segment(6 * H, 2 * q.nb).setConstant(wmax);
}

// Largest constraint violation of z (≤ 0: all bounds hold).
double violation(const AxisQp& q) { return (q.Gt * q.z - q.h).maxCoeff(); }

}  // namespace

Error MpcConfig::validate() const {
  std::string bad;
  char b[160];
  auto check = [&](bool ok, const char* name, double v, const char* range) {
    if (ok) return;
    std::snprintf(b, sizeof b, "%smpc.%s = %g (valid %s)", bad.empty() ? "" : "; ", name, v, range);
    bad += b;
  };
  check(dt > 0 && dt <= 1, "dt", dt, "(0, 1] s");
  check(horizon >= 2 && horizon <= 80, "horizon", horizon, "[2, 80] steps");
  check(kp_xy > 0 && kp_xy <= 100, "kp_xy", kp_xy, "(0, 100]");
  check(kp_z > 0 && kp_z <= 100, "kp_z", kp_z, "(0, 100]");
  check(kd_xy > 0 && kd_xy <= 50, "kd_xy", kd_xy, "(0, 50]");
  check(kd_z > 0 && kd_z <= 50, "kd_z", kd_z, "(0, 50]");
  check(speed_max > 0 && speed_max <= 10, "speed_max", speed_max, "(0, 10] m/s");
  check(ref_speed_max > 0 && ref_speed_max <= 10, "ref_speed_max", ref_speed_max, "(0, 10] m/s");
  check(accel_max > 0 && accel_max <= 20, "accel_max", accel_max, "(0, 20] m/s^2");
  check(q_track > 0 && q_track <= 1e4, "q_track", q_track, "(0, 1e4]");
  check(q_terminal > 0 && q_terminal <= 1e4, "q_terminal", q_terminal, "(0, 1e4]");
  check(r_rate >= 0 && r_rate <= 1e4, "r_rate", r_rate, "[0, 1e4]");
  check(r_change >= 0 && r_change <= 1e4, "r_change", r_change, "[0, 1e4]");
  check(blocks >= 1 && blocks <= horizon, "blocks", blocks, "[1, mpc.horizon]");
  check(max_evaluations >= 5 && max_evaluations <= 10000, "max_evaluations", max_evaluations, "[5, 10000]");
  for (int k = 0; k < 3; ++k)
    if (!(ws_min[k] < ws_max[k]) || !std::isfinite(ws_min[k]) || !std::isfinite(ws_max[k])) {
      std::snprintf(b, sizeof b, "%smpc.ws_min[%d] = %g must be below mpc.ws_max[%d] = %g", bad.empty() ? "" : "; ", k,
                    ws_min[k], k, ws_max[k]);
      bad += b;
    }
  return bad.empty() ? Error{} : Error(bad);
}

MpcTracker::MpcTracker(const MpcConfig& cfg) : cfg_(cfg) {
  qp_[0] = build_axis(cfg, cfg.kp_xy, cfg.kd_xy);
  qp_[1] = build_axis(cfg, cfg.kp_xy, cfg.kd_xy);
  qp_[2] = build_axis(cfg, cfg.kp_z, cfg.kd_z);
  for (auto& w : w_) w.assign(static_cast<std::size_t>(cfg.horizon), 0.0);
  reset(Vec3::Zero());
}

MpcTracker::~MpcTracker() = default;

std::unique_ptr<MpcTracker> MpcTracker::create(const MpcConfig& cfg, Error& err) {
  err = cfg.validate();
  if (err) return nullptr;
  return std::unique_ptr<MpcTracker>(new MpcTracker(cfg));
}

void MpcTracker::reset(const Vec3& p) {
  v_ = p;
  for (auto& w : w_) std::fill(w.begin(), w.end(), 0.0);
  for (auto& q : qp_) q->z.setZero();
  for (auto& u : u_) u = Eigen::VectorXd::Zero(cfg_.blocks);
  plan_.assign(static_cast<std::size_t>(cfg_.horizon) + 1, p);
  plan_vel_.assign(static_cast<std::size_t>(cfg_.horizon), Vec3::Zero());
  plan_acc_.assign(static_cast<std::size_t>(cfg_.horizon), Vec3::Zero());
}

void MpcTracker::solve(const Vec3& p, const Vec3& vel, const Vec3& goal, double xy_scale) {
  const int H = cfg_.horizon;
  plan_[0] = p;
  for (int ax = 0; ax < 3; ++ax) {
    AxisQp& q = *qp_[static_cast<std::size_t>(ax)];
    std::vector<double>& w = w_[static_cast<std::size_t>(ax)];
    const Eigen::Vector3d x0(p[ax], vel[ax], v_[ax]);
    const double wmax = cfg_.ref_speed_max * (ax < 2 ? std::clamp(xy_scale, 1e-3, 1.0) : 1.0);
    q.b = q.LinvAc * x0 - q.Linvag * goal[ax] - q.r_change * w[0] * q.Linve1;
    // Warm start: the previous plan (re-solved a fraction of dt later, it has barely moved).
    const VecX w0 = u_[static_cast<std::size_t>(ax)];
    bool relaxed = false;
    for (int attempt = 0; attempt < 2; ++attempt) {
      set_rhs(q, x0, cfg_.ws_min[ax], cfg_.ws_max[ax], cfg_.speed_max, cfg_.accel_max, wmax, relaxed);
      // z = Lᵀ w of the warm start.
      q.z = q.LinvT.triangularView<Eigen::Upper>().solve(w0);
      q.evaluations = 0;
      double f = 0;
      nlopt_optimize(q.opt, q.z.data(), &f);
      stats_.evaluations += static_cast<std::uint64_t>(q.evaluations);
      ++stats_.qps;
      if (violation(q) <= kFeasTol) break;
      if (relaxed) {
        ++stats_.failed;
        break;
      }
      relaxed = true;
      ++stats_.relaxed;
    }
    VecX& u = u_[static_cast<std::size_t>(ax)];
    u = (q.LinvT * q.z).cwiseMax(-wmax).cwiseMin(wmax);
    const VecX ws = q.T * u;
    for (int k = 0; k < H; ++k) w[static_cast<std::size_t>(k)] = ws(k);
    const VecX pp = q.Fp * x0 + q.Pp * u, pv = q.Fv * x0 + q.Pv * u, pa = q.Fa * x0 + q.Pa * u;
    for (int k = 0; k < H; ++k) {
      plan_[static_cast<std::size_t>(k) + 1][ax] = pp(k);
      plan_vel_[static_cast<std::size_t>(k)][ax] = pv(k);
      plan_acc_[static_cast<std::size_t>(k)][ax] = pa(k);
    }
  }
}

const Vec3& MpcTracker::advance(double Ts) {
  for (int ax = 0; ax < 3; ++ax) v_[ax] += w_[static_cast<std::size_t>(ax)][0] * Ts;
  return v_;
}

}  // namespace derg::baselines
