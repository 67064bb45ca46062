// The per-agent D-ERG update (docs/theory.md §1, §11): v ← v + Ts · Δ · ρ, Δ = max(0, min_j Δ_j).
//
// [SECTION] 1 make_model: validation and precomputation (thrust interval §4.4, Lyapunov P §3.2/3.3)
// [SECTION] 2 update: target clamp, DSM terms (Lyapunov §3.1–3.3 or trajectory §3.5),
//             neighbours (spheres §6, tubes §7, staleness §6.3), navigation field (§2), step.
#include "core/governor/governor.h"

#include "core/model/hexrotor.h"

#include "core/governor/conditions.h"
#include "core/governor/dsm_invariance.h"
#include "core/governor/error_margin.h"
#include "core/governor/governor_model.h"
#include "core/governor/governor_settings.h"
#include "core/governor/nav_field.h"
#include "core/governor/optimal_p.h"
#include "core/governor/tube_geometry.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace derg::governor {

void ModelDeleter::operator()(Model* m) const { delete m; }

// ---------------------------------------------------------------------------------------------
// [SECTION] 1 make_model
// ---------------------------------------------------------------------------------------------

namespace {

// Appends "name = value is outside range" when !ok.
struct Checker {
  std::ostringstream os;
  void need(bool ok, const char* name, double value, const char* range) {
    if (ok) return;
    if (os.tellp() > 0) os << "; ";
    os << "governor." << name << " = " << value << " is outside " << range;
  }
  void fail(const std::string& msg) {
    if (os.tellp() > 0) os << "; ";
    os << msg;
  }
  std::string str() const { return os.str(); }
};

double terminal_hook(const void* ctx, const model::QuadState& x, const Vec3& v);

bool in(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

}  // namespace

ModelPtr make_model(const GovernorConfig& cfg, const world::World& world, const model::VehicleParams& prm,
                    const control::LeeGains& gains, double agent_radius, Error& err, double Ts) {
  err.clear();
  Checker ck;
  const GovernorConfig& c = cfg;
  // Each setting against its descriptor (governor_settings.h): its interval and cross-field bound.
  const double kd_min = std::min(gains.kd_xy, gains.kd_z);
  const double span = prm.f_max - prm.f_min;
  for (const Setting& s : kSettings) {
    if (s.kind == SettingKind::Switch || s.kind == SettingKind::Bool) continue;
    const double x = s.get(c);
    if (s.kind == SettingKind::Enum) {
      std::string names = "{";
      names += names_text(s);
      names += '}';
      ck.need(x < s.n_names, s.name, x, names.c_str());
      continue;
    }
    const SettingInterval& r = s.interval;
    bool ok = in_interval(r, x);
    switch (s.bound) {
      case SettingBound::Interval:
        break;
      case SettingBound::BelowSetting:
        ok = ok && x < kSettings[static_cast<std::size_t>(setting_index(s.below))].get(c);
        break;
      case SettingBound::TwiceMinKd:
        ok = std::isfinite(x) && x >= r.lo && x < 2.0 * kd_min;
        break;
      case SettingBound::HalfThrustSpan:
        ok = std::isfinite(x) && x >= r.lo && x < 0.5 * span;
        break;
      case SettingBound::Integer:
        ok = ok && x == std::floor(x);
        break;
    }
    ck.need(ok, s.name, x, valid_text(s).c_str());
  }
  if (in(c.pred_horizon, 0.05, 10.0) && in(c.pred_dt, 0.0005, 0.05) && c.pred_horizon / c.pred_dt > 2000.0 + 1e-9)
    ck.fail("governor.pred_horizon / governor.pred_dt = " + std::to_string(c.pred_horizon / c.pred_dt) +
            " steps exceeds 2000");
  ck.need(std::isfinite(agent_radius) && agent_radius > 0.0 && agent_radius <= 2.0, "agent_radius (R_a)", agent_radius,
          "(0, 2]");
  if (const Error e = prm.validate()) ck.fail("vehicle parameters: " + e.message);
  if (const Error e = gains.validate()) ck.fail("controller gains: " + e.message);
  if (const Error e = world.room.validate()) ck.fail("room: " + e.message);
  if (!ck.str().empty()) {
    err = Error{ck.str()};
    return nullptr;
  }

  ModelPtr mp(new Model);
  Model& m = *mp;
  m.cfg = cfg;
  m.world = world;
  m.prm = prm;
  m.gains = gains;
  m.Ra = agent_radius;
  m.planes = world.room.planes();
  m.floor_z = world.room.min.z();
  m.kp = Vec3(gains.kp_xy, gains.kp_xy, gains.kp_z);
  m.kd = Vec3(gains.kd_xy, gains.kd_xy, gains.kd_z);

  // §4.4: four motor limits with torque headroom Δf give the total-thrust interval.
  const double weight = prm.mass * prm.gravity;
  m.T_min = 4.0 * (prm.f_min + c.motor_torque_reserve);
  m.T_max = 4.0 * (prm.f_max - c.motor_torque_reserve);
  double rotor_b_max = 0.0;  // hexrotor: max_i ‖b_i‖ (§16.2), also the prediction's error share below
  if (prm.type == model::VehicleType::Hexrotor) {
    // §16.2 rotor rows: rotor i's force part is h_i + m b_iᵀ a (b_i: row i of A⁻¹'s force block,
    // h the hover thrusts); ‖a‖ ≤ a_max keeps it in [f_min + Δf, f_max − Δf] for every rotor.
    // T_min/T_max keep the quadrotor meaning of the vertical range (only reported).
    const model::HexAllocation& al = model::hex_allocation(prm);
    const Motors h = prm.hover_motors();
    const double lo = prm.f_min + c.motor_torque_reserve, hi = prm.f_max - c.motor_torque_reserve;
    m.a_max = 1e300;
    for (int i = 0; i < 6; ++i) {
      const double bi = al.Ainv.block<1, 3>(i, 0).norm();
      rotor_b_max = std::max(rotor_b_max, bi);
      m.a_max = std::min(m.a_max, std::min(hi - h[i], h[i] - lo) / (prm.mass * bi));
    }
    m.T_min = 6.0 * lo;
    m.T_max = 6.0 * hi;
    if (!(m.a_max > 0.0)) {
      std::ostringstream os;
      os << "governor.motor_torque_reserve = " << c.motor_torque_reserve << " leaves a hovering rotor of the hexrotor"
         << " outside [f_min + reserve, f_max − reserve] = [" << lo << ", " << hi << "] N";
      err = Error{os.str()};
      return nullptr;
    }
  } else {
    if (!(m.T_min < weight && weight < m.T_max)) {
      std::ostringstream os;
      os << "governor.motor_torque_reserve = " << c.motor_torque_reserve << " leaves the thrust interval [" << m.T_min
         << ", " << m.T_max << "] N, which does not contain the weight " << weight << " N";
      err = Error{os.str()};
      return nullptr;
    }
    // §3.2 thrust rows: ‖K_p e + K_d ė‖ ≤ min(T_max − mg, mg − T_min)/m keeps T in [T_min, T_max].
    m.a_max = std::min(m.T_max - weight, weight - m.T_min) / prm.mass;
  }

  // §3.2 traditional P, or §3.3 optimally aligned P (also the terminal set of the trajectory DSM).
  if (c.dsm == DsmType::Lyapunov) {
    const Eigen::Matrix2d Pxy = traditional_p(gains.kp_xy, gains.kd_xy, c.epsilon);
    const Eigen::Matrix2d Pz = traditional_p(gains.kp_z, gains.kd_z, c.epsilon);
    m.thrust_fam.set(Pxy, Pz);
    m.pos_fam.set(Pxy, Pz);
  } else {
    const OptimalP txy = optimal_p(gains.kp_xy, gains.kd_xy, {gains.kp_xy, gains.kd_xy}, c.lyap_decay);
    const OptimalP tz = optimal_p(gains.kp_z, gains.kd_z, {gains.kp_z, gains.kd_z}, c.lyap_decay);
    const OptimalP pxy = optimal_p(gains.kp_xy, gains.kd_xy, {1.0, 0.0}, c.lyap_decay);
    const OptimalP pz = optimal_p(gains.kp_z, gains.kd_z, {1.0, 0.0}, c.lyap_decay);
    if (!(txy.ok && tz.ok && pxy.ok && pz.ok)) {
      err = Error{"governor.lyap_decay = " + std::to_string(c.lyap_decay) +
                  ": no optimally aligned Lyapunov matrix exists for these gains (decrease lyap_decay)"};
      return nullptr;
    }
    m.thrust_fam.set(txy.P, tz.P);
    // Position family [I]: the at-rest-aligned P (w = (1, 0)) admits the largest reference jump
    // from rest, but a moving reference is limited by the ramp state z = (−k_d/k_p·u, u), for
    // which the traditional P is already near the ideal (V(z)·[P⁻¹]₁₁ ≈ (k_d/k_p)² u²). Keep,
    // per axis, whichever of the two has the smaller ramp figure V(z)·[P⁻¹]₁₁.
    auto ramp_merit = [](const Eigen::Matrix2d& P, double kp, double kd) {
      const Eigen::Vector2d z(-kd / kp, 1.0);
      return z.dot(P * z) * P.inverse()(0, 0);
    };
    auto pick = [&](const Eigen::Matrix2d& Popt, double kp, double kd) {
      const Eigen::Matrix2d Pt = traditional_p(kp, kd, c.epsilon);
      return ramp_merit(Popt, kp, kd) <= ramp_merit(Pt, kp, kd) ? Popt : Pt;
    };
    m.pos_fam.set(pick(pxy.P, gains.kp_xy, gains.kd_xy), pick(pz.P, gains.kp_z, gains.kd_z));
  }
  // §3.4 invariance DSM: invariant polygons per loop, seeded with (and containing) the level sets
  // above, found once per gain set (process-wide cache) and verified from their vertices.
  if (c.dsm == DsmType::Invariance) {
    m.invariance = true;
    const std::array<double, 2> kp{gains.kp_xy, gains.kp_z}, kd{gains.kd_xy, gains.kd_z};
    for (int l = 0; l < 2; ++l) {
      const int axis = l == 0 ? 0 : 2;
      PolygonSpec s;
      s.kp = kp[l];
      s.kd = kd[l];
      // The gauge of a level set {V ≤ Γ} decays at μ/2 when V̇ ≤ −μV; the polygons get the same
      // rate (at least 10⁻³ 1/s, so that invariance is strict and survives rounding).
      s.lambda = std::max(0.5 * c.lyap_decay, 1e-3);
      s.n = static_cast<int>(c.invariance_vertices);
      s.c = Eigen::Vector2d(kp[l], kd[l]);
      s.P = m.thrust_fam.P[axis];
      m.inv_thrust[l] = invariant_polygon(s);
      s.c = Eigen::Vector2d(1.0, 0.0);
      s.P = m.pos_fam.P[axis];
      m.inv_pos[l] = invariant_polygon(s);
      for (const auto* r : {m.inv_thrust[l].get(), m.inv_pos[l].get()})
        if (!r->ok) {
          err = Error{"governor.dsm = invariance: " + r->message + " for the " + (l == 0 ? "xy" : "z") +
                      " gains (decrease governor.lyap_decay or change governor.invariance_vertices)"};
          err.field = "governor.dsm";
          return nullptr;
        }
    }
  }
  // Bounded measurement error (docs/robustness.md §4): every position constraint tightened by
  // μ_p, the thrust budget by μ_a (the larger of the xy and z loops).
  {
    const ErrorMargins exy = error_margins(gains.kp_xy, gains.kd_xy, c.error_position, c.error_velocity);
    const ErrorMargins ez = error_margins(gains.kp_z, gains.kd_z, c.error_position, c.error_velocity);
    // The model gap (docs/robustness.md §5) is one more deviation of the true positions from the
    // linear prediction: its margin adds to μ_p. With model_margin_auto it is at least the
    // measured cover of the envelope holding κ·ρ_max and the motor lag, which depends on the
    // error state: its floor goes into μ_p, the rest (up to the cover's largest margin) is
    // gap_margin() of each evaluated state. Outside every measured envelope the configuration is
    // refused.
    double mu_model = c.model_margin;
    std::ostringstream os;
    if (c.model_margin_auto && prm.type != model::VehicleType::Crazyflie) {
      os << "governor.model_margin_auto covers the gap measured for the Crazyflie only (docs/robustness.md §5); for "
            "the "
         << model::kVehicleTypeNames[static_cast<int>(prm.type)]
         << " set governor.model_margin_auto: false and a governor.model_margin covering a gap you measured "
            "(docs/theory.md §16.5)";
      err = Error{os.str()};
      err.field = "governor.model_margin_auto";
      return nullptr;
    }
    if (c.model_margin_auto) {
      const ModelGapCover* cover = model_gap_cover(c.kappa * c.rho_max, prm.motor_tau, c.protocol);
      if (!cover) {
        const ModelGapCover& wide = kModelGapCovers[kModelGapCoverCount - 1];
        os << "governor.kappa · governor.rho_max = " << c.kappa * c.rho_max << " m/s with motor_tau = " << prm.motor_tau
           << " s is outside the measured model-gap envelope (κ·ρ_max ≤ " << wide.ref_speed_max << " m/s, motor_tau ≤ "
           << wide.motor_tau_max
           << " s, docs/robustness.md §5): lower them, or set governor.model_margin_auto: false and a "
              "governor.model_margin covering a gap you measured";
        err = Error{os.str()};
        err.field = "governor.model_margin_auto";
        return nullptr;
      }
      // max(model_margin, floor + min(margin − floor, γ·s(x))) ≤ floor' + min(margin − floor', γ·s(x))
      // with floor' = max(model_margin, floor).
      const double floor = std::max(mu_model, cover->floor);
      m.gap_cap = std::max(0.0, cover->margin - floor);
      m.gap_gamma = m.gap_cap > 0.0 ? cover->gamma : 0.0;
      m.gap_kp = m.kp;
      mu_model = floor;
    }
    m.err_p = std::max(exy.position, ez.position) + mu_model;
    // Beyond here μ_model is its largest value, for the checks and messages that need the worst case.
    mu_model += m.gap_cap;
    const double worst = m.err_p + m.gap_cap;
    m.err_a = std::max(exy.acceleration, ez.acceleration);
    const double own = own_set_max(c);
    const char* own_name = c.protocol == Protocol::Tubes ? "tube_radius_max" : "sphere_radius";
    const bool measured = c.error_position > 0.0 || c.error_velocity > 0.0;
    if (m.err_a >= m.a_max)
      os << "governor.error_position = " << c.error_position << " m with governor.error_velocity = " << c.error_velocity
         << " m/s needs an acceleration margin of " << m.err_a << " m/s², the whole thrust budget " << m.a_max
         << " m/s² (docs/robustness.md §4)";
    else if (worst >= own && measured)
      os << "governor.error_position = " << c.error_position << " m with governor.error_velocity = " << c.error_velocity
         << " m/s needs a position margin of " << worst - mu_model << " m, with the model-gap margin " << mu_model
         << " m (governor.model_margin = " << c.model_margin
         << " m, model_margin_auto = " << (c.model_margin_auto ? "true" : "false") << ") " << worst
         << " m, not below governor." << own_name << " = " << own << " m (docs/robustness.md §4, §5)";
    else if (worst >= own)
      os << "the model-gap margin " << mu_model << " m (governor.model_margin = " << c.model_margin
         << " m, model_margin_auto = " << (c.model_margin_auto ? "true" : "false") << ") is not below governor."
         << own_name << " = " << own << " m (docs/robustness.md §5)";
    if (os.tellp() > 0) {
      err = Error{os.str()};
      return nullptr;
    }
  }
  m.gamma_T = gamma_thrust(m.thrust_fam, m.kp, m.kd, m.a_max - m.err_a);
  m.gamma_S = gamma_ball(m.pos_fam, c.sphere_radius - m.err_p);
  m.gamma_tube = gamma_ball(m.pos_fam, c.tube_radius_max - m.err_p);

  // §11 item 11: targets are clamped into the room shrunk by R_a + δ_w.
  // With a position margin μ_p the wall terms hold the reference μ_p farther out: the box shrinks by
  // μ_p too, so that a clamped target stays reachable (docs/robustness.md §5).
  const Vec3 shrink = Vec3::Constant(agent_radius + c.delta_w + m.err_p);
  m.r_lo = world.room.min + shrink;
  m.r_hi = world.room.max - shrink;
  if ((m.r_lo.array() > m.r_hi.array()).any()) {
    err = Error{"room is smaller than 2·(agent_radius + governor.delta_w) along some axis"};
    return nullptr;
  }
  m.u_max = c.kappa * c.rho_max;
  m.isotropic = gains.kp_xy == gains.kp_z && gains.kd_xy == gains.kd_z;
  m.metric = c.agent_xy_only ? Vec3(1.0, 1.0, 0.0) : Vec3(1.0, 1.0, 1.0 / c.agent_z_scale);
  m.metric_euclidean = m.metric == Vec3::Ones();

  // Interaction radius: two agents interact when their objects (sphere or tube) come within
  // 2R_a + ζ_a + inflation of each other; the objects' radii and lengths are in the extent the
  // caller measures, the message age in its max_age (see interaction_radius()).
  m.interaction_base = 2.0 * agent_radius + c.zeta_a;

  // §3.5 prediction setup (pointers into this heap-allocated model).
  m.pred.prm = &m.prm;
  m.pred.gains = &m.gains;
  m.pred.world = &m.world;
  m.pred.planes = m.planes;
  m.pred.agent_radius = agent_radius;
  m.pred.dt = c.pred_dt;
  m.pred.steps = std::max(1, static_cast<int>(std::lround(c.pred_horizon / c.pred_dt)));
  // The thrust the controller commands from the measured state differs from the prediction's by
  // at most mass·μ_a (robustness §4).
  m.pred.T_min = m.T_min + prm.mass * m.err_a;
  m.pred.T_max = m.T_max - prm.mass * m.err_a;
  if (prm.type == model::VehicleType::Hexrotor) {
    // §16.2: the prediction checks each rotor's command itself (torques included, so no reserve),
    // kept the measurement error's share m‖b_i‖μ_a away from the limits.
    m.pred.rotors = true;
    m.pred.rotor_margin = prm.mass * rotor_b_max * m.err_a;
    m.pred.rotor_half_span = 0.5 * (prm.f_max - prm.f_min);
  }
  m.pred.terminal = &terminal_hook;
  m.pred.ctx = &m;
  // The prediction's own error against the real loop (zero-order hold of pred_dt against the
  // control period, docs/robustness.md §6), added to its predicted minima.
  m.err_pred = m.err_p + prediction_error_bound(c.pred_dt);
  m.pred.floor_clear = m.err_pred;
  // Conditions beyond the per-field ranges (docs/robustness.md §2, §3).
  if (Error e = check_conditions(m, Ts)) {
    err = std::move(e);
    return nullptr;
  }
  return mp;
}

namespace {}  // namespace

double interaction_radius(const Model& m, double max_extent, double max_age) {
  // A delivered message is inflated by up to neighbour_growth·u_max·age (§6.3); and an agent that
  // comes into range must be heard before it interacts: with a lossy channel allow kDiscoverTime for
  // that, during which the pair closes by at most 2·u_max·kDiscoverTime. Beyond the radius the agents
  // are still ζ_a apart, so a neighbour heard late is repelled late, never missed.
  const double infl = m.cfg.neighbour_growth * m.u_max * std::max(0.0, max_age) + 2.0 * m.u_max * kDiscoverTime;
  return 1.2 * (m.interaction_base + infl + 2.0 * std::max(0.0, max_extent)) + 0.1;
}

namespace {
// §6.3 inflation of a sphere neighbour's message: its reference moved by ≤ u_max·age since the
// stamp and moves once more during this step.
double sphere_inflation(const Model& m, double age, double Ts) { return m.u_max * (age + Ts); }
}  // namespace

SphereReach sphere_reach(const Model& m, double Ts, bool lossy) {
  SphereReach r;
  r.exact = m.cfg.protocol == Protocol::Spheres;
  r.metric = m.metric;
  r.u_max = m.u_max;
  // g = d − 2R − 2S − u_max (age + Ts) ≤ ζ_a + margin; 1e-9 m covers rounding.
  const double margin = 1e-9 + (lossy ? 2.0 * m.u_max * kDiscoverTime : 0.0);
  r.base = 2.0 * m.Ra + 2.0 * m.cfg.sphere_radius + sphere_inflation(m, 0.0, Ts) + m.cfg.zeta_a + margin;
  r.adaptive = m.cfg.sphere_adaptive;
  r.s_max = m.cfg.sphere_radius;
  r.growth_rate = (m.cfg.neighbour_growth - 1.0) * m.u_max;
  r.Ts = Ts;
  return r;
}

TubeReach tube_reach(const Model& m, double Ts, bool lossy) {
  TubeReach r;
  r.exact = m.cfg.protocol == Protocol::Tubes;
  r.metric = m.metric;
  r.rate = m.cfg.neighbour_growth * m.u_max;
  // g = dist − 2R − s_ij − rate·(age + Ts) ≤ ζ_a + margin, with the own tube's change over two
  // steps since its broadcast (rate·2Ts); 1e-9 m covers rounding.
  const double margin = 1e-9 + (lossy ? 2.0 * m.u_max * kDiscoverTime : 0.0);
  r.base = 2.0 * m.Ra + m.cfg.zeta_a + r.rate * 3.0 * Ts + margin;
  return r;
}

bool neighbour_can_act(const Model& m, const Vec3& v_own, const Vec3& v_nb, double stamp, double t_read, double Ts,
                       bool lossy) {
  const SphereReach r = sphere_reach(m, Ts, lossy);
  if (!r.exact) return true;
  return r.can_act(r.metric.cwiseProduct(v_own), r.metric.cwiseProduct(v_nb), t_read - stamp);
}

double message_extent(const Message& msg) {
  const double far = std::max({(msg.p0 - msg.p).norm(), (msg.p1 - msg.p).norm(), (msg.v - msg.p).norm()});
  return far + std::max(0.0, msg.radius);
}

double message_extent_bound(const Model& m) {
  if (m.cfg.protocol == Protocol::Spheres) return 2.0 * m.cfg.sphere_radius;
  if (m.invariance) {
    // §3.4: the state stays in the thrust polygon set, whose coordinate slices lie in the scaled
    // polygons (a/h)·Π per axis; V_P is convex, so its maximum there is at a vertex.
    const double a = m.a_max - m.err_a;
    double V = 0.0;
    for (int ax = 0; ax < 3; ++ax) {
      const InvariantPolygon& p = m.inv_thrust[ax < 2 ? 0 : 1]->poly;
      double vmax = 0.0;
      for (int j = 0; j < p.n; ++j) vmax = std::max(vmax, p.vertex[j].dot(m.pos_fam.P[ax] * p.vertex[j]));
      V += vmax * (a / p.support_c) * (a / p.support_c);
    }
    return 2.0 * m.pos_fam.reach_ball(V) + m.cfg.tube_radius_max;
  }
  // V_P ≤ λ·V_T on each axis, λ the largest generalized eigenvalue of (P_pos, P_thrust).
  double lambda = 0.0;
  for (int a = 0; a < 3; ++a) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> es(m.pos_fam.P[a], m.thrust_fam.P[a],
                                                                 Eigen::EigenvaluesOnly);
    lambda = std::max(lambda, es.eigenvalues().maxCoeff());
  }
  return 2.0 * m.pos_fam.reach_ball(lambda * m.gamma_T) + m.cfg.tube_radius_max;
}

