// Cyclone DDS transport of the swarm (docs/dds.md): domain and QoS set-up, the agent process's
// loop and the coordinator's lock-step.
#include "core/dds/dds_transport.h"

#include "core/dds/dds_detail.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace derg::dds {

using namespace detail;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
// A duration for a message, s, in the shortest form ("0.5", "20").
std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}

// Free-running: the agents' states to the coordinator are reliable with this much history (it
// logs every step), the exchange best effort with keep last 1.
constexpr int32_t kStateDepth = 1024;  // 2 s at 500 Hz: a coordinator starved that long loses none
// Free-running: the coordinator's heartbeat period (agents give up after idle_timeout without it).
constexpr double kHeartbeat = 0.1;
// Free-running: how long after its wall-clock end the coordinator waits for a step's states, s.
constexpr double kGrace = 1.0;

}  // namespace

LoopbackParticipant::~LoopbackParticipant() {
  if (pp > 0) dds_delete(pp);
  if (own_domain && domain > 0) dds_delete(domain);
}

Error LoopbackParticipant::open(int domain_id, int participants) {
  if (domain_id < 0 || domain_id > kMaxDomain)
    return Error{"domain " + std::to_string(domain_id) + " is not in [0, " + std::to_string(kMaxDomain) + "]"};
  const std::string xml = loopback_config(participants);
  domain = dds_create_domain(static_cast<dds_domainid_t>(domain_id), xml.c_str());
  own_domain = domain > 0;
  if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) return Error{dds_error("dds_create_domain", domain)};
  pp = dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
  if (pp < 0) return Error{dds_error("dds_create_participant", pp)};
  return {};
}

namespace {

Broadcast to_broadcast(const derg_wire_Exchange& s) {
  Broadcast b;
  governor::Message& m = b.gov.last_msg;
  m.sender = s.sender;
  m.stamp = s.stamp;
  m.v = get3(s.v);
  m.p = get3(s.p);
  m.p0 = get3(s.p0);
  m.p1 = get3(s.p1);
  m.radius = s.radius;
  b.gov.v = get3(s.gov_v);
  b.gov.started = true;
  b.true_p = get3(s.true_p);
  b.true_v = get3(s.true_v);
  return b;
}

derg_wire_Exchange to_wire(const Broadcast& b, int id, std::uint64_t run, std::uint64_t step) {
  derg_wire_Exchange s{};
  const governor::Message& m = b.gov.last_msg;
  s.sender = id;
  s.run = run;
  s.step = step;
  s.stamp = m.stamp;
  put3(s.v, m.v);
  put3(s.p, m.p);
  put3(s.p0, m.p0);
  put3(s.p1, m.p1);
  s.radius = m.radius;
  put3(s.gov_v, b.gov.v);
  put3(s.true_p, b.true_p);
  put3(s.true_v, b.true_v);
  s.sent_ns = now_ns();
  return s;
}

std::string rejected_json(const Rejected& r) {
  return "{\"other_run\": " + std::to_string(r.other_run) +
         ", \"unknown_sender\": " + std::to_string(r.unknown_sender) +
         ", \"malformed\": " + std::to_string(r.malformed) + ", \"wrong_step\": " + std::to_string(r.wrong_step) + "}";
}

}  // namespace

std::string loopback_config(int participants) {
  // Unicast discovery probes the ports of participant indices 0..MaxAutoParticipantIndex on
  // each peer: room for every process of the swarm and a few more (tests, viewers).
  const int max_index = std::max(9, participants + 4);
  return "<CycloneDDS><Domain id=\"any\">"
         "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
         std::to_string(max_index) +
         "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>";
}

// ---------------------------------------------------------------------------------------------
// The agent process.

