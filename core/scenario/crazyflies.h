// Import of a Crazyswarm2 `crazyflies.yaml` (fileversion 1-3), unchanged as Crazyswarm2 users
// have it. Read: robots (name, `enabled`, `initial_position`, `type`), robot_types and all.
// Precedence for every setting that may appear at several levels: robots.<name> >
// robot_types.<type> > all (as Crazyswarm2 merges firmware_params). The settings derg reads that
// way are `enabled` (default true) and the derg extension `derg_vehicle:` (vehicle parameter
// overrides, same fields as the scenario's `vehicle:`); everything else in the file (uri,
// firmware_params, motion_capture, ...) is accepted and ignored. See docs/scenario-format.md.
#pragma once

#include "core/common/error.h"
#include "core/common/types.h"
#include "core/model/vehicle_params.h"

#include <string>
#include <vector>

namespace derg::scenario {

struct CrazyflieRobot {
  std::string name;                      // key under robots:, e.g. "cf231"
  std::string type;                      // robot type name ("" when the robot gives none)
  bool enabled = true;                   // after precedence
  Vec3 initial_position = Vec3::Zero();  // world, m (Crazyswarm2 places robots on the floor)
  model::VehicleParams params;           // base parameters with derg_vehicle overrides applied
  int line = 0, column = 0;              // position of the robot's entry in the file (1-based)
};

struct CrazyfliesFile {
  std::string path;                    // file read
  int fileversion = 3;                 // the file's fileversion (3 when absent)
  std::vector<CrazyflieRobot> robots;  // every robot in file order, enabled or not
};

// Reads `path`; `base` are the parameters before derg_vehicle overrides. At most max_robots
// robots are accepted (checked before anything is built). On failure fills err.
CrazyfliesFile load_crazyflies(const std::string& path, const model::VehicleParams& base, Error& err,
                               int max_robots = 10000);

}  // namespace derg::scenario
