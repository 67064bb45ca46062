// A remappable gamepad mapping (assets/gamepad.yaml) and the operator-intent it produces from a
// gamepad or from the keyboard. Velocities are camera-relative: forward is the camera's viewing
// direction projected on the floor, right is 90° clockwise from it seen from above, up is +z.
//
// An axis maps to a velocity   u = sign · a · max_speed   (a ∈ [−1, 1] the raw axis),
// then a deadband in the same unit:  |u| ≤ deadband → 0, else the remainder is rescaled so the
// output is continuous and still reaches max_speed:  u' = sgn(u)(|u| − db)·max/(max − db).
// (Crazyswarm2's teleop.yaml also states its deadband in the output unit.)
#pragma once

#include "core/common/error.h"
#include "teleop/guarded_button.h"
#include "teleop/input_events.h"

#include <string>

namespace derg::teleop {

struct AxisMap {
  int axis = -1;                                // GLFW gamepad axis index, [0, 5]; −1 disables this motion
  double sign = 1.0;                            // +1 or −1
  double max_speed = 0.5;                       // speed at full deflection, m/s; valid (0, 5]
  double deadband = 0.05;                       // ignored part of the output, m/s; valid [0, max_speed)
  double apply(const GamepadState& pad) const;  // m/s
};

struct ButtonMap {
  int button = -1;  // GLFW gamepad button index, [0, 14]; −1 disables
  GuardSpec guard;  // confirmation against accidental presses
};

struct GamepadMapping {
  AxisMap forward{1, -1.0, 0.5, 0.05};                          // left stick up = forward
  AxisMap right{0, 1.0, 0.5, 0.05};                             // left stick right = right
  AxisMap up{3, -1.0, 0.4, 0.05};                               // right stick up = climb
  ButtonMap next_drone{5, {}};                                  // RB
  ButtonMap previous_drone{4, {}};                              // LB
  ButtonMap take_off{7, {Guard::Hold, 1.0, 0.5}};               // Start, held 1 s
  ButtonMap land{6, {Guard::Hold, 1.0, 0.5}};                   // Back, held 1 s
  ButtonMap emergency_stop{1, {Guard::DoublePress, 1.0, 0.5}};  // B, pressed twice
  double take_off_height = 1.0;  // target height above the floor after take off, m; valid (0, 10]
  double land_height = 0.0;      // target height above the floor when landing, m; valid [0, 10]
  std::string source;            // file it was read from (empty: built-in defaults)

  // No error when every field is in range, else a message naming the first field out of range.
  Error validate() const;
};

// Reads a mapping file. Accepts derg's format (assets/gamepad.yaml) or a Crazyswarm2
// teleop.yaml (its cmd_vel_world axes and takeoff / land / emergency buttons) into `out`. An
// error (naming the file and the field; `out` unchanged) when the file is missing or wrong.
Error load_gamepad_mapping(const std::string& path, GamepadMapping& out);
// Writes the mapping in derg's format.
Error save_gamepad_mapping(const std::string& path, const GamepadMapping& m);

// What the operator asks for this frame.
struct Intent {
  double forward = 0.0, right = 0.0, up = 0.0;                  // camera-relative target velocity, m/s
  bool next_drone = false, previous_drone = false;              // edges
  bool take_off = false, land = false, emergency_stop = false;  // confirmed (guarded) commands
  double take_off_progress = 0.0, land_progress = 0.0;          // hold progress [0, 1] for the UI
  bool emergency_armed = false;                                 // first press of a double press seen
};

// Keyboard equivalents (see the F1 overlay): W/S forward/back, A/D left/right, R/F up/down
// (Shift: 3× faster), Tab next drone (Shift+Tab previous), T take off (hold 1 s), L land
// (hold 1 s), X emergency stop (press twice).
struct KeyboardMapping {
  double speed = 0.5;        // m/s horizontal and vertical; valid (0, 5]
  double fast_factor = 3.0;  // with Shift
};

// Turns gamepad and keyboard state into an Intent, keeping the guard state between frames.
class OperatorInput {
 public:
  explicit OperatorInput(GamepadMapping pad = {}, KeyboardMapping keys = {});
  // `keyboard` false when ImGui wants the keyboard (text fields): keys are then ignored.
  Intent update(const InputEvents& ev, bool keyboard);
  const GamepadMapping& mapping() const { return pad_; }
  void set_mapping(const GamepadMapping& m);

 private:
  GamepadMapping pad_;
  KeyboardMapping keys_;
  GuardedButton pad_next_, pad_prev_, pad_takeoff_, pad_land_, pad_estop_;
  GuardedButton key_takeoff_, key_land_, key_estop_;
};

}  // namespace derg::teleop