Error run_agent(const scenario::Scenario& sc, int id, const AgentOptions& opt) {
  std::unique_ptr<AgentCore> core;
  try {
    core = std::make_unique<AgentCore>(sc.sim, id);
  } catch (const std::exception& ex) {
    return Error{std::string("cannot start the agent: ") + ex.what()};
  }
  const int n = core->num_agents();
  Participant P;
  if (Error e_ = P.open(opt.domain, n + 1)) return e_;
  const bool fr = opt.free_running;
  const dds_entity_t ex_wr = fr ? P.writer(P.exchange, false, 1) : P.writer(P.exchange);
  const dds_entity_t st_wr = fr ? P.writer(P.state, true, kStateDepth) : P.writer(P.state);
  const dds_entity_t ex_rd = fr ? P.reader(P.exchange, false, 1) : P.reader(P.exchange);
  const dds_entity_t tk_rd = P.reader(P.tick);
  // Free-running: targets from outside the script (a viewer, docs/dds.md "The GUI as a viewer"),
  // reliable, the newest per agent. Lock-step runs play only the coordinator's commands.
  const dds_entity_t tg_rd = fr ? P.reader(P.target, true, 1) : 0;
  for (dds_entity_t e : {ex_wr, st_wr, ex_rd, tk_rd, tg_rd})
    if (e < 0) {
      return Error{dds_error("creating readers and writers", e)};
    }
  Rejected rj;
  auto refuse = [&](std::uint64_t* reason, const char* what) {
    ++*reason;
    if (opt.verbose) std::fprintf(stderr, "derg agent %d: rejected a %s sample\n", id, what);
  };
  // Broadcasts received for the step being run (core->step_count()), by sender.
  std::vector<Broadcast> all(static_cast<std::size_t>(n));
  std::vector<char> got(static_cast<std::size_t>(n), 0), heard(static_cast<std::size_t>(n), 0);
  std::vector<std::uint64_t> latency;
  heard[static_cast<std::size_t>(id)] = 1;
  auto drain_exchange = [&]() {
    take_all<derg_wire_Exchange>(ex_rd, [&](const derg_wire_Exchange& s) {
      if (std::uint64_t* why = refuse_exchange(s, opt.run, n, rj)) return refuse(why, "exchange");
      if (s.sender == id) return;
      const auto j = static_cast<std::size_t>(s.sender);
      if (s.step == kHello) {
        heard[j] = 1;
        return;
      }
      if (fr) {
        // Free-running: the newest message heard from each neighbour, whatever its step.
        if (got[j] && all[j].gov.last_msg.stamp > s.stamp) return;
      } else if (s.step != core->step_count()) {
        return refuse(&rj.wrong_step, "exchange");
      }
      all[j] = to_broadcast(s);
      got[j] = 1;
      const std::uint64_t t = now_ns();
      latency.push_back(t > s.sent_ns ? t - s.sent_ns : 0);
    });
  };
  // Ticks: the next one for this agent's step, if it came.
  bool have_tick = false, coordinator = false, done = false;
  std::uint64_t start_ns = 0;
  std::vector<scenario::TargetCommand> cmds;
  auto t_tick = Clock::now();
  auto drain_ticks = [&]() {
    take_all<derg_wire_Tick>(tk_rd, [&](const derg_wire_Tick& s) {
      if (s.run != opt.run) return refuse(&rj.other_run, "tick");
      t_tick = Clock::now();
      coordinator = true;
      if (s.done) {
        done = true;
        return;
      }
      if (s.hello) return;
      if (fr) {
        if (start_ns == 0) start_ns = s.start_ns;
      } else {
        if (s.step != core->step_count() || have_tick) return refuse(&rj.wrong_step, "tick");
        cmds.clear();
      }
      for (std::uint32_t c = 0; c < s.commands._length; ++c) {
        const derg_wire_Command& w = s.commands._buffer[c];
        if (w.agent != id) continue;
        scenario::TargetCommand tc;
        tc.kind = static_cast<scenario::CommandKind>(std::clamp(w.kind, 0, 5));
        tc.agent = w.agent;
        tc.r = Vec3(w.x, w.y, w.z);
        tc.t = core->time();
        cmds.push_back(tc);
      }
      have_tick = true;
    });
  };
  // Targets on derg_target (free-running): this agent's are applied at its next step, as the
  // coordinator's commands are.
  auto drain_targets = [&]() {
    if (tg_rd == 0) return;
    take_all<derg_wire_Target>(tg_rd, [&](const derg_wire_Target& s) {
      if (std::uint64_t* why = refuse_target(s, opt.run, n, rj)) return refuse(why, "target");
      if (s.agent != id) return;
      scenario::TargetCommand tc;
      tc.kind = scenario::CommandKind::Target;
      tc.agent = id;
      tc.r = Vec3(s.x, s.y, s.z);
      tc.t = core->time();
      cmds.push_back(tc);
    });
  };

  // Start: hello on the exchange topic until every other agent and the coordinator are heard,
  // then ready on the state topic until the first tick (docs/dds.md "Start").
  auto t_hello = Clock::now() - std::chrono::seconds(1);
  while (!have_tick && !done) {
    if (seconds_since(t_hello) >= 0.02) {
      t_hello = Clock::now();
      const derg_wire_Exchange h = to_wire(Broadcast{}, id, opt.run, kHello);
      dds_write(ex_wr, &h);
      if (coordinator && std::all_of(heard.begin(), heard.end(), [](char c) { return c != 0; })) {
        derg_wire_AgentState r{};
        r.sender = id;
        r.run = opt.run;
        r.step = kHello;
        dds_write(st_wr, &r);
      }
    }
    P.wait(kPoll);
    drain_exchange();
    drain_ticks();
    if (seconds_since(t_tick) > opt.idle_timeout) {
      return Error{"no coordinator heard for " + seconds_text(opt.idle_timeout) + " s (domain " +
                   std::to_string(opt.domain) + ", run " + std::to_string(opt.run) + ")"};
    }
  }

  std::vector<double> subs;
  auto publish_state = [&](std::uint64_t k) {
    const sim::AgentRecord& a = core->record();
    derg_wire_AgentState st{};
    st.sender = id;
    st.run = opt.run;
    st.step = k;
    put3(st.p, a.p);
    put3(st.vel, a.vel);
    st.q[0] = a.q.w();
    st.q[1] = a.q.x();
    st.q[2] = a.q.y();
    st.q[3] = a.q.z();
    put3(st.w, a.w);
    put3(st.v, a.v);
    put3(st.r, a.r);
    for (int m = 0; m < 4; ++m) {
      st.f[m] = a.f[m];
      st.f_cmd[m] = a.f_cmd[m];
    }
    st.thrust_cmd = a.thrust_cmd;
    for (int m = 0; m < governor::kDsmCount && m < 7; ++m) st.dsm[m] = a.gov.dsm[static_cast<std::size_t>(m)];
    st.active = a.gov.active;
    st.delta = a.gov.delta;
    st.wall_clearance = a.wall_clearance;
    st.wall_violations = static_cast<std::uint32_t>(core->wall_violations());
    st.landed = a.landed;
    st.saturated = a.saturated;
    st.motors_off = a.motors_off;
    st.stalled = a.stalled;
    st.stalled_for = a.stalled_for;
    st.torque_share = a.torque_share;
    st.axis_angle = a.axis_angle;
    st.torque_reserve_exceeded = a.torque_reserve_exceeded;
    st.thrust_axis_exceeded = a.thrust_axis_exceeded;
    st.gov_seconds = a.gov_seconds;
    subs.clear();
    for (const Vec3& p : core->substeps()) subs.insert(subs.end(), {p.x(), p.y(), p.z()});
    st.substeps._length = st.substeps._maximum = static_cast<std::uint32_t>(subs.size());
    st.substeps._buffer = subs.data();
    st.substeps._release = false;
    st.latency_ns._length = st.latency_ns._maximum = static_cast<std::uint32_t>(latency.size());
    st.latency_ns._buffer = latency.data();
    st.latency_ns._release = false;
    st.rejected = rj.total();
    dds_write(st_wr, &st);
    latency.clear();  // from here on: the next step's samples (some may come before its tick)
  };

  if (fr) {
    // Free-running (docs/dds.md): step k starts at start_ns + k·Ts on the steady clock, which
    // every process on this machine shares; the inbox is the newest message heard from each
    // neighbour, aged by its stamp.
    const double Ts = 1.0 / sc.sim.control_rate;
    std::vector<governor::Message> inbox;
    while (!done) {
      const std::uint64_t k = core->step_count();
      const std::uint64_t wake = start_ns + static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * Ts * 1e9));
      for (std::uint64_t t = now_ns(); t + 50000 < wake; t = now_ns()) {
        P.wait(static_cast<dds_duration_t>(wake - t - 50000));
        drain_ticks();
        drain_targets();
        drain_exchange();
      }
      while (now_ns() < wake) {}
      drain_ticks();
      drain_targets();
      drain_exchange();
      if (done) break;
      if (opt.crash_at_step >= 0 && k == static_cast<std::uint64_t>(opt.crash_at_step)) std::_Exit(70);
      if (seconds_since(t_tick) > opt.idle_timeout) {
        return Error{"the coordinator went silent at step " + std::to_string(k) + " for " +
                     seconds_text(opt.idle_timeout) + " s"};
      }
      for (const scenario::TargetCommand& c : cmds) {
        const Error e = core->apply(c);
        if (e && opt.verbose) std::fprintf(stderr, "derg agent %d: %s\n", id, e.message.c_str());
      }
      cmds.clear();
      inbox.clear();
      for (int j = 0; j < n; ++j)
        if (j != id && got[static_cast<std::size_t>(j)]) inbox.push_back(all[static_cast<std::size_t>(j)].gov.last_msg);
      core->set_inbox(inbox);
      const Broadcast mine = core->governor_phase();
      const derg_wire_Exchange s = to_wire(mine, id, opt.run, k);
      dds_write(ex_wr, &s);
      core->physics_phase();
      publish_state(k);
    }
    return {};
  }

  while (!done) {
    while (!have_tick && !done) {
      P.wait(kPoll);
      drain_exchange();
      drain_ticks();
      if (seconds_since(t_tick) > opt.idle_timeout) {
        return Error{"the coordinator went silent at step " + std::to_string(core->step_count()) + " for " +
                     seconds_text(opt.idle_timeout) + " s"};
      }
    }
    if (done) break;
    have_tick = false;
    const std::uint64_t k = core->step_count();
    if (opt.crash_at_step >= 0 && k == static_cast<std::uint64_t>(opt.crash_at_step)) std::_Exit(70);
    for (const scenario::TargetCommand& c : cmds) {
      const Error e = core->apply(c);
      if (e && opt.verbose) std::fprintf(stderr, "derg agent %d: %s\n", id, e.message.c_str());
    }
    const Broadcast mine = core->governor_phase();
    if (core->governed()) {
      const derg_wire_Exchange s = to_wire(mine, id, opt.run, k);
      dds_write(ex_wr, &s);
      got[static_cast<std::size_t>(id)] = 1;
      all[static_cast<std::size_t>(id)] = mine;
      drain_exchange();
      while (!std::all_of(got.begin(), got.end(), [](char c) { return c != 0; })) {
        P.wait(kPoll);
        drain_exchange();
        drain_ticks();
        if (done) break;
        if (seconds_since(t_tick) > opt.idle_timeout) {
          return Error{"step " + std::to_string(k) + ": not every agent's broadcast arrived within " +
                       seconds_text(opt.idle_timeout) + " s"};
        }
      }
      if (done) break;
      core->exchange(all);
      std::fill(got.begin(), got.end(), 0);
    }
    core->physics_phase();
    publish_state(k);
  }
  if (opt.verbose && rj.total() > 0)
    std::fprintf(stderr, "derg agent %d: rejected %s\n", id, rejected_json(rj).c_str());
  return {};
}

