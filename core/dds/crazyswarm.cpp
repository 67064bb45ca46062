// Crazyswarm2's ROS 2 interface over Cyclone DDS (docs/dds.md "Crazyswarm2"), and the bridge.
#include "core/dds/crazyswarm.h"

#include "core/dds/dds_detail.h"
#include "core/dds/dds_transport.h"
#include "core/governor/governor.h"
#include "core/scenario/inputs.h"
#include "ros2_wire.h"

#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

namespace derg::dds {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
// A duration for a message, s, in the shortest form ("0.5", "20").
std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}

// One participant in a loopback-only domain (dds_transport.h, loopback_config).
struct Node : LoopbackParticipant {
  // ROS 2's sensor-data QoS (poses: best effort, keep last 1) or its default (reliable, keep last 1
  // here: only the newest setpoint matters).
  dds_entity_t endpoint(bool writer, const dds_topic_descriptor_t* desc, const std::string& topic, bool reliable) {
    const dds_entity_t t = dds_create_topic(pp, desc, topic.c_str(), nullptr, nullptr);
    if (t < 0) return t;
    dds_qos_t* q = dds_create_qos();
    if (reliable) dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    else dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    const dds_entity_t e = writer ? dds_create_writer(pp, t, q, nullptr) : dds_create_reader(pp, t, q, nullptr);
    dds_delete_qos(q);
    return e;
  }
};

std_msgs_msg_dds__Header_ header(double t, char* frame) {
  std_msgs_msg_dds__Header_ h{};
  const double s = std::floor(std::max(0.0, t));
  h.stamp.sec = static_cast<int32_t>(s);
  h.stamp.nanosec = static_cast<uint32_t>(std::min(999999999.0, std::round((t - s) * 1e9)));
  h.frame_id = frame;
  return h;
}
double stamp_of(const std_msgs_msg_dds__Header_& h) { return h.stamp.sec + 1e-9 * h.stamp.nanosec; }

char kWorld[] = "world";

}  // namespace

std::string ros2_topic(const std::string& name) { return "rt/" + (name.rfind('/', 0) == 0 ? name.substr(1) : name); }
std::string poses_type_name() { return motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc.m_typename; }
std::string position_type_name() { return crazyflie_interfaces_msg_dds__Position__desc.m_typename; }

// ---------------------------------------------------------------------------------------------

struct CrazyswarmClient::Impl {
  Node node;
  dds_entity_t poses = 0;
  std::vector<dds_entity_t> cmd;
};

CrazyswarmClient::CrazyswarmClient() : impl_(std::make_unique<Impl>()) {}
CrazyswarmClient::~CrazyswarmClient() = default;

Error CrazyswarmClient::open(int domain, const std::vector<std::string>& names) {
  Impl& m = *impl_;
  if (Error e_ = m.node.open(domain, 4)) return e_;
  m.poses = m.node.endpoint(false, &motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc,
                            ros2_topic("poses"), false);
  if (m.poses < 0) {
    return Error{std::string("cannot read rt/poses: ") + dds_strretcode(m.poses)};
  }
  for (const std::string& n : names) {
    const dds_entity_t w =
        m.node.endpoint(true, &crazyflie_interfaces_msg_dds__Position__desc, ros2_topic(n + "/cmd_position"), true);
    if (w < 0) {
      return Error{"cannot write " + ros2_topic(n + "/cmd_position") + ": " + dds_strretcode(w)};
    }
    m.cmd.push_back(w);
  }
  return {};
}

bool CrazyswarmClient::take_poses(std::vector<NamedPose>& out, double& stamp) {
  void* buf[1] = {nullptr};
  dds_sample_info_t info[1];
  bool got = false;
  for (;;) {
    const dds_return_t n = dds_take(impl_->poses, buf, info, 1, 1);
    if (n <= 0) break;
    if (info[0].valid_data) {
      const auto& a = *static_cast<const motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_*>(buf[0]);
      out.clear();
      for (std::uint32_t i = 0; i < a.poses._length; ++i) {
        const auto& p = a.poses._buffer[i];
        NamedPose np;
        np.name = p.name ? p.name : "";
        np.p = Vec3(p.pose.position.x, p.pose.position.y, p.pose.position.z);
        np.q = Quat(p.pose.orientation.w, p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z);
        out.push_back(np);
      }
      stamp = stamp_of(a.header);
      got = true;
    }
    dds_return_loan(impl_->poses, buf, n);
    buf[0] = nullptr;
  }
  return got;
}

