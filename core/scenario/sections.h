// Internal to derg::scenario: readers of the scenario sections shared between loader.cpp and
// crazyflies.cpp. They throw detail::LoadFailure (yaml_read.h).
#pragma once

#include "core/control/lee_controller.h"
#include "core/governor/governor_config.h"
#include "core/model/vehicle_params.h"
#include "core/scenario/crazyflies.h"
#include "core/scenario/yaml_read.h"

namespace derg::scenario::detail {

// `vehicle:` fields onto p (absent fields keep p's values).
void read_vehicle(const Cur& c, model::VehicleParams& p);
// `controller:` fields onto g.
void read_controller(const Cur& c, control::LeeGains& g);
// `governor:` fields onto g (and `enabled` onto use_governor).
void read_governor(const Cur& c, governor::GovernorConfig& g, bool& use_governor);
// crazyflies.yaml at path (throws on error).
CrazyfliesFile read_crazyflies(const std::string& path, const model::VehicleParams& base, int max_robots);

}  // namespace derg::scenario::detail
