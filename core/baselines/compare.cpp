#include "core/baselines/compare.h"

#include <omp.h>

#include <algorithm>
#include <chrono>

namespace derg::baselines {

namespace {

int arrived(const sim::Simulation& s, const std::vector<Vec3>& goals, double tol) {
  int k = 0;
  for (int i = 0; i < s.num_agents(); ++i) k += (s.states()[i].p - goals[i]).norm() <= tol;
  return k;
}

}  // namespace

DmpcConfig dmpc_config_for(const scenario::SwapWorkload& w, const FlightOptions& o) {
  DmpcConfig d = o.dmpc;
  const sim::SimConfig& c = w.sim;
  const double m = c.agent_radius + o.ws_margin;
  d.mpc.ws_min = c.world.room.min + Vec3::Constant(m);
  d.mpc.ws_max = c.world.room.max - Vec3::Constant(m);
  d.mpc.kp_xy = c.gains.kp_xy;
  d.mpc.kd_xy = c.gains.kd_xy;
  d.mpc.kp_z = c.gains.kp_z;
  d.mpc.kd_z = c.gains.kd_z;
  d.mpc.speed_max = d.mpc.ref_speed_max = c.governor.kappa;
  return d;
}

FlightResult fly(const scenario::SwapWorkload& w, Method m, const FlightOptions& o, Error& err,
                 const StepObserver& observe) {
  using clock = std::chrono::steady_clock;
  sim::SimConfig cfg = w.sim;
  const bool mpc = m == Method::Dmpc;
  cfg.use_governor = !mpc;
  if (m == Method::DergLyapunovTubes || m == Method::DergLyapunovSpheres)
    cfg.governor.dsm = governor::DsmType::Lyapunov;
  if (m == Method::DergTrajectoryTubes) cfg.governor.dsm = governor::DsmType::Trajectory;
  cfg.governor.protocol = m == Method::DergLyapunovSpheres ? governor::Protocol::Spheres : governor::Protocol::Tubes;
  omp_set_num_threads(o.threads);
  const std::unique_ptr<sim::Simulation> sp = sim::Simulation::create(cfg, err);
  if (!sp) return {};
  sim::Simulation& s = *sp;
  std::unique_ptr<PriorityDmpc> dmpc;
  if (mpc) {
    dmpc = PriorityDmpc::create(dmpc_config_for(w, o), s.num_agents(), err);
    if (!dmpc) return {};
    dmpc->reset(s.states(), s.time());
  } else {
    for (int i = 0; i < s.num_agents(); ++i) s.set_target(i, w.goals[i]);
  }
  FlightResult r;
  r.method = kMethodNames[static_cast<std::size_t>(m)];
  r.agents = s.num_agents();
  const double n = s.num_agents();
  const double Ts = 1.0 / cfg.control_rate;
  double gov_sum = 0;
  std::uint64_t steps = 0;
  std::vector<Vec3> refs;
  const auto t0 = clock::now();
  while (s.time() < o.duration - 1e-9) {
    if (dmpc) {
      dmpc->step(s.time(), Ts, s.states(), w.goals, refs);
      for (int i = 0; i < s.num_agents(); ++i) s.set_target(i, refs[static_cast<std::size_t>(i)]);
    }
    s.step();
    ++steps;
    const sim::StepRecord& rec = s.record();
    r.min_separation = std::min(r.min_separation, rec.min_separation);
    if (!dmpc)
      for (const sim::AgentRecord& a : rec.agents) gov_sum += a.gov_seconds;
    if (observe) observe(s);
    if (steps % 10 == 0 && arrived(s, w.goals, o.arrive_tol) == s.num_agents()) {
      r.makespan = s.time();
      break;
    }
  }
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  r.sim_time = s.time();
  r.arrived = arrived(s, w.goals, o.arrive_tol) / n;
  r.violations = s.violation_count();
  r.rtf = wall > 0 ? r.sim_time / wall : 0.0;
  if (dmpc) {
    double solve = 0;
    for (int i = 0; i < dmpc->num_agents(); ++i) {
      solve += dmpc->info(i).solve_seconds;
      r.yields += dmpc->info(i).yields;
    }
    gov_sum = solve;
    const MpcStats st = dmpc->stats();
    r.qps = st.qps;
    r.relaxed = st.relaxed;
    r.failed = st.failed;
    r.us_per_qp = st.qps > 0 ? 1e6 * solve / static_cast<double>(st.qps) : 0.0;
    r.evals_per_qp = st.qps > 0 ? static_cast<double>(st.evaluations) / static_cast<double>(st.qps) : 0.0;
  }
  r.us_per_agent_step = steps > 0 ? 1e6 * gov_sum / (static_cast<double>(steps) * n) : 0.0;
  return r;
}

}  // namespace derg::baselines