void reset(const Model& m, State& st, const Vec3& p0) {
  st.v = p0;
  st.started = true;
  st.last_msg.v = st.last_msg.p = st.last_msg.p0 = st.last_msg.p1 = p0;
  st.last_msg.radius = m.cfg.protocol == Protocol::Spheres ? m.cfg.sphere_radius : 0.0;
}

// ---------------------------------------------------------------------------------------------
// [SECTION] 2 update
// ---------------------------------------------------------------------------------------------

namespace {

// §11 item 11 clamp, plus a radial push out of cylinders (so attraction never pulls into one).
Vec3 clamp_target(const Model& m, const Vec3& r_in) {
  Vec3 r = r_in.cwiseMax(m.r_lo).cwiseMin(m.r_hi);
  for (const world::Cylinder& cyl : m.world.cylinders) {
    // The cylinder's δ_o layer lies μ_p farther out (docs/robustness.md §5.1), and so does the clamp.
    const double need = cyl.radius + m.Ra + m.err_p + m.cfg.delta_o;
    const Vec3 d(r.x() - cyl.x, r.y() - cyl.y, 0.0);
    const double n = d.norm();
    if (n >= need) continue;
    const Vec3 u = n > 1e-9 ? Vec3(d / n) : Vec3::UnitX();
    r.x() = cyl.x + need * u.x();
    r.y() = cyl.y + need * u.y();
  }
  return r.cwiseMax(m.r_lo).cwiseMin(m.r_hi);
}

// Index of the smallest entry.
template <std::size_t N>
int argmin(const std::array<double, N>& a) {
  int k = 0;
  for (int i = 1; i < static_cast<int>(N); ++i)
    if (a[i] < a[k]) k = i;
  return k;
}

// Reach of the future error along a unit direction n (§3.2 wall row). With equal gains on all
// axes the loop decouples along n, so V_n = [nᵀe nᵀė] P [nᵀe nᵀė]ᵀ is non-increasing on its own
// and bounds nᵀe by √(V_n [P⁻¹]₁₁) [I] (motion along a wall then costs no margin); otherwise
// the full V bounds it (Σ-form of dsm_lyapunov.h).
double reach_along(const Model& m, const Vec3& e, const Vec3& ed, double V_full, const Vec3& n) {
  if (!m.isotropic) return m.pos_fam.reach_dir(V_full, n);
  const double a = n.dot(e), b = n.dot(ed);
  const Eigen::Matrix2d& P = m.pos_fam.P[0];
  const double Vn = P(0, 0) * a * a + 2.0 * P(0, 1) * a * b + P(1, 1) * b * b;
  return std::sqrt(std::max(Vn, 0.0) * m.pos_fam.pinv11[0]);
}

// An own-set term, scaled by `scale` (κ, or 1 for the terminal margin), for the level ball of
// radius reach_ball(V) (§3.2 sphere row, §7 [I]) grown by the model gap's state part gm, inside
// the budget `own` − μ_p whose level is `gamma` (gamma_ball of that budget): scale·(Γ − V)/Γ, and
// with gm > 0 the same form scale·(1 − ((r + gm)/S')²), zero where r + gm = S'
// (docs/robustness.md §5 "Cover").
double ball_term(const Model& m, double scale, double V, double gamma, double own, double gm) {
  if (gm == 0.0) return scale * (gamma - V) / gamma;
  const double q = (m.pos_fam.reach_ball(V) + gm) / (own - m.err_p);
  return scale * (1.0 - q * q);
}

// Distance reach of the DSM in use along a unit n: the invariant polygon of §3.4, or the level
// set of §3.2.
double reach_n(const Model& m, const Vec3& e, const Vec3& ed, double V_P, const Vec3& n) {
  return m.invariance ? inv_reach_along(m, e, ed, n) : reach_along(m, e, ed, V_P, n);
}

}  // namespace