// ---------------------------------------------------------------------------------------------
// The coordinator.

struct DdsCoordinator::Impl {
  Participant P;
  dds_entity_t tk_wr = 0, st_rd = 0;
  int n = 0, domain = 0;
  std::uint64_t run = 0;
  Rejected rj;
  std::vector<std::uint64_t> agent_rejected;  // latest count each agent reported
  std::vector<std::uint64_t> latency_ns;      // exchange latencies the agents measured
  std::vector<double> round_trip;             // tick to the last agent's state, s
  std::vector<derg_wire_Command> cmd_buf;
  // Free-running.
  bool free = false;
  double Ts = 0.002;
  std::uint64_t start_ns = 0;
  Clock::time_point last_beat;
  struct Pending {
    std::vector<AgentPart> parts;
    std::vector<char> got;
    int have = 0;
  };
  std::map<std::uint64_t, Pending> pending;  // states of steps not yet complete, by step
  std::vector<AgentPart> last;               // each agent's newest state (fills a missing one)
  std::vector<std::uint64_t> missing;        // steps an agent's state was missing at its deadline
  std::uint64_t late = 0;                    // states that came after their step was closed
  std::vector<std::string> lost;             // agents whose process ended during the run
  bool write_tick(std::uint64_t step, bool hello, bool done) {
    derg_wire_Tick t{};
    t.run = run;
    t.step = step;
    t.hello = hello;
    t.done = done;
    t.start_ns = start_ns;
    t.commands._length = t.commands._maximum = static_cast<std::uint32_t>(cmd_buf.size());
    t.commands._buffer = cmd_buf.data();
    t.commands._release = false;
    return dds_write(tk_wr, &t) >= 0;
  }
};