bool CrazyswarmClient::send_position(int i, const Vec3& p, double yaw, double t) {
  if (i < 0 || i >= static_cast<int>(impl_->cmd.size())) return false;
  crazyflie_interfaces_msg_dds__Position_ s{};
  s.header = header(t, kWorld);
  s.x = static_cast<float>(p.x());
  s.y = static_cast<float>(p.y());
  s.z = static_cast<float>(p.z());
  s.yaw = static_cast<float>(yaw);
  return dds_write(impl_->cmd[static_cast<std::size_t>(i)], &s) >= 0;
}

// ---------------------------------------------------------------------------------------------

struct CrazyswarmServer::Impl {
  Node node;
  dds_entity_t poses = 0;
  std::vector<dds_entity_t> cmd;
  std::vector<std::string> names;
};

CrazyswarmServer::CrazyswarmServer() : impl_(std::make_unique<Impl>()) {}
CrazyswarmServer::~CrazyswarmServer() = default;

Error CrazyswarmServer::open(int domain, const std::vector<std::string>& names) {
  Impl& m = *impl_;
  m.names = names;
  if (Error e_ = m.node.open(domain, 4)) return e_;
  m.poses = m.node.endpoint(true, &motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc,
                            ros2_topic("poses"), false);
  if (m.poses < 0) {
    return Error{std::string("cannot write rt/poses: ") + dds_strretcode(m.poses)};
  }
  for (const std::string& n : names) {
    const dds_entity_t r =
        m.node.endpoint(false, &crazyflie_interfaces_msg_dds__Position__desc, ros2_topic(n + "/cmd_position"), true);
    if (r < 0) {
      return Error{"cannot read " + ros2_topic(n + "/cmd_position") + ": " + dds_strretcode(r)};
    }
    m.cmd.push_back(r);
  }
  return {};
}

bool CrazyswarmServer::publish_poses(const std::vector<NamedPose>& poses, double t) {
  std::vector<motion_capture_tracking_interfaces_msg_dds__NamedPose_> ps(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ps[i].name = const_cast<char*>(poses[i].name.c_str());
    ps[i].pose.position = {poses[i].p.x(), poses[i].p.y(), poses[i].p.z()};
    ps[i].pose.orientation = {poses[i].q.x(), poses[i].q.y(), poses[i].q.z(), poses[i].q.w()};
  }
  motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_ a{};
  a.header = header(t, kWorld);
  a.poses._length = a.poses._maximum = static_cast<std::uint32_t>(ps.size());
  a.poses._buffer = ps.data();
  a.poses._release = false;
  return dds_write(impl_->poses, &a) >= 0;
}

bool CrazyswarmServer::take_position(int i, Vec3& p, double& yaw) {
  if (i < 0 || i >= static_cast<int>(impl_->cmd.size())) return false;
  void* buf[1] = {nullptr};
  dds_sample_info_t info[1];
  bool got = false;
  const dds_entity_t rd = impl_->cmd[static_cast<std::size_t>(i)];
  for (;;) {
    const dds_return_t n = dds_take(rd, buf, info, 1, 1);
    if (n <= 0) break;
    if (info[0].valid_data) {
      const auto& s = *static_cast<const crazyflie_interfaces_msg_dds__Position_*>(buf[0]);
      p = Vec3(s.x, s.y, s.z);
      yaw = s.yaw;
      got = p.allFinite();
    }
    dds_return_loan(rd, buf, n);
    buf[0] = nullptr;
  }
  return got;
}

// ---------------------------------------------------------------------------------------------