double certified_reach(const Model& m, const Vec3& e, const Vec3& ed, const Vec3& n) {
  return reach_n(m, e, ed, m.pos_fam.value(e, ed), n);
}

double certified_ball(const Model& m, const Vec3& e, const Vec3& ed) {
  return m.invariance ? inv_reach_ball(m, e, ed) : m.pos_fam.reach_ball(m.pos_fam.value(e, ed));
}

// §3.4 bounds. With equal gains on all axes (n·e, n·ė) obeys the 2-D loop for every fixed unit n,
// so the directional gauge max_n γ(n·e, n·ė) is non-increasing and bounds every linear row at
// once. With other gains the xy loop and the z loop are bounded separately and combined (the
// xy plane is again direction-free, its gains being equal on x and y).
double inv_thrust_bound(const Model& m, const Vec3& e, const Vec3& ed) {
  const InvariantPolygon& pxy = m.inv_thrust[0]->poly;
  if (m.isotropic) return pxy.gauge_dir(e, ed) * pxy.support_c;
  const InvariantPolygon& pz = m.inv_thrust[1]->poly;
  const double gxy = pxy.gauge_dir(Vec3(e.x(), e.y(), 0.0), Vec3(ed.x(), ed.y(), 0.0)) * pxy.support_c;
  const double gz = pz.gauge(e.z(), ed.z()) * pz.support_c;
  return std::hypot(gxy, gz);  // ‖w‖² = ‖w_xy‖² + w_z²
}

