// A button (gamepad or key) guarded against accidental presses: it fires only after being held
// for `hold` seconds, or on the second press within `window` seconds, or at once when unguarded.
#pragma once

#include "core/common/error.h"

#include <string>

namespace derg::teleop {

enum class Guard { None, Hold, DoublePress };

struct GuardSpec {
  Guard guard = Guard::None;  // how the press must be confirmed
  double hold = 1.0;          // Guard::Hold: seconds held before firing, valid (0, 10]
  double window = 0.5;        // Guard::DoublePress: max seconds between the two presses, valid (0, 5]
  Error validate() const;
};

class GuardedButton {
 public:
  explicit GuardedButton(GuardSpec spec = {}) : spec_(spec) {}
  // Advances by dt seconds with the button's current state; true exactly once per confirmation.
  bool update(bool down, double dt);
  // Fraction of the hold time done while the button is held, [0, 1] (for a progress ring).
  double progress() const;
  // True between a first press and the end of the double-press window.
  bool armed() const { return spec_.guard == Guard::DoublePress && since_press_ < spec_.window && presses_ == 1; }
  const GuardSpec& spec() const { return spec_; }

 private:
  GuardSpec spec_;
  bool was_down_ = false;
  bool fired_this_hold_ = false;
  double held_ = 0.0;         // s the button has been held
  double since_press_ = 1e9;  // s since the last press edge
  int presses_ = 0;           // presses counted in the current double-press window
};

}  // namespace derg::teleop
