// The Lessons menu: prepared scenarios (assets/scenarios/lessons/*.yaml, read by the scenario
// loader) with a short explanation shown on screen while the lesson is open.
#pragma once

#include <string>
#include <vector>

namespace derg::gui {

struct Lesson {
  const char* title;         // menu entry
  const char* file;          // file in assets/scenarios/lessons/
  const char* text;          // explanation shown in the lesson window
  bool governor_off;         // the lesson starts in direct mode (governor off)
  bool compare_dsm = false;  // three copies side by side, one per DSM type (dsm_compare.h)
};

const std::vector<Lesson>& lessons();

// Full path of an asset (relative to assets/): $DERG_ASSETS, the source tree's assets/, then
// <exe dir>/../share/derg/assets; "" when not found.
std::string find_asset(const std::string& relative);

}  // namespace derg::gui