DdsCoordinator::DdsCoordinator() : impl_(std::make_unique<Impl>()) {}
DdsCoordinator::~DdsCoordinator() = default;

Error DdsCoordinator::open(int domain, std::uint64_t run, int agents, bool free_running, double control_rate) {
  Impl& m = *impl_;
  m.n = agents;
  m.run = run;
  m.domain = domain;
  m.free = free_running;
  m.Ts = 1.0 / control_rate;
  m.agent_rejected.assign(static_cast<std::size_t>(agents), 0);
  m.last.assign(static_cast<std::size_t>(agents), AgentPart{});
  m.missing.assign(static_cast<std::size_t>(agents), 0);
  if (Error e_ = m.P.open(domain, agents + 1)) return e_;
  m.tk_wr = m.P.writer(m.P.tick);
  m.st_rd = free_running ? m.P.reader(m.P.state, true, kStateDepth) : m.P.reader(m.P.state);
  if (m.tk_wr < 0 || m.st_rd < 0) {
    return Error{dds_error("creating the coordinator's reader and writer", m.tk_wr < 0 ? m.tk_wr : m.st_rd)};
  }
  return {};
}

Error DdsCoordinator::wait_ready(double timeout) {
  Impl& m = *impl_;
  std::vector<char> ready(static_cast<std::size_t>(m.n), 0);
  const auto t0 = Clock::now();
  auto t_hello = t0 - std::chrono::seconds(1);
  m.cmd_buf.clear();
  while (!std::all_of(ready.begin(), ready.end(), [](char c) { return c != 0; })) {
    if (seconds_since(t_hello) >= 0.02) {
      t_hello = Clock::now();
      m.write_tick(kHello, true, false);
    }
    m.P.wait(kPoll);
    take_all<derg_wire_AgentState>(m.st_rd, [&](const derg_wire_AgentState& s) {
      if (s.run != m.run) return void(++m.rj.other_run);
      if (s.sender < 0 || s.sender >= m.n) return void(++m.rj.unknown_sender);
      if (s.step == kHello) ready[static_cast<std::size_t>(s.sender)] = 1;
    });
    if (watchdog)
      if (std::string e = watchdog(); !e.empty()) {
        return Error{e};
      }
    if (seconds_since(t0) > timeout) {
      std::string missing;
      for (int i = 0; i < m.n; ++i)
        if (!ready[static_cast<std::size_t>(i)]) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
      return Error{"agents not ready after " + seconds_text(timeout) + " s: " + missing};
    }
  }
  return {};
}

