#include "teleop/guarded_button.h"

namespace derg::teleop {

Error GuardSpec::validate() const {
  if (guard == Guard::Hold && !(hold > 0.0 && hold <= 10.0)) return Error{"hold must be in (0, 10] s"};
  if (guard == Guard::DoublePress && !(window > 0.0 && window <= 5.0)) return Error{"window must be in (0, 5] s"};
  return {};
}

bool GuardedButton::update(bool down, double dt) {
  const bool edge = down && !was_down_;
  was_down_ = down;
  since_press_ += dt;
  switch (spec_.guard) {
    case Guard::None:
      return edge;
    case Guard::Hold: {
      if (!down) {
        held_ = 0.0;
        fired_this_hold_ = false;
        return false;
      }
      // Count time held from the press; the first frame of the press counts as zero.
      if (!edge) held_ += dt;
      if (!fired_this_hold_ && held_ >= spec_.hold) {
        fired_this_hold_ = true;
        return true;
      }
      return false;
    }
    case Guard::DoublePress: {
      if (!edge) {
        if (since_press_ > spec_.window) presses_ = 0;
        return false;
      }
      if (presses_ == 1 && since_press_ <= spec_.window) {
        presses_ = 0;
        since_press_ = 0.0;
        return true;
      }
      presses_ = 1;
      since_press_ = 0.0;
      return false;
    }
  }
  return false;
}

double GuardedButton::progress() const {
  if (spec_.guard != Guard::Hold || !was_down_ || fired_this_hold_) return 0.0;
  const double f = held_ / spec_.hold;
  return f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
}

}  // namespace derg::teleop
