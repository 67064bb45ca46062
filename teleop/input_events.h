// Plain-data input of one GUI frame, independent of any windowing library: the GLFW adapter
// (ui/gui/glfw_window.cpp), the offscreen tests and the event scripts all fill this struct.
// Pixels are framebuffer pixels, x right and y down from the top-left corner.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <string>
#include <vector>

namespace derg::teleop {

// Key codes. The values equal GLFW's key codes so the window adapter maps them by a cast;
// nothing here includes GLFW.
enum Key : int {
  kKeySpace = 32,
  kKeyApostrophe = 39,
  kKeyComma = 44,
  kKeyMinus = 45,
  kKeyPeriod = 46,
  kKeySlash = 47,
  kKey0 = 48,
  kKey1,
  kKey2,
  kKey3,
  kKey4,
  kKey5,
  kKey6,
  kKey7,
  kKey8,
  kKey9,
  kKeySemicolon = 59,
  kKeyEqual = 61,
  kKeyA = 65,
  kKeyB,
  kKeyC,
  kKeyD,
  kKeyE,
  kKeyF,
  kKeyG,
  kKeyH,
  kKeyI,
  kKeyJ,
  kKeyK,
  kKeyL,
  kKeyM,
  kKeyN,
  kKeyO,
  kKeyP,
  kKeyQ,
  kKeyR,
  kKeyS,
  kKeyT,
  kKeyU,
  kKeyV,
  kKeyW,
  kKeyX,
  kKeyY,
  kKeyZ,
  kKeyEscape = 256,
  kKeyEnter = 257,
  kKeyTab = 258,
  kKeyBackspace = 259,
  kKeyInsert = 260,
  kKeyDelete = 261,
  kKeyRight = 262,
  kKeyLeft = 263,
  kKeyDown = 264,
  kKeyUp = 265,
  kKeyPageUp = 266,
  kKeyPageDown = 267,
  kKeyHome = 268,
  kKeyEnd = 269,
  kKeyF1 = 290,
  kKeyF2,
  kKeyF3,
  kKeyF4,
  kKeyF5,
  kKeyF6,
  kKeyF7,
  kKeyF8,
  kKeyF9,
  kKeyF10,
  kKeyF11,
  kKeyF12,
  kKeyKpSubtract = 333,
  kKeyKpAdd = 334,
  kKeyKpEnter = 335,
  kKeyLeftShift = 340,
  kKeyLeftControl = 341,
  kKeyLeftAlt = 342,
  kKeyLeftSuper = 343,
  kKeyRightShift = 344,
  kKeyRightControl = 345,
  kKeyRightAlt = 346,
  kKeyRightSuper = 347,
  kKeyCount = 512
};

enum MouseButton : int { kMouseLeft = 0, kMouseRight = 1, kMouseMiddle = 2, kMouseButtonCount = 3 };

// One gamepad in the standard (Xbox) layout, as GLFW's gamepad API reports it.
struct GamepadState {
  bool present = false;         // a gamepad with a known mapping is connected
  std::string name;             // its name, for the notice in the UI
  std::array<float, 6> axes{};  // left x, left y, right x, right y, left trigger, right trigger; [-1, 1] (y down = +1)
  std::array<std::uint8_t, 15> buttons{};  // A B X Y LB RB Back Start Guide LS RS Up Right Down Left; 1 = down
};

struct KeyPress {
  int key = 0;          // Key code
  bool repeat = false;  // auto-repeat of a held key
};

struct InputEvents {
  double dt = 1.0 / 60.0;                                        // wall time since the previous frame, s; valid [0, 1]
  double mouse_x = -1.0, mouse_y = -1.0;                         // cursor, framebuffer px (negative: outside)
  std::array<bool, kMouseButtonCount> mouse_down{};              // button state at the end of the frame
  double wheel = 0.0;                                            // wheel notches this frame, + = away from the user
  std::bitset<kKeyCount> keys_down;                              // key state at the end of the frame
  std::vector<KeyPress> presses;                                 // key presses this frame, in order
  std::vector<unsigned> chars;                                   // text input (Unicode code points) this frame
  bool shift = false, ctrl = false, alt = false, super = false;  // modifiers at the end of the frame
  GamepadState pad;                                              // the first connected gamepad
  bool close_requested = false;                                  // the window's close button was pressed

  bool pressed(int key) const {
    for (const auto& p : presses)
      if (p.key == key && !p.repeat) return true;
    return false;
  }
  bool down(int key) const { return key >= 0 && key < kKeyCount && keys_down.test(static_cast<std::size_t>(key)); }
};

}  // namespace derg::teleop