Error run_crazyswarm_bridge(const scenario::Scenario& sc, const BridgeOptions& opt, BridgeReport& report) {
  report = BridgeReport{};
  const sim::SimConfig& cfg = sc.sim;
  const int n = static_cast<int>(cfg.agents.size());
  const double Ts = 1.0 / cfg.control_rate;
  std::vector<std::string> names;
  for (const sim::AgentSetup& a : cfg.agents) names.push_back(a.name);
  Error merr;
  governor::ModelPtr model =
      governor::make_model(cfg.governor, cfg.world, cfg.agents.front().params, cfg.gains, cfg.agent_radius, merr, Ts);
  if (!model) {
    return Error{"governor: " + merr.str()};
  }
  CrazyswarmClient link;
  if (Error e_ = link.open(opt.domain, names)) return e_;

  // Poses of every robot before the start.
  std::vector<model::QuadState> x(static_cast<std::size_t>(n));
  std::vector<double> x_stamp(static_cast<std::size_t>(n), -1.0);
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  std::vector<NamedPose> poses;
  auto t_pose = Clock::now();
  auto read_poses = [&]() {
    double stamp = 0.0;
    if (!link.take_poses(poses, stamp)) return false;
    ++report.pose_updates;
    t_pose = Clock::now();
    for (const NamedPose& np : poses) {
      const auto it = std::find(names.begin(), names.end(), np.name);
      if (it == names.end() || !np.p.allFinite()) continue;
      const auto i = static_cast<std::size_t>(it - names.begin());
      // Velocity from successive poses (their header stamps); attitude as measured.
      if (seen[i] && stamp > x_stamp[i]) x[i].v = (np.p - x[i].p) / (stamp - x_stamp[i]);
      x[i].p = np.p;
      x[i].q = np.q.normalized();
      x_stamp[i] = stamp;
      seen[i] = 1;
    }
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (seen[i] && seen[j]) report.min_separation = std::min(report.min_separation, (x[i].p - x[j].p).norm());
    return true;
  };
  const auto t_wait = Clock::now();
  while (!std::all_of(seen.begin(), seen.end(), [](char c) { return c != 0; })) {
    read_poses();
    if (seconds_since(t_wait) > opt.start_timeout) {
      std::string missing;
      for (int i = 0; i < n; ++i)
        if (!seen[static_cast<std::size_t>(i)])
          missing += (missing.empty() ? "" : ", ") + names[static_cast<std::size_t>(i)];
      return Error{"no pose on rt/poses for " + missing + " within " + seconds_text(opt.start_timeout) + " s"};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }

  // The governors start at the robots' poses; targets too, until the script moves them.
  std::vector<governor::State> gov(static_cast<std::size_t>(n));
  std::vector<Vec3> target(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    governor::reset(*model, gov[u], x[u].p);
    governor::Message& m = gov[u].last_msg;
    m.sender = i;
    m.stamp = 0.0;
    m.v = m.p = m.p0 = m.p1 = gov[u].v;
    target[u] = x[u].p;
  }
  // derg's topics for a viewer (docs/dds.md "The GUI on the bridge"): the same QoS as a
  // free-running agent's, so `derg gui --dds` reads the bridge as it reads a swarm.
  detail::Participant view;
  dds_entity_t st_wr = 0, ex_wr = 0, tg_rd = 0;
  Rejected view_rj;
  if (opt.viewer_topics) {
    report.run = opt.run != 0 ? opt.run : (detail::now_ns() | 1u);
    if (report.run == kHello) report.run = 1;
    if (Error e_ = view.open(opt.domain, n + 2)) return e_;
    st_wr = view.writer(view.state, false, 1);
    ex_wr = view.writer(view.exchange, false, 1);
    tg_rd = view.reader(view.target, true, 1);
    for (dds_entity_t e : {st_wr, ex_wr, tg_rd})
      if (e < 0) return Error{detail::dds_error("creating the viewer topics", e)};
  }
  const int view_every = std::max(1, opt.view_every);
  const world::Room& rm = cfg.world.room;
  auto publish_view = [&](int i, std::uint64_t k, double t, const governor::Diagnostics& d) {
    const auto u = static_cast<std::size_t>(i);
    derg_wire_AgentState st{};
    st.sender = i;
    st.run = report.run;
    st.step = k;
    detail::put3(st.p, x[u].p);
    detail::put3(st.vel, x[u].v);
    st.q[0] = x[u].q.w();
    st.q[1] = x[u].q.x();
    st.q[2] = x[u].q.y();
    st.q[3] = x[u].q.z();
    detail::put3(st.w, Vec3::Zero());
    detail::put3(st.v, gov[u].v);
    detail::put3(st.r, target[u]);
    for (int m = 0; m < governor::kDsmCount && m < 7; ++m) st.dsm[m] = d.dsm[static_cast<std::size_t>(m)];
    st.active = d.active;
    st.delta = d.delta;
    const Vec3 lo = x[u].p - rm.min, hi = rm.max - x[u].p;
    st.wall_clearance = std::min(lo.minCoeff(), hi.minCoeff()) - cfg.agent_radius;
    dds_write(st_wr, &st);
    const governor::Message& g = gov[u].last_msg;
    derg_wire_Exchange ex{};
    ex.sender = i;
    ex.run = report.run;
    ex.step = k;
    ex.stamp = t;
    detail::put3(ex.v, g.v);
    detail::put3(ex.p, g.p);
    detail::put3(ex.p0, g.p0);
    detail::put3(ex.p1, g.p1);
    ex.radius = g.radius;
    detail::put3(ex.gov_v, gov[u].v);
    detail::put3(ex.true_p, x[u].p);
    detail::put3(ex.true_v, x[u].v);
    ex.sent_ns = detail::now_ns();
    dds_write(ex_wr, &ex);
  };
  auto take_viewer_targets = [&]() {
    if (tg_rd == 0) return;
    detail::take_all<derg_wire_Target>(tg_rd, [&](const derg_wire_Target& s) {
      if (detail::refuse_target(s, report.run, n, view_rj)) return;
      target[static_cast<std::size_t>(s.agent)] = Vec3(s.x, s.y, s.z);
      ++report.viewer_targets;
    });
    report.viewer_rejected = view_rj.total();
  };
  governor::Diagnostics diag;

  const scenario::CommandQueue queue(sc.script);
  std::size_t next = 0;
  std::vector<governor::Message> msgs(static_cast<std::size_t>(n)), inbox;
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * cfg.control_rate - 1e-9));
  const auto t0 = Clock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const auto wake = t0 + std::chrono::nanoseconds(static_cast<std::int64_t>(t * 1e9));
    if (Clock::now() < wake) std::this_thread::sleep_until(wake);
    else if (seconds_since(t0) - t > Ts) ++report.late_steps;
    read_poses();
    if (seconds_since(t_pose) > opt.pose_timeout) {
      return Error{"no poses for " + seconds_text(opt.pose_timeout) + " s at t = " + seconds_text(t) + " s"};
    }
    while (next < queue.commands().size() && queue.commands()[next].t <= t) {
      const scenario::TargetCommand& c = queue.commands()[next++];
      if (c.kind != scenario::CommandKind::Target || c.agent < 0 || c.agent >= n || !c.r.allFinite()) continue;
      target[static_cast<std::size_t>(c.agent)] = c.r;
      ++report.commands;
    }
    take_viewer_targets();
    // Every governor with the others' broadcasts of the previous step (a lossless exchange in
    // this process; their stamps say their age).
    for (int i = 0; i < n; ++i) msgs[static_cast<std::size_t>(i)] = gov[static_cast<std::size_t>(i)].last_msg;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      inbox.clear();
      for (int j = 0; j < n; ++j)
        if (j != i) inbox.push_back(msgs[static_cast<std::size_t>(j)]);
      governor::Input in;
      in.id = i;
      in.t = t;
      in.Ts = Ts;
      in.x = &x[u];
      in.r = target[u];
      in.inbox = inbox;
      const bool view_now = st_wr != 0 && k % static_cast<std::uint64_t>(view_every) == 0;
      governor::update(*model, gov[u], in, view_now ? &diag : nullptr);
      if (link.send_position(i, gov[u].v, 0.0, t)) ++report.setpoints;
      if (view_now) publish_view(i, k, t, diag);
    }
    ++report.steps;
  }
  return {};
}

}  // namespace derg::dds
