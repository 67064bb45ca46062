// One frame's plain input events handed to ImGui (display size, time step, mouse, wheel,
// modifiers, keys and typed characters): the GUI and the DDS viewer feed ImGui the same way,
// since neither uses ImGui's GLFW backend (the headless tests inject events directly).
#pragma once

#include "teleop/input_events.h"

namespace derg::gui {

// Fills ImGui's IO for a frame of w × h framebuffer pixels lasting dt seconds.
void feed_imgui_input(const teleop::InputEvents& ev, int w, int h, double dt);

}  // namespace derg::gui