namespace {

// An agent's state sample as its part of the step; false when a field is not finite or the
// substeps are missing.
bool to_part(const derg_wire_AgentState& s, AgentPart& pt) {
  sim::AgentRecord& a = pt.rec;
  a = sim::AgentRecord{};
  a.p = get3(s.p);
  a.vel = get3(s.vel);
  a.q = Quat(s.q[0], s.q[1], s.q[2], s.q[3]);
  a.w = get3(s.w);
  a.v = get3(s.v);
  a.r = get3(s.r);
  a.f.setZero();
  a.f_cmd.setZero();
  for (int m = 0; m < 4; ++m) {
    a.f[m] = s.f[m];
    a.f_cmd[m] = s.f_cmd[m];
  }
  a.thrust_cmd = s.thrust_cmd;
  for (int d = 0; d < governor::kDsmCount && d < 7; ++d) a.gov.dsm[static_cast<std::size_t>(d)] = s.dsm[d];
  a.gov.active = s.active;
  a.gov.delta = s.delta;
  a.wall_clearance = s.wall_clearance;
  a.landed = s.landed;
  a.saturated = s.saturated;
  a.motors_off = s.motors_off;
  a.stalled = s.stalled;
  a.stalled_for = s.stalled_for;
  a.torque_share = s.torque_share;
  a.axis_angle = s.axis_angle;
  a.torque_reserve_exceeded = s.torque_reserve_exceeded;
  a.thrust_axis_exceeded = s.thrust_axis_exceeded;
  a.gov_seconds = s.gov_seconds;
  pt.wall_violations = static_cast<int>(s.wall_violations);
  a.violation = pt.wall_violations > 0;
  pt.sub.clear();
  for (std::uint32_t c = 0; c + 2 < s.substeps._length; c += 3)
    pt.sub.emplace_back(s.substeps._buffer[c], s.substeps._buffer[c + 1], s.substeps._buffer[c + 2]);
  if (pt.sub.empty() || !a.p.allFinite() || !a.vel.allFinite() || !a.r.allFinite()) return false;
  for (const Vec3& p : pt.sub)
    if (!p.allFinite()) return false;
  return true;
}

}  // namespace