double inv_reach_along(const Model& m, const Vec3& e, const Vec3& ed, const Vec3& n) {
  const InvariantPolygon& pxy = m.inv_pos[0]->poly;
  if (m.isotropic) return pxy.gauge(n.dot(e), n.dot(ed)) * pxy.support_e;
  // n·e = ‖n_xy‖·(n̂_xy·e) + n_z·e_z, each part bounded by its own loop.
  const InvariantPolygon& pz = m.inv_pos[1]->poly;
  const double nxy = std::hypot(n.x(), n.y());
  double r = std::abs(n.z()) * pz.gauge(e.z(), ed.z()) * pz.support_e;
  if (nxy > 0.0) {
    const double a = (n.x() * e.x() + n.y() * e.y()) / nxy, b = (n.x() * ed.x() + n.y() * ed.y()) / nxy;
    r += nxy * pxy.gauge(a, b) * pxy.support_e;
  }
  return r;
}

double inv_reach_ball(const Model& m, const Vec3& e, const Vec3& ed) {
  const InvariantPolygon& pxy = m.inv_pos[0]->poly;
  if (m.isotropic) return pxy.gauge_dir(e, ed) * pxy.support_e;
  const InvariantPolygon& pz = m.inv_pos[1]->poly;
  const double rxy = pxy.gauge_dir(Vec3(e.x(), e.y(), 0.0), Vec3(ed.x(), ed.y(), 0.0)) * pxy.support_e;
  return std::hypot(rxy, pz.gauge(e.z(), ed.z()) * pz.support_e);
}

double terminal_margin(const Model& m, const model::QuadState& x, const Vec3& v, bool floor_ignored) {
  const Vec3 eT = x.p - v, edT = x.v;
  const double VT_T = m.thrust_fam.value(eT, edT), VT_P = m.pos_fam.value(eT, edT);
  const double ell = m.cfg.dsm_length;
  const double gm = gap_margin(m, eT, edT);  // the model gap from x̂ (docs/robustness.md §5)
  // Thrust level set, then every wall / cylinder half-space, then the own sphere (§3.2 rows).
  double term = (m.gamma_T - VT_T) / m.gamma_T;
  for (int w = 0; w < 6; ++w) {
    if (w == 4 && floor_ignored) continue;
    const double slack = m.planes[w].n.dot(v) + m.planes[w].d - m.Ra;
    term = std::min(term, (slack - m.err_p - gm - reach_along(m, eT, edT, VT_P, m.planes[w].n)) / ell);
  }
  for (const world::Cylinder& cyl : m.world.cylinders) {
    Vec3 u(v.x() - cyl.x, v.y() - cyl.y, 0.0);
    const double dist = u.norm();
    u = dist > 1e-9 ? Vec3(u / dist) : Vec3::UnitX();
    term = std::min(term, (dist - cyl.radius - m.Ra - m.err_p - gm - reach_along(m, eT, edT, VT_P, u)) / ell);
  }
  if (m.cfg.protocol == Protocol::Spheres)
    term = std::min(term, ball_term(m, 1.0, VT_P, m.gamma_S, m.cfg.sphere_radius, gm));
  return term;
}

namespace {
// Early-stop hook of the prediction: the terminal margin, the floor counted once cleared.
double terminal_hook(const void* ctx, const model::QuadState& x, const Vec3& v) {
  const Model& m = *static_cast<const Model*>(ctx);
  double t = terminal_margin(m, x, v, x.p.z() < m.floor_z + m.Ra + m.err_p);
  // Tubes: the terminal level ball is added to the tube radius, so stop only once it is small
  // (≤ 5 % of S⊥_max at the default stop margin 0.5).
  if (m.cfg.protocol == Protocol::Tubes)
    t = std::min(t, 1.0 - m.pos_fam.reach_ball(m.pos_fam.value(x.p - v, x.v)) / (0.1 * m.cfg.tube_radius_max));
  return t;
}
}  // namespace

