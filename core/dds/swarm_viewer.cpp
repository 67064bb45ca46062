// The viewer's participant (swarm_viewer.h, docs/dds.md "The GUI as a viewer").
#include "core/dds/swarm_viewer.h"

#include "core/dds/dds_detail.h"

#include <algorithm>
#include <cmath>

namespace derg::dds {

using namespace detail;

struct SwarmViewer::Impl {
  Participant P;
  dds_entity_t st_rd = 0, ex_rd = 0, tg_wr = 0;
  int n = 0, domain = 0;
  double Ts = 0.002, stale_after = kDefaultStaleAfter;
  std::uint64_t run = 0, targets = 0, seq = 0;
  Rejected rj;
  std::vector<ViewedAgent> agents;
  std::vector<Clock::time_point> heard_at;  // when each agent's newest state arrived
};

SwarmViewer::SwarmViewer() : impl_(std::make_unique<Impl>()) {}
SwarmViewer::~SwarmViewer() = default;

Error SwarmViewer::open(const scenario::Scenario& sc, const ViewerOptions& opt) {
  Impl& m = *impl_;
  if (!(opt.stale_after > 0.0 && opt.stale_after <= 3600.0))
    return Error{"stale timeout " + std::to_string(opt.stale_after) + " s is not in (0, 3600]"};
  if (opt.run == kHello) return Error{"run id 2^64 - 1 is reserved"};
  m.n = static_cast<int>(sc.sim.agents.size());
  m.domain = opt.domain;
  m.run = opt.run;
  m.stale_after = opt.stale_after;
  m.Ts = 1.0 / sc.sim.control_rate;
  m.agents.assign(static_cast<std::size_t>(m.n), ViewedAgent{});
  m.heard_at.assign(static_cast<std::size_t>(m.n), Clock::time_point{});
  for (int i = 0; i < m.n; ++i) {
    const sim::AgentSetup& a = sc.sim.agents[static_cast<std::size_t>(i)];
    const Vec3 p = a.landed ? Vec3(a.p0.x(), a.p0.y(), sc.sim.world.room.min.z()) : a.p0;
    sim::AgentRecord& r = m.agents[static_cast<std::size_t>(i)].rec;
    r.p = r.v = r.r = p;
    r.gov.tube_p0 = r.gov.tube_p1 = p;
    r.wall_clearance = 1e9;
  }
  if (Error e = m.P.open(opt.domain, m.n + 1)) return e;
  // Best effort readers: a reliable writer never waits for this participant's acknowledgements,
  // so a viewer that stalls or is killed cannot slow the agents down (docs/dds.md).
  m.st_rd = m.P.reader(m.P.state, false, 1);
  m.ex_rd = m.P.reader(m.P.exchange, false, 1);
  m.tg_wr = m.P.writer(m.P.target, true, 1);
  for (dds_entity_t e : {m.st_rd, m.ex_rd, m.tg_wr})
    if (e < 0) {
      return Error{dds_error("creating the viewer's readers and writer", e)};
    }
  return {};
}

namespace {

// A state's fields as a record; false when a field the viewer draws is not finite or out of range.
bool state_to_record(const derg_wire_AgentState& s, sim::AgentRecord& a) {
  const double* vs[] = {s.p, s.vel, s.v, s.r, s.w};
  for (const double* v : vs)
    if (!finite3(v)) return false;
  for (double q : s.q)
    if (!std::isfinite(q)) return false;
  for (double d : s.dsm)
    if (std::isnan(d)) return false;
  if (!std::isfinite(s.delta) || s.active < -1 || s.active >= governor::kDsmCount) return false;
  const Quat q(s.q[0], s.q[1], s.q[2], s.q[3]);
  if (!(q.norm() > 0.5 && q.norm() < 1.5)) return false;
  a.p = get3(s.p);
  a.vel = get3(s.vel);
  a.q = q.normalized();
  a.w = get3(s.w);
  a.v = get3(s.v);
  a.r = get3(s.r);
  for (int d = 0; d < governor::kDsmCount && d < 7; ++d) a.gov.dsm[static_cast<std::size_t>(d)] = s.dsm[d];
  a.gov.active = s.active;
  a.gov.delta = s.delta;
  a.gov.v = a.v;
  a.gov.r = a.r;
  a.wall_clearance = s.wall_clearance;
  a.violation = s.wall_violations > 0;
  a.landed = s.landed;
  a.saturated = s.saturated;
  a.motors_off = s.motors_off;
  a.stalled = s.stalled;
  a.stalled_for = s.stalled_for;
  return true;
}

}  // namespace

int SwarmViewer::poll() {
  Impl& m = *impl_;
  int taken = 0;
  const Clock::time_point now = Clock::now();
  take_all<derg_wire_AgentState>(m.st_rd, [&](const derg_wire_AgentState& s) {
    if (m.run != 0 && s.run != m.run) return void(++m.rj.other_run);
    if (s.sender < 0 || s.sender >= m.n) return void(++m.rj.unknown_sender);
    if (s.step == kHello) return;  // ready, before the start: nothing to show yet
    ViewedAgent& v = m.agents[static_cast<std::size_t>(s.sender)];
    if (v.heard && s.step <= v.step) return void(++m.rj.wrong_step);
    sim::AgentRecord rec = v.rec;
    if (!state_to_record(s, rec)) return void(++m.rj.malformed);
    if (m.run == 0) m.run = s.run;  // the first valid state chooses the run followed
    v.rec = rec;
    v.heard = true;
    v.step = s.step;
    v.rejected = s.rejected;
    ++v.states;
    m.heard_at[static_cast<std::size_t>(s.sender)] = now;
    ++taken;
  });
  take_all<derg_wire_Exchange>(m.ex_rd, [&](const derg_wire_Exchange& s) {
    if (m.run == 0) return;  // no run chosen yet: nothing to compare the run id with
    if (std::uint64_t* why = refuse_exchange(s, m.run, m.n, m.rj)) return void(++*why);
    if (s.step == kHello) return;
    ViewedAgent& v = m.agents[static_cast<std::size_t>(s.sender)];
    v.have_exchange = true;
    v.rec.gov.tube_p0 = get3(s.p0);
    v.rec.gov.tube_p1 = get3(s.p1);
    v.rec.gov.tube_radius = s.radius;
  });
  for (int i = 0; i < m.n; ++i) {
    ViewedAgent& v = m.agents[static_cast<std::size_t>(i)];
    if (!v.heard) continue;
    v.age = std::chrono::duration<double>(now - m.heard_at[static_cast<std::size_t>(i)]).count();
    v.lost = v.age > m.stale_after;
  }
  return taken;
}

int SwarmViewer::wait(double timeout) {
  impl_->P.wait(static_cast<dds_duration_t>(std::max(0.0, timeout) * 1e9));
  return poll();
}

int SwarmViewer::num_agents() const { return impl_->n; }
const ViewedAgent& SwarmViewer::agent(int i) const { return impl_->agents.at(static_cast<std::size_t>(i)); }
int SwarmViewer::fresh() const {
  return static_cast<int>(std::count_if(impl_->agents.begin(), impl_->agents.end(),
                                        [](const ViewedAgent& a) { return a.heard && !a.lost; }));
}
std::vector<int> SwarmViewer::lost() const {
  std::vector<int> out;
  for (int i = 0; i < impl_->n; ++i)
    if (impl_->agents[static_cast<std::size_t>(i)].lost) out.push_back(i);
  return out;
}
std::uint64_t SwarmViewer::run() const { return impl_->run; }
int SwarmViewer::domain() const { return impl_->domain; }
double SwarmViewer::stale_after() const { return impl_->stale_after; }
const Rejected& SwarmViewer::rejected() const { return impl_->rj; }
std::uint64_t SwarmViewer::targets_sent() const { return impl_->targets; }

Error SwarmViewer::set_target(int agent, const Vec3& r) {
  Impl& m = *impl_;
  if (agent < 0 || agent >= m.n)
    return Error{"target for agent " + std::to_string(agent) + ": the swarm has " + std::to_string(m.n) + " agents"};
  if (!r.allFinite()) return Error{"target for agent " + std::to_string(agent) + " is not finite"};
  if (r.cwiseAbs().maxCoeff() > kMaxTargetCoordinate)
    return Error{"target for agent " + std::to_string(agent) + " is farther than 1000 m from the origin"};
  if (m.run == 0) return Error{"no swarm heard yet in domain " + std::to_string(m.domain) + ": target not sent"};
  derg_wire_Target t{};
  t.agent = agent;
  t.run = m.run;
  t.seq = ++m.seq;
  t.x = r.x();
  t.y = r.y();
  t.z = r.z();
  t.sent_ns = now_ns();
  if (const dds_return_t rc = dds_write(m.tg_wr, &t); rc < 0) return Error{dds_error("publishing the target", rc)};
  ++m.targets;
  return {};
}

sim::StepRecord SwarmViewer::record() const {
  const Impl& m = *impl_;
  sim::StepRecord rec;
  std::uint64_t newest = 0;
  for (const ViewedAgent& a : m.agents) {
    rec.agents.push_back(a.rec);
    if (a.heard) newest = std::max(newest, a.step + 1);
  }
  rec.step = newest;
  rec.t = static_cast<double>(newest) * m.Ts;
  for (std::size_t i = 0; i < rec.agents.size(); ++i) {
    rec.min_clearance = std::min(rec.min_clearance, rec.agents[i].wall_clearance);
    for (std::size_t j = i + 1; j < rec.agents.size(); ++j) {
      const double d = (rec.agents[i].p - rec.agents[j].p).norm();
      rec.min_separation = std::min(rec.min_separation, d);
      if (d < rec.agents[i].nearest) {
        rec.agents[i].nearest = d;
        rec.agents[i].nearest_id = static_cast<int>(j);
      }
      if (d < rec.agents[j].nearest) {
        rec.agents[j].nearest = d;
        rec.agents[j].nearest_id = static_cast<int>(i);
      }
    }
  }
  return rec;
}

}  // namespace derg::dds