Error DdsCoordinator::step(std::uint64_t k, std::span<const scenario::TargetCommand> cmds,
                           std::vector<AgentPart>& parts) {
  Impl& m = *impl_;
  m.cmd_buf.clear();
  for (const scenario::TargetCommand& c : cmds)
    m.cmd_buf.push_back(
        derg_wire_Command{static_cast<int32_t>(c.kind), static_cast<int32_t>(c.agent), c.r.x(), c.r.y(), c.r.z()});
  const auto t0 = Clock::now();
  if (m.free && m.start_ns == 0) {
    // The start: step 0 at a time every agent can still meet.
    m.start_ns = now_ns() + 300'000'000ull;
    m.write_tick(0, false, false);
    m.last_beat = Clock::now();
  } else if (!m.free || !m.cmd_buf.empty()) {
    if (!m.write_tick(k, false, false)) {
      return Error{"cannot publish the tick"};
    }
  }
  parts.resize(static_cast<std::size_t>(m.n));
  // Lock-step: wait for every agent's state of step k. Free-running: until step k's deadline
  // (its wall-clock end plus a grace time), then the newest state of a missing agent stands in.
  const std::uint64_t deadline =
      m.start_ns + static_cast<std::uint64_t>(std::llround((static_cast<double>(k + 1) * m.Ts + kGrace) * 1e9));
  Impl::Pending& here = m.pending[k];
  if (here.got.empty()) {
    here.got.assign(static_cast<std::size_t>(m.n), 0);
    here.parts.resize(static_cast<std::size_t>(m.n));
  }
  while (m.pending[k].have < m.n) {
    take_all<derg_wire_AgentState>(m.st_rd, [&](const derg_wire_AgentState& s) {
      if (s.run != m.run) return void(++m.rj.other_run);
      if (s.sender < 0 || s.sender >= m.n) return void(++m.rj.unknown_sender);
      if (s.step == kHello) return;
      const auto i = static_cast<std::size_t>(s.sender);
      if (s.step < k || (!m.free && s.step != k)) return void(m.free ? ++m.late : ++m.rj.wrong_step);
      Impl::Pending& pd = m.pending[s.step];
      if (pd.got.empty()) {
        pd.got.assign(static_cast<std::size_t>(m.n), 0);
        pd.parts.resize(static_cast<std::size_t>(m.n));
      }
      if (pd.got[i]) return void(++m.rj.wrong_step);
      if (!to_part(s, pd.parts[i])) return void(++m.rj.malformed);
      for (std::uint32_t c = 0; c < s.latency_ns._length; ++c) m.latency_ns.push_back(s.latency_ns._buffer[c]);
      m.agent_rejected[i] = s.rejected;
      pd.got[i] = 1;
      ++pd.have;
    });
    if (m.pending[k].have >= m.n) break;
    if (m.free && seconds_since(m.last_beat) >= kHeartbeat) {
      m.cmd_buf.clear();
      m.write_tick(kHello, true, false);
      m.last_beat = Clock::now();
    }
    if (watchdog)
      if (std::string e = watchdog(); !e.empty()) {
        if (!m.free) {
          return Error{e};
        }
        m.lost.push_back(e);  // free-running: the others go on and treat it as stale
      }
    if (m.free && now_ns() > deadline) break;
    if (!m.free && seconds_since(t0) > step_timeout) {
      std::string missing;
      for (int i = 0; i < m.n; ++i)
        if (!m.pending[k].got[static_cast<std::size_t>(i)])
          missing += (missing.empty() ? "" : ", ") + std::to_string(i);
      return Error{"no state from agents " + missing + " within " + seconds_text(step_timeout) + " s"};
    }
    m.P.wait(m.free ? DDS_MSECS(2) : kPoll);
  }
  Impl::Pending& pd = m.pending[k];
  for (int i = 0; i < m.n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (pd.got[u]) {
      m.last[u] = pd.parts[u];
    } else {
      ++m.missing[u];
      if (m.last[u].sub.empty()) m.last[u].sub.assign(2, m.last[u].rec.p);
      m.last[u].wall_violations = 0;
    }
    parts[u] = m.last[u];
  }
  m.pending.erase(m.pending.begin(), m.pending.upper_bound(k));
  m.round_trip.push_back(seconds_since(t0));
  return {};
}