namespace {

// The object this agent broadcasts for the exchange: segment [p0, p1] with radius (§6, §7).
struct OwnObject {
  Vec3 p0, p1;
  double radius = 0.0;
};

// Every DSM term of one update (§3, §6.1, §7 steps 2–3) and what computing them gave.
struct DsmTerms {
  std::array<double, kDsmCount> dsm;
  std::array<double, 6> planes;  // wall term per room plane
  OwnObject own;
  bool floor_ignored = false;
  PredictionResult pr;  // trajectory DSM only
  bool predicted = false;
};

// DSM terms of the Lyapunov DSMs (§3.1–3.3), own set of the sphere or tube protocol (§6.1, §6.4,
// §7 [I]). e = p − v, ė = ṗ; V_T, V_P the thrust- and position-aligned values.
void lyapunov_terms(const Model& m, const Vec3& v, const Vec3& e, const Vec3& ed, double V_T, double V_P, DsmTerms& t) {
  const GovernorConfig& c = m.cfg;
  const double kappa = c.kappa, ell = c.dsm_length;
  // §3.1/§3.2: Δ_T = κ (Γ_T − V_T)/Γ_T; §3.4: κ (1 − (G/a)²), G the polygon's bound on the
  // future ‖K_p e + K_d ė‖ and a the thrust budget (the same form: V/Γ is that ratio squared).
  if (m.invariance) {
    const double q = inv_thrust_bound(m, e, ed) / (m.a_max - m.err_a);
    t.dsm[kDsmThrust] = kappa * (1.0 - q * q);
  } else {
    t.dsm[kDsmThrust] = kappa * (m.gamma_T - V_T) / m.gamma_T;
  }
  // The state's model-gap margin (docs/robustness.md §5 "Cover"): with v frozen s(x) does not grow,
  // so every term below stays non-decreasing along the linear loop.
  const double gm = gap_margin(m, e, ed);
  // Walls (§3.2 wall row) as distance margins: κ (slack − max_{V≤V_P} (−n·e))/ℓ; it has the
  // same sign as Γ_w − V_P (a monotone reparametrisation) and is in m/s like the others.
  for (int w = 0; w < 6; ++w) {
    if (w == 4 && t.floor_ignored) continue;
    const double slack = m.planes[w].n.dot(v) + m.planes[w].d - m.Ra;
    t.planes[w] = kappa * (slack - m.err_p - gm - reach_n(m, e, ed, V_P, m.planes[w].n)) / ell;
  }
  // Cylinders (§3.2 [I]): the tangent half-space at the point of the obstacle nearest to v.
  for (const world::Cylinder& cyl : m.world.cylinders) {
    Vec3 u(v.x() - cyl.x, v.y() - cyl.y, 0.0);
    const double dist = u.norm();
    u = dist > 1e-9 ? Vec3(u / dist) : Vec3::UnitX();
    const double slack = dist - cyl.radius - m.Ra - m.err_p - gm;
    t.dsm[kDsmObstacles] = std::min(t.dsm[kDsmObstacles], kappa * (slack - reach_n(m, e, ed, V_P, u)) / ell);
  }
  // Own set (§6.1): V ≤ Γ(S) ⇒ ‖p − v‖ ≤ S; tubes: the level ball radius stays ≤ S⊥_max.
  if (c.protocol != Protocol::Tubes && m.invariance) {
    // §3.4: the polygon's ball, κ (1 − (R/S')²) with S' = S − μ_p (the form of (Γ_S − V)/Γ_S).
    const double R = inv_reach_ball(m, e, ed) + gm;
    const double q = R / (c.sphere_radius - m.err_p);
    t.dsm[kDsmOwnSet] = kappa * (1.0 - q * q);
    if (c.sphere_adaptive) t.own.radius = std::min(c.sphere_radius, R + m.err_p);
  } else if (c.protocol != Protocol::Tubes) {
    t.dsm[kDsmOwnSet] = ball_term(m, kappa, V_P, m.gamma_S, c.sphere_radius, gm);
    // Adaptive spheres (§6.4): broadcast the level ball the positions stay in, ≤ S.
    if (c.sphere_adaptive) t.own.radius = std::min(c.sphere_radius, m.pos_fam.reach_ball(V_P) + gm + m.err_p);
  } else if (m.invariance) {
    // Tubes with the invariance DSM (docs/theory.md §7 "Polygon capsule", §3.4): equal gains, the
    // capsule holding the polygon K of the future positions, its radius half of K's smallest
    // width (non-increasing while v is frozen, K being nested); other gains, the ball of
    // radius inv_reach_ball. Δ_own = κ(1 − (r_⊥/(S⊥_max − μ_p))²), the form of the level-set term.
    double r_perp = 0.0;
    if (m.isotropic) {
      const InvariantPolygon::Capsule cap = m.inv_pos[0]->poly.capsule(e, ed);
      r_perp = cap.r_perp;
      t.own.p0 = v - cap.r_par * cap.u;
      t.own.p1 = v + cap.r_par * cap.u;
    } else {
      r_perp = inv_reach_ball(m, e, ed);
    }
    r_perp += gm;
    t.own.radius = r_perp + m.err_p;
    const double q = r_perp / (c.tube_radius_max - m.err_p);
    t.dsm[kDsmOwnSet] = kappa * (1.0 - q * q);
  } else if (!m.isotropic) {
    // Anisotropic gains: the future positions stay in the level ball of radius reach(V_P).
    t.dsm[kDsmOwnSet] = ball_term(m, kappa, V_P, m.gamma_tube, c.tube_radius_max, gm);
    t.own.radius = m.pos_fam.reach_ball(V_P) + gm + m.err_p;
  } else {
    // Level-set capsule [I] (docs/theory.md §7): with equal gains on all axes the loop decouples
    // along any fixed direction u, so V = V_∥(u) + V_⊥(u) and each part is non-increasing on its
    // own while v is frozen. Hence for all future t: |e_∥| ≤ r_∥ and ‖e_⊥‖ ≤ r_⊥ with
    // r = √(V_part·[P⁻¹]₁₁): the positions stay in the capsule on [v − r_∥u, v + r_∥u] of radius
    // r_⊥. The axis is the u that maximises V_∥(u) = uᵀMu, M = [e ė] P [e ė]ᵀ, so V_∥ = λ₁(M),
    // V_⊥ = λ₂(M) (tr M = V): the thinnest capsule, and a V_⊥, hence an own-set term, that is
    // Lipschitz in the state (Weyl's inequality) also where ‖e‖ → 0 with ė ≠ 0. The nonzero
    // eigenvalues of M are those of the 2×2 P·G, G the Gram matrix of (e, ė): λ₁λ₂ = det P·‖e×ė‖².
    // Straight moves (e ∥ ė) give λ₂ = 0, a segment.
    const Eigen::Matrix2d& P = m.pos_fam.P[0];
    const double g00 = e.squaredNorm(), g01 = e.dot(ed), g11 = ed.squaredNorm();
    const double detG = std::max(0.0, g00 * g11 - g01 * g01);
    const double detP = P(0, 0) * P(1, 1) - P(0, 1) * P(0, 1);
    const double V = std::max(0.0, V_P);
    const double disc = std::sqrt(std::max(0.0, V * V - 4.0 * detP * detG));
    const double V_perp = V + disc > 0.0 ? std::min(V, 2.0 * detP * detG / (V + disc)) : 0.0;  // λ₂
    const double V_par = V - V_perp;                                                           // λ₁
    // The axis: the eigenvector of P·G for λ₁, c = (c₀, c₁) in the basis (e, ė).
    const double A00 = P(0, 0) * g00 + P(0, 1) * g01, A01 = P(0, 0) * g01 + P(0, 1) * g11;
    const double A10 = P(0, 1) * g00 + P(1, 1) * g01, A11 = P(0, 1) * g01 + P(1, 1) * g11;
    const Vec3 w1 = A01 * e + (V_par - A00) * ed, w2 = (V_par - A11) * e + A10 * ed;
    const Vec3 w = w1.squaredNorm() >= w2.squaredNorm() ? w1 : w2;
    const double wn = w.norm(), en = e.norm(), edn = ed.norm();
    Vec3 u = Vec3::Zero();
    if (wn > 1e-12 * (1.0 + V)) u = w / wn;
    else if (en > 1e-9) u = e / en;
    else if (edn > 1e-9) u = ed / edn;
    const double r_par = std::sqrt(V_par * m.pos_fam.pinv11_max);
    t.own.p0 = v - r_par * u;
    t.own.p1 = v + r_par * u;
    // The capsule grown by gm all round (V_⊥ ≥ 0, so reach_ball(V_⊥) = √(V_⊥·[P⁻¹]₁₁,max)).
    t.own.radius = m.pos_fam.reach_ball(V_perp) + gm + m.err_p;
    t.dsm[kDsmOwnSet] = ball_term(m, kappa, V_perp, m.gamma_tube, c.tube_radius_max, gm);
  }
}

// DSM terms of the trajectory DSM (§3.5): predict the nonlinear closed loop with v frozen, then
// normalised minima; own ball or tube (§7 steps 2–3).
void trajectory_terms(const Model& m, const model::QuadState& x, const Vec3& v, DsmTerms& t) {
  const GovernorConfig& c = m.cfg;
  const double kappa = c.kappa, ell = c.dsm_length;
  PredictionResult& pr = t.pr;
  predict_closed_loop(m.pred, x, v, pr);
  t.predicted = true;
  t.floor_ignored = pr.floor_ignored;
  t.dsm[kDsmThrust] = kappa * pr.thrust_margin;
  for (int w = 0; w < 6; ++w)
    if (pr.plane_slack[w] < 1e8) t.planes[w] = kappa * (pr.plane_slack[w] - m.err_pred) / ell;
  if (!m.world.cylinders.empty()) t.dsm[kDsmObstacles] = kappa * (pr.obstacle_slack - m.err_pred) / ell;
  // Terminal check (§3.5 last paragraph): x̂(T) inside the optimally aligned invariant sets.
  const double VT_P = m.pos_fam.value(pr.terminal.p - v, pr.terminal.v);
  const double term = terminal_margin(m, pr.terminal, v, pr.floor_ignored);
  // The predicted part is the full loop (its error μ_pred is in err_pred); beyond T the linear
  // model's level ball holds the positions, grown by the model gap from x̂(T) (robustness §5).
  const double reachT = m.pos_fam.reach_ball(VT_P) + gap_margin(m, pr.terminal.p - v, pr.terminal.v);
  if (c.protocol != Protocol::Tubes) {
    // §3.5 agent ball: κ min_τ (S − ‖v − p̂(τ)‖)/S,
    // Written as κ (S² − d²)/S² (same zero set, same scale as the Lyapunov form (Γ − V)/Γ).
    const double q = (pr.ball_max + m.err_pred) / c.sphere_radius;
    t.dsm[kDsmOwnSet] = kappa * (1.0 - q * q);
    if (c.sphere_adaptive)
      t.own.radius = std::min(c.sphere_radius, std::max(pr.ball_max + m.err_pred, reachT + m.err_p));
  } else {
    // §7 step 3: the tube holds the whole prediction; beyond T the positions stay in the
    // level ball of radius reach_T around v (an end of the axis), so the radius covers it.
    pr.tube.inflate_to(reachT);
    t.own.p0 = pr.tube.p0();
    t.own.p1 = pr.tube.p1();
    // The tube's radius covers the predicted part with μ_pred too (err_pred ≥ err_p).
    t.own.radius = pr.tube.radius() + m.err_pred;
    const double q = t.own.radius / c.tube_radius_max;  // §7 step 2, squared form as above
    t.dsm[kDsmOwnSet] = kappa * (1.0 - q * q);
  }
  t.dsm[kDsmTerminal] = kappa * term;
}

// The navigation field (§2) being summed: its terms and the normals of the constraints whose δ
// layer v is in (for the projection, §2.5).
struct Field {
  std::array<Vec3, kNfCount> nf;
  std::array<Vec3, kMaxProjection> normals;
  int n_norm = 0;
  double circ_scale = 0.0;  // magnitude of the attraction
  void add_normal(const Vec3& n) {
    if (n_norm < kMaxProjection) normals[n_norm++] = n;
  }
};

// Attraction, walls, floor, ceiling and cylinders (§2.1–2.3).
void room_field(const Model& m, const Vec3& r, const Vec3& v, Field& f) {
  const GovernorConfig& c = m.cfg;
  for (Vec3& t : f.nf) t.setZero();
  f.nf[kNfAttraction] = nf_attraction(r, v, c.eta);
  // Circulation is scaled by the attraction's magnitude so that it vanishes at the target
  // (no steady offset of v from r) [I]; away from r the magnitude is the constant α (§2.3).
  f.circ_scale = f.nf[kNfAttraction].norm();
  // Walls, floor, ceiling (§2.2), slack measured from the agent's surface. With a position margin
  // μ_p the slack is measured from the surface tightened by μ_p, as in the DSM terms: the field's δ
  // layer then lies where those terms are still positive instead of inside their zero set, where v
  // would crawl towards a layer it never reaches (docs/robustness.md §5.1).
  for (int w = 0; w < 6; ++w) {
    const double slack = m.planes[w].n.dot(v) + m.planes[w].d - m.Ra - m.err_p;
    f.nf[kNfWalls] += nf_ramp(slack, c.zeta_w, c.delta_w) * m.planes[w].n;
    if (slack <= c.delta_w) f.add_normal(m.planes[w].n);
  }
  // Vertical cylinders (§2.3): radial repulsion and circulation.
  for (const world::Cylinder& cyl : m.world.cylinders) {
    Vec3 u(v.x() - cyl.x, v.y() - cyl.y, 0.0);
    const double dist = u.norm();
    u = dist > 1e-9 ? Vec3(u / dist) : Vec3::UnitX();
    const double slack = dist - cyl.radius - m.Ra - m.err_p;  // tightened by μ_p as the walls
    const double ramp_o = nf_ramp(slack, c.zeta_o, c.delta_o);
    f.nf[kNfObstacles] += ramp_o * u;
    // Circulation faded as for agents.
    f.nf[kNfObstacleCirc] += c.alpha_o * std::min(1.0, ramp_o) * f.circ_scale * nf_circulation_dir(u);
    if (slack <= c.delta_o) f.add_normal(u);
  }
}

// What the neighbour pass found, for the diagnostics.
struct NeighbourSummary {
  int n_nb = 0, n_stale = 0, worst = -1;
  double min_slack = 1e9;
};

// Neighbours (§2.4, §6, §7): repulsion and circulation into the field, the pair DSM (tubes,
// adaptive spheres, §7 step 5) and the stale freeze (§6.3) into dsm.
NeighbourSummary neighbour_terms(const Model& m, const Input& in, const Vec3& r, const OwnObject& own, Field& f,
                                 std::array<double, kDsmCount>& dsm) {
  const GovernorConfig& c = m.cfg;
  const bool tubes = c.protocol == Protocol::Tubes;
  const double kappa = c.kappa, ell = c.dsm_length;
  const Vec3 W = m.metric;
  const double inv_width_a = 1.0 / (c.zeta_a - c.delta_a);
  const Vec3 a0 = W.cwiseProduct(own.p0), a1 = W.cwiseProduct(own.p1);
  const Vec3 mid_a = 0.5 * (a0 + a1);
  const double half_a = 0.5 * (a1 - a0).norm();
  NeighbourSummary s;
  // Sliding field (§2.6): the attraction loses its part into each neighbour in reach, weighted by
  // min(1, ramp), and is rescaled afterwards; a head-on neighbour gets full circulation.
  const bool sliding = c.agent_field == AgentField::Sliding;
  const Vec3 a_in = f.nf[kNfAttraction];
  const Vec3 wr = W.cwiseProduct(r);  // the target in the metric space
  const double a_norm = a_in.norm();
  Vec3 a_s = a_in;
  const std::size_t n_direct = in.inbox.size(), n_in = n_direct + in.inbox_refs.size();
  for (std::size_t k = 0; k < n_in; ++k) {
    const Message& msg = k < n_direct ? in.inbox[k] : *in.inbox_refs[k - n_direct];
    if (msg.sender == in.id || msg.sender < 0 || msg.stamp < 0.0) continue;
    ++s.n_nb;
    const double age = std::max(0.0, in.t - msg.stamp);
    const bool stale = age > c.neighbour_timeout;
    s.n_stale += stale;
    // §6.3: since its stamp the neighbour's reference moved by ≤ u_max·age (and moves once more
    // during this step); a tube may also grow, bounded by neighbour_growth × that.
    double s_ij, infl, dist;
    Vec3 wd;  // towards the neighbour, in the metric space
    Vec3 q;   // the neighbour's nearest point, in the metric space
    if (!tubes) {
      // Spheres: both objects are points (the references), no segment search.
      infl = sphere_inflation(m, age, in.Ts);
      // Adaptive spheres (§6.4): the neighbour's radius may have grown since its stamp, at most
      // by (neighbour_growth − 1)·u_max per second, never beyond S.
      s_ij = !c.sphere_adaptive
                 ? 2.0 * c.sphere_radius
                 : own.radius + grown_sphere_radius(msg.radius, c.sphere_radius, c.neighbour_growth - 1.0, infl);
      q = W.cwiseProduct(msg.v);
      wd = q - a0;
      dist = wd.norm();
    } else {
      s_ij = own.radius + std::max(0.0, msg.radius);
      infl = c.neighbour_growth * m.u_max * (age + in.Ts);
      const Vec3 b0 = W.cwiseProduct(msg.p0), b1 = W.cwiseProduct(msg.p1);
      // The axes are at least ‖m_a − m_b‖ − h_a − h_b apart (midpoints m, half lengths h): a
      // neighbour whose slack that bound keeps above ζ_a and above the smallest slack so far
      // changes nothing below, so the exact distance is skipped (1e-9 m absorbs rounding).
      const double g_lb =
          (0.5 * (b0 + b1) - mid_a).norm() - half_a - 0.5 * (b1 - b0).norm() - 2.0 * m.Ra - s_ij - infl - 1e-9;
      if (g_lb > c.zeta_a && g_lb >= s.min_slack) continue;
      const SegmentPair sp = closest_segments(a0, a1, b0, b1);
      q = sp.qb;
      wd = sp.qb - sp.qa;
      dist = sp.dist;
    }
    const double g = dist - 2.0 * m.Ra - s_ij - infl;
    if (g < s.min_slack) {
      s.min_slack = g;
      s.worst = msg.sender;
    }
    if (g > c.zeta_a) continue;
    // Direction away from the neighbour: −W·wd (gradient of the metric distance); coincident
    // objects get a deterministic direction by agent id (§11 item 3).
    Vec3 n = m.metric_euclidean ? Vec3(-wd) : Vec3(-W.cwiseProduct(wd));
    const double nn = m.metric_euclidean ? dist : n.norm();
    Vec3 circ_dir;  // circulation direction of the unit normal (from n before it is scaled)
    if (dist > 1e-6 && nn > 1e-9) {
      const double inv = 1.0 / nn;
      circ_dir = nf_agent_circulation_dir_scaled(n, inv);
      n *= inv;
    } else {
      n = Vec3::UnitX() * (in.id < msg.sender ? -1.0 : 1.0);
      circ_dir = nf_agent_circulation_dir_scaled(n, 1.0);
    }
    const double ramp = nf_ramp_inv(g, c.zeta_a, inv_width_a);
    f.nf[kNfAgents] += ramp * n;
    // Circulation α·min(1, ramp) [I]: full α from the δ layer inwards as in §2.4, faded to 0 at
    // the edge ζ_a of the influence region so that ρ stays continuous (a constant α switching on
    // at g = ζ_a makes v chatter on that boundary).
    double alpha = c.alpha_a * std::min(1.0, ramp);
    if (sliding) {
      // Sliding helps only round a neighbour that is in the way: a target inside the
      // neighbour's separation (‖r − q‖ < 2R + s_ij + infl) is waited for, as with the classic
      // field; the weight fades in over ζ_a beyond it (§2.6).
      const double clear = (wr - q).norm() - (dist - g);
      const double w = std::min(1.0, ramp) * std::clamp(clear / c.zeta_a, 0.0, 1.0);
      const double into = a_s.dot(n);
      if (into < 0.0) a_s -= w * into * n;
      if (a_norm > 1e-12) alpha = std::max(alpha, w * std::max(0.0, -a_in.dot(n) / a_norm));
    }
    f.nf[kNfAgentCirc] += alpha * f.circ_scale * circ_dir;
    if (g <= c.delta_a) f.add_normal(n);
    // §7 step 5: pairwise tube DSM (the tubes must not overlap).
    if (tubes || c.sphere_adaptive) dsm[kDsmAgents] = std::min(dsm[kDsmAgents], kappa * g / ell);
    // §6.3: a stale neighbour this close freezes v (its motion is no longer bounded by data).
    if (stale) dsm[kDsmStale] = 0.0;
  }
  if (sliding) {
    // Back to the attraction's magnitude, with a gain of at most kSlideGain (§2.6).
    const double ns = a_s.norm();
    if (ns > 1e-9) a_s *= a_norm / std::max(ns, a_norm / kSlideGain);
    f.nf[kNfAgents] += a_s - a_in;
  }
  return s;
}

// Non-cooperative movers (docs/theory.md §15): a person or a hand-flown drone, known by its
// measured body (a vertical capsule) and a speed bound, treated as an obstacle grown by its
// reach (bound × reaction time). A mover comes at the agent, so standing still at the edge of
// its set is not safe: the field must carry v away at the mover's speed while Δ > 0.
// - Margin: g = slack − μ_p − reach_u(V_P), the DSM's own distance margin, drives both the field
//   and the DSM, so the field's δ_o layer lies where Δ = κ·g/ℓ is still positive (with the bare
//   slack the DSM reached 0 before the push got strong and froze v, §15 "Retreat").
// - Field: repulsion ramp(g; ζ_o, δ_o)·u and circulation as for a cylinder (§2.3), and the part
//   of the attraction pointing into the mover removed with weight min(1, ramp), so the pull
//   back to the target does not cancel the push; the δ_o layer joins the projection (§2.5).
// - DSM: κ·g/ℓ into the obstacle term, the tangent half-space at the grown body's point nearest
//   to v (§3.2 [I], as for a cylinder).
void mover_terms(const Model& m, const Input& in, const Vec3& v, const Vec3& e, const Vec3& ed, double V_P, Field& f,
                 std::array<double, kDsmCount>& dsm) {
  const GovernorConfig& c = m.cfg;
  const Vec3 a_in = f.nf[kNfAttraction];
  const double gm = gap_margin(m, e, ed);  // the model gap's state part (robustness §5), once
  for (const Mover& mv : in.movers) {
    if (mv.agent == in.id) continue;
    const Vec3 q(mv.x, mv.y, std::clamp(v.z(), mv.z0, mv.z1));  // nearest axis point
    Vec3 u = v - q;
    const double dist = u.norm();
    u = dist > 1e-9 ? Vec3(u / dist) : Vec3::UnitX() * (in.id % 2 == 0 ? 1.0 : -1.0);
    const double g = dist - mv.radius - mv.reach - m.Ra - m.err_p - gm - reach_n(m, e, ed, V_P, u);
    const double ramp = nf_ramp(g, c.zeta_o, c.delta_o);
    if (ramp > 0.0) {
      const double w = std::min(1.0, ramp);
      const double into = a_in.dot(u);
      f.nf[kNfObstacles] += ramp * u - (into < 0.0 ? w * into : 0.0) * u;
      f.nf[kNfObstacleCirc] += c.alpha_m * w * f.circ_scale * nf_agent_circulation_dir(u);
      if (g <= c.delta_o) f.add_normal(u);
    }
    dsm[kDsmObstacles] = std::min(dsm[kDsmObstacles], c.kappa * std::max(g, c.delta_o) / c.dsm_length);
  }
}

// Keeps v, broadcasts it: a non-finite measurement or target cannot be certified (Δ = 0, §11
// item 4).
void hold(const Model& m, State& st, const Input& in, Diagnostics* diag) {
  const model::QuadState& x = *in.x;
  if (!st.started && x.p.allFinite()) reset(m, st, x.p);
  st.last_msg.sender = in.id;
  st.last_msg.stamp = in.t;
  st.last_msg.v = st.v;
  if (diag) {
    *diag = Diagnostics{};
    diag->v = st.v;
    diag->r = in.r;
  }
}

}  // namespace

