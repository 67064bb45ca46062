// A scripted input source for the GUI (tests and demos): `derg gui --script FILE` plays it frame
// by frame. One command per line, '#' starts a comment:
//
//   fixed_dt 0.0166667        every frame advances wall (and so sim) time by this, s; (0, 1]
//   at F move X Y             cursor to pixel (X, Y) at frame F (x right, y down)
//   at F move_world X Y Z     cursor to the pixel where world point (X, Y, Z) m projects
//   at F down left|right|middle    / at F up left|right|middle
//   at F key NAME             press and release a key (Space, Right, F1, P, W, ... see key_from_name)
//   at F hold NAME / at F release NAME    keep a key down / let it go
//   at F shift on|off         hold Shift (also ctrl on|off)
//   at F wheel N              N wheel notches (may be fractional or negative)
//   at F screenshot PATH      write a PNG of the window after frame F is drawn
//   at F quit                 end the program after frame F (exit code 0)
//
// Frames count from 0. Commands at the same frame apply in file order.
#pragma once

#include "core/common/error.h"
#include "core/common/types.h"

#include <string>
#include <vector>

namespace derg::teleop {

struct ScriptAction {
  enum class Kind { Move, MoveWorld, Down, Up, Key, Hold, Release, Shift, Ctrl, Wheel, Screenshot, Quit };
  Kind kind = Kind::Move;
  long frame = 0;             // frame index the action applies at
  double x = 0, y = 0;        // Move: px
  Vec3 world = Vec3::Zero();  // MoveWorld: m
  int button = 0;             // Down/Up: 0 left, 1 right, 2 middle
  int key = 0;                // Key/Hold/Release: Key code
  bool on = false;            // Shift/Ctrl
  double amount = 0.0;        // Wheel: notches
  std::string path;           // Screenshot
  int line = 0;               // line in the file, for messages
};

struct EventScript {
  double fixed_dt = 0.0;              // > 0: fixed frame time, s
  std::vector<ScriptAction> actions;  // sorted by frame (stable)
  std::string source;                 // file name
  long last_frame() const;            // largest frame mentioned (−1 if none)
};

// Key code for a name such as "Space", "Right", "F1", "A", "Tab", "Escape", "Plus", "Minus";
// −1 when unknown (case-insensitive).
int key_from_name(const std::string& name);

// Parses a script into `out` (unchanged on an error); the error's message is "FILE:LINE: ..."
// for the first bad line.
Error parse_event_script(const std::string& text, const std::string& name, EventScript& out);
Error load_event_script(const std::string& path, EventScript& out);

}  // namespace derg::teleop
