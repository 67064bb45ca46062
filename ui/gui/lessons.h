// The Lessons menu: prepared scenarios (assets/scenarios/lessons/*.yaml, read by the scenario
// loader) with a short explanation shown on screen while the lesson is open.
#pragma once

#include <string>
#include <vector>

namespace derg::governor {
struct GovernorConfig;
}

namespace derg::gui {

// A setting the lesson suggests comparing, offered as a button in the Lesson panel: pressing it
// applies the setting (recorded, as a change in the governor panel is) and restarts the run at
// time 0, so that the arrival times and margins shown are those of the whole run.
struct LessonStep {
  const char* label;                           // button text
  void (*apply)(governor::GovernorConfig& g);  // changes the settings the step is about
};

struct Lesson {
  const char* title;                   // menu entry
  const char* file;                    // file in assets/scenarios/lessons/
  const char* text;                    // explanation shown in the lesson window
  bool governor_off;                   // the lesson starts in direct mode (governor off)
  bool compare_dsm = false;            // four copies in a 2 × 2 grid, one per DSM type (dsm_compare.h)
  std::vector<LessonStep> steps = {};  // settings to compare (buttons); empty: none
};

const std::vector<Lesson>& lessons();

// Full path of an asset (relative to assets/): $DERG_ASSETS, the source tree's assets/, then
// <exe dir>/../share/derg/assets; "" when not found.
std::string find_asset(const std::string& relative);

}  // namespace derg::gui