void update(const Model& m, State& st, const Input& in, Diagnostics* diag) {
  const GovernorConfig& c = m.cfg;
  const model::QuadState& x = *in.x;
  if (!(x.p.allFinite() && x.v.allFinite() && in.r.allFinite() && std::isfinite(in.Ts))) {
    hold(m, st, in, diag);
    return;
  }
  if (!st.started) reset(m, st, x.p);
  const Vec3 v = st.v;
  const Vec3 r = clamp_target(m, in.r);
  const bool tubes = c.protocol == Protocol::Tubes;

  // ---- DSM terms (§3, §6.1, §7) ----
  DsmTerms t;
  t.dsm.fill(kDsmInactive);
  t.planes.fill(kDsmInactive);
  t.own = {v, v, c.sphere_radius};
  // Error state of the translational loop (§3.2): e = p − v, ė = ṗ.
  const Vec3 e = x.p - v, ed = x.v;
  const double V_T = m.thrust_fam.value(e, ed);  // thrust-aligned Lyapunov value
  const double V_P = m.pos_fam.value(e, ed);     // position-aligned Lyapunov value
  // Take-off (§11 item 5): while the body has not cleared the floor (p_z < floor + R_a), or the
  // reference itself is below that height, the floor DSM term is ignored; the floor repulsion of
  // the field (slack < δ_w ⇒ magnitude > 1, projection removes any downward part) lifts v.
  // With a position margin μ_p (measurement error, model gap) the floor counts once the body has
  // cleared it by μ_p, where its term can be positive (docs/robustness.md §5).
  t.floor_ignored = x.p.z() < m.floor_z + m.Ra + m.err_p || v.z() < m.floor_z + m.Ra + m.err_p;
  if (c.dsm != DsmType::Trajectory) lyapunov_terms(m, v, e, ed, V_T, V_P, t);
  else trajectory_terms(m, x, v, t);
  t.dsm[kDsmWalls] = t.planes[argmin(t.planes)];

  // ---- navigation field (§2) and neighbours (§2.4, §6, §7) ----
  Field f;
  room_field(m, r, v, f);
  const NeighbourSummary nb = neighbour_terms(m, in, r, t.own, f, t.dsm);
  if (!in.movers.empty()) mover_terms(m, in, v, e, ed, V_P, f, t.dsm);  // §15

  // Total field, δ-boundary projection (§2.5), cap.
  Vec3 rho = Vec3::Zero();
  for (const Vec3& term : f.nf) rho += term;
  const bool projected = nf_project(rho, f.normals.data(), f.n_norm);
  const double rn = rho.norm();
  const bool capped = rn > c.rho_max;
  if (capped) rho *= c.rho_max / rn;

  // Δ = max(0, min_j Δ_j) (§1, §11 item 4): a negative margin freezes v, never reverses it.
  const int active = argmin(t.dsm);
  const double delta = std::max(0.0, t.dsm[active]);
  // §11 item 1: the step uses the actual period, capped (a late call must not jump v).
  const double Ts = std::clamp(in.Ts, 0.0, 0.02);
  const Vec3 v_new = v + Ts * delta * rho;
  st.v = v_new;

  // Message (§6, §7): the sphere or tube this agent occupies, stamped now. The tube was computed
  // for the reference before this step; the receivers' inflation covers one step (u_max·Ts).
  Message& out = st.last_msg;
  out.sender = in.id;
  out.stamp = in.t;
  out.v = v_new;
  out.p = x.p;
  out.p0 = tubes ? t.own.p0 : v_new;
  out.p1 = tubes ? t.own.p1 : v_new;
  out.radius = t.own.radius;

  if (!diag) return;
  Diagnostics& d = *diag;
  d.dsm = t.dsm;
  d.dsm_planes = t.planes;
  d.active = t.dsm[active] < kDsmInactive ? active : -1;
  d.active_plane = argmin(t.planes);
  if (t.planes[d.active_plane] >= kDsmInactive) d.active_plane = -1;
  d.active_neighbour = nb.worst;
  d.delta = delta;
  d.nf = f.nf;
  d.rho = rho;
  d.projected = projected;
  d.n_projection = f.n_norm;
  d.rho_capped = capped;
  d.v = v_new;
  d.v_prev = v;
  d.r = in.r;
  d.r_clamped = r;
  d.has_error_state = true;
  d.e = e;
  d.ed = ed;
  d.tube_p0 = out.p0;
  d.tube_p1 = out.p1;
  d.tube_radius = out.radius;
  d.n_neighbours = nb.n_nb;
  d.n_stale = nb.n_stale;
  d.min_agent_slack = nb.min_slack;
  d.floor_ignored = t.floor_ignored;
  d.n_pred = 0;
  if (t.predicted) {
    d.n_pred = std::min(t.pr.n_pts, kPredDiagPoints);
    for (int k = 0; k < d.n_pred; ++k) d.pred[k] = t.pr.pts[k];
  }
}

