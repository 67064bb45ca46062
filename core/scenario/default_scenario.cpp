// The default scenario, embedded at build time from assets/scenarios/default.yaml.
#include "core/scenario/loader.h"

namespace derg::scenario {

std::string_view default_scenario_text() {
  static constexpr char kText[] =
#include "default_scenario_text.inc"
      ;
  return {kText, sizeof(kText) - 1};
}

}  // namespace derg::scenario