void DdsCoordinator::initial_positions(const std::vector<Vec3>& p) {
  for (std::size_t i = 0; i < p.size() && i < impl_->last.size(); ++i) {
    impl_->last[i].rec.p = p[i];
    impl_->last[i].rec.wall_clearance = 1e9;
    impl_->last[i].sub.assign(2, p[i]);
  }
}

void DdsCoordinator::finish() {
  Impl& m = *impl_;
  m.cmd_buf.clear();
  m.write_tick(kHello, false, true);
  dds_wait_for_acks(m.tk_wr, DDS_SECS(1));  // a killed agent never acknowledges: bounded
}

namespace {
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(v.size() - 1), std::ceil(q * static_cast<double>(v.size())) - 1.0));
  return v[std::max<std::size_t>(0, i)];
}
std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}
std::string pct_json(const std::vector<double>& v_s) {
  return "{\"samples\": " + std::to_string(v_s.size()) + ", \"p50_us\": " + num(percentile(v_s, 0.5) * 1e6) +
         ", \"p95_us\": " + num(percentile(v_s, 0.95) * 1e6) + ", \"p99_us\": " + num(percentile(v_s, 0.99) * 1e6) +
         ", \"max_us\": " + num(percentile(v_s, 1.0) * 1e6) + "}";
}
}  // namespace

