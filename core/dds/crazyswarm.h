// Crazyswarm2 over DDS, without ROS (docs/dds.md "Crazyswarm2"): the ROS 2 topics and types a
// Crazyswarm2 server speaks, under the names ROS 2 gives them on the wire (topic /a/b is the DDS
// topic rt/a/b; type pkg/msg/Name is pkg::msg::dds_::Name_, from ros2_wire.idl), and the bridge
// `derg crazyswarm` runs: poses in (`poses`, motion_capture_tracking_interfaces/msg/NamedPoseArray),
// the governors, each drone's applied reference out (`NAME/cmd_position`,
// crazyflie_interfaces/msg/Position). CrazyswarmServer is the other side, for a stand-in.
#pragma once

#include "core/common/types.h"
#include "core/scenario/scenario.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace derg::dds {

// The DDS topic of a ROS 2 topic name ("/poses" or "poses" → "rt/poses").
std::string ros2_topic(const std::string& name);
// The DDS type names of the generated types (test: they are ROS 2's).
std::string poses_type_name();     // motion_capture_tracking_interfaces::msg::dds_::NamedPoseArray_
std::string position_type_name();  // crazyflie_interfaces::msg::dds_::Position_

struct NamedPose {
  std::string name;
  Vec3 p = Vec3::Zero();      // m, world
  Quat q = Quat::Identity();  // body → world
};

// The client side: reads `poses`, writes NAME/cmd_position for each robot.
class CrazyswarmClient {
 public:
  CrazyswarmClient();
  ~CrazyswarmClient();
  Error open(int domain, const std::vector<std::string>& names);
  // The newest poses received since the last call (false: none); stamp: the header's, s.
  bool take_poses(std::vector<NamedPose>& out, double& stamp);
  // Publishes robot i's position setpoint (m, yaw rad) with header time t (s).
  bool send_position(int i, const Vec3& p, double yaw, double t);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The server side (a Crazyswarm2 stand-in): writes `poses`, reads NAME/cmd_position.
class CrazyswarmServer {
 public:
  CrazyswarmServer();
  ~CrazyswarmServer();
  Error open(int domain, const std::vector<std::string>& names);
  bool publish_poses(const std::vector<NamedPose>& poses, double t);
  // The newest setpoint received for robot i since the last call (false: none).
  bool take_position(int i, Vec3& p, double& yaw);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct BridgeOptions {
  int domain = 37;
  double start_timeout = 10.0;  // s to wait for poses of every robot
  double pose_timeout = 0.2;    // s without new poses: the bridge stops (fail-safe)
  // derg's own topics for a viewer (docs/dds.md "The GUI on the bridge"): each robot's state and
  // broadcast on derg_agent_state / derg_exchange every `view_every` steps, and targets from
  // derg_target. run = 0: an id from the clock.
  bool viewer_topics = true;
  int view_every = 10;
  std::uint64_t run = 0;
};

struct BridgeReport {
  std::uint64_t steps = 0;            // governor steps run
  std::uint64_t setpoints = 0;        // cmd_position samples published
  std::uint64_t pose_updates = 0;     // pose arrays received
  double min_separation = 1e9;        // smallest distance between two robots' poses seen, m
  std::uint64_t commands = 0;         // script targets applied
  std::uint64_t late_steps = 0;       // steps begun more than one period late
  std::uint64_t run = 0;              // the run id of the viewer topics (0: not published)
  std::uint64_t viewer_targets = 0;   // targets taken from derg_target
  std::uint64_t viewer_rejected = 0;  // derg_target samples refused (other run, agent, malformed)
};

// Runs the governors of sc's agents (names = the Crazyswarm2 robot names) on the wall clock at
// sc's control rate for sc.duration: each step reads the newest poses (velocity from their
// differences), updates every governor with the others' broadcasts of the previous step, and
// publishes each applied reference as NAME/cmd_position (yaw 0). Targets come from sc's script
// (targets only) and, with opt.viewer_topics, from derg_target (a `derg gui --dds` viewer). An
// error when poses do not come or stop coming.
Error run_crazyswarm_bridge(const scenario::Scenario& sc, const BridgeOptions& opt, BridgeReport& report);

}  // namespace derg::dds