PhasePlane phase_plane(const Model& m, const Diagnostics& d) {
  PhasePlane ph;
  if (!d.has_error_state) return ph;
  // The thrust set along the commanded acceleration error, a wall set along its inward normal,
  // otherwise the own ball along the error (§3.2).
  const Vec3 &e = d.e, &ed = d.ed, &v = d.v_prev;
  const LyapFamily* fam = &m.pos_fam;
  Vec3 dir;
  if (d.active == kDsmThrust) {
    const Vec3 a = m.kp.cwiseProduct(e) + m.kd.cwiseProduct(ed);
    dir = a.norm() > 1e-9 ? Vec3(a.normalized()) : Vec3::UnitZ();
    fam = &m.thrust_fam;
    ph.term = kDsmThrust;
    ph.V = m.thrust_fam.value(e, ed);
    ph.Gamma = m.gamma_T;
  } else if (d.active == kDsmWalls && d.active_plane >= 0) {
    const world::Plane& pl = m.planes[d.active_plane];
    dir = -pl.n;
    ph.term = kDsmWalls;
    // Equal gains: the wall term uses V along the normal only, which is the slice drawn.
    const double V_P = m.pos_fam.value(e, ed);
    const double r_n = reach_along(m, e, ed, V_P, pl.n);
    ph.V = m.isotropic ? r_n * r_n / m.pos_fam.pinv11[0] : V_P;
    // The level the term reaches zero at: the slack less the position margin μ_p and the
    // model gap's state part (docs/robustness.md §4, §5).
    ph.Gamma = gamma_plane(m.pos_fam, pl.n, pl.n.dot(v) + pl.d - m.Ra - m.err_p - gap_margin(m, e, ed));
  } else {
    dir = e.norm() > 1e-9 ? Vec3(e.normalized()) : Vec3::UnitX();
    // Tubes with the invariance DSM and equal gains (§7 "Polygon capsule"): the radius is the
    // reach across the capsule's axis, so the slice across it is the one the term uses.
    if (m.invariance && m.isotropic && m.cfg.protocol == Protocol::Tubes) {
      const InvariantPolygon::Capsule cap = m.inv_pos[0]->poly.capsule(e, ed);
      if (cap.w.squaredNorm() > 0.0) dir = cap.w;
      else if (cap.u.squaredNorm() > 0.0) dir = cap.u.unitOrthogonal();  // a segment: nothing across it
    }
    ph.term = kDsmOwnSet;
    ph.V = m.pos_fam.value(e, ed);
    ph.Gamma = m.cfg.protocol == Protocol::Tubes ? m.gamma_tube : m.gamma_S;
    // With the model gap's state part the term's zero set is the ball shrunk by it.
    if (const double gm = gap_margin(m, e, ed); gm > 0.0) {
      ph.Gamma = gamma_ball(m.pos_fam, std::max(0.0, own_set_max(m.cfg) - m.err_p - gm));
    }
  }
  ph.dir = dir;
  ph.e = e.dot(dir);
  ph.edot = ed.dot(dir);
  const Eigen::Matrix2d Pd = fam->along(dir);
  ph.P = {Pd(0, 0), Pd(0, 1), Pd(1, 0), Pd(1, 1)};
  // Invariance DSM with equal gains (§3.4): the slice of the term's set along dir is the 2-D
  // polygon scaled to the budget (the directional gauge reduces to γ on the slice; the tube's
  // capsule radius is the gauge of the slice across its axis).
  if (m.invariance && m.isotropic) {
    // The ratio of the row's bound to its budget is the one the DSM term uses (lyapunov_terms).
    const InvariantPolygon* poly = &m.inv_pos[0]->poly;
    double budget = 0.0, ratio = 0.0;
    const double gm = gap_margin(m, e, ed);  // the model gap's state part shrinks the budgets
    if (ph.term == kDsmThrust) {
      poly = &m.inv_thrust[0]->poly;
      budget = m.a_max - m.err_a;
      ratio = inv_thrust_bound(m, e, ed) / budget;
      budget /= poly->support_c;
    } else if (ph.term == kDsmWalls) {
      const world::Plane& pl = m.planes[d.active_plane];
      budget = pl.n.dot(v) + pl.d - m.Ra - m.err_p - gm;
      ratio = inv_reach_along(m, e, ed, pl.n) / budget;
      budget /= poly->support_e;
    } else if (m.cfg.protocol == Protocol::Tubes) {
      budget = m.cfg.tube_radius_max - m.err_p - gm;
      ratio = poly->gauge(dir.dot(e), dir.dot(ed)) * poly->support_e / budget;
      budget /= poly->support_e;
    } else {
      budget = m.cfg.sphere_radius - m.err_p - gm;
      ratio = inv_reach_ball(m, e, ed) / budget;
      budget /= poly->support_e;
    }
    if (budget > 0.0) {
      ph.polygon.reserve(static_cast<std::size_t>(2 * poly->n));
      for (int side = 0; side < 2; ++side)
        for (int j = 0; j < poly->n; ++j) {
          const Eigen::Vector2d x = (side == 0 ? 1.0 : -1.0) * budget * poly->vertex[static_cast<std::size_t>(j)];
          ph.polygon.push_back({x.x(), x.y()});
        }
      ph.V = ratio * ratio;
      ph.Gamma = 1.0;
    }
  }
  return ph;
}

}  // namespace derg::governor