double DdsCoordinator::exchange_latency(double q) const {
  std::vector<double> v(impl_->latency_ns.begin(), impl_->latency_ns.end());
  for (double& x : v) x *= 1e-9;
  return percentile(std::move(v), q);
}

std::uint64_t DdsCoordinator::rejected_total() const {
  std::uint64_t t = impl_->rj.total();
  for (std::uint64_t r : impl_->agent_rejected) t += r;
  return t;
}

std::string DdsCoordinator::summary_json() const {
  const Impl& m = *impl_;
  std::vector<double> lat(m.latency_ns.begin(), m.latency_ns.end());
  for (double& x : lat) x *= 1e-9;
  std::uint64_t agents_rejected = 0;
  for (std::uint64_t r : m.agent_rejected) agents_rejected += r;
  std::string missing = "[";
  for (std::size_t i = 0; i < m.missing.size(); ++i) missing += (i ? ", " : "") + std::to_string(m.missing[i]);
  missing += "]";
  std::string lost = "[";
  for (std::size_t i = 0; i < m.lost.size(); ++i) lost += (i ? ", \"" : "\"") + m.lost[i] + "\"";
  lost += "]";
  return "\"dds\": {\"transport\": \"cyclonedds\", \"mode\": \"" + std::string(m.free ? "free_running" : "lockstep") +
         "\", \"domain\": " + std::to_string(m.domain) + ", \"missing_states\": " + missing +
         ", \"late_states\": " + std::to_string(m.late) + ", \"lost_agents\": " + lost +
         ", \"processes\": " + std::to_string(m.n + 1) +
         // Samples the agents received of those their neighbours sent (lock-step: all; free-running,
         // keep last 1: a sample replaced by a newer one before it was read is lost).
         ", \"exchange_delivered_fraction\": " +
         num(m.round_trip.empty() || m.n < 2 ? std::nan("")
                                             : static_cast<double>(m.latency_ns.size()) /
                                                   (static_cast<double>(m.round_trip.size()) * m.n * (m.n - 1))) +
         ", \"exchange_latency\": " + pct_json(lat) + ", \"step_round_trip\": " + pct_json(m.round_trip) +
         ", \"rejected_by_agents\": " + std::to_string(agents_rejected) +
         ", \"rejected_by_coordinator\": " + rejected_json(m.rj) + "}";
}

// ---------------------------------------------------------------------------------------------

struct ExchangeInjector::Impl {
  Participant P;
  dds_entity_t wr = 0, tg_wr = 0;
};

ExchangeInjector::ExchangeInjector() : impl_(std::make_unique<Impl>()) {}
ExchangeInjector::~ExchangeInjector() = default;

Error ExchangeInjector::open(int domain, int participants) {
  if (Error e_ = impl_->P.open(domain, participants)) return e_;
  impl_->wr = impl_->P.writer(impl_->P.exchange);
  if (impl_->wr < 0) {
    return Error{dds_error("dds_create_writer", impl_->wr)};
  }
  return {};
}

bool ExchangeInjector::send_target(Fault fault, std::uint64_t run, int agent, const Vec3& r) {
  if (impl_->tg_wr == 0) impl_->tg_wr = impl_->P.writer(impl_->P.target, true, 1);
  if (impl_->tg_wr < 0) return false;
  derg_wire_Target t{};
  t.agent = agent;
  t.run = run;
  t.seq = 1;
  t.x = r.x();
  t.y = fault == Fault::NotFinite ? std::nan("") : r.y();
  t.z = r.z();
  t.sent_ns = now_ns();
  return dds_write(impl_->tg_wr, &t) >= 0;
}

bool ExchangeInjector::send(Fault fault, std::uint64_t run, int sender, std::uint64_t step) {
  Broadcast b;
  b.gov.last_msg.stamp = 0.0;
  derg_wire_Exchange s = to_wire(b, sender, run, step);
  if (fault == Fault::NotFinite) s.v[1] = std::nan("");
  return dds_write(impl_->wr, &s) >= 0;
}

}  // namespace derg::dds
