#include "ui/gui/imgui_input.h"

#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <cstddef>

namespace derg::gui {

void feed_imgui_input(const teleop::InputEvents& ev, int w, int h, double dt) {
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(w), static_cast<float>(h));
  io.DisplayFramebufferScale = ImVec2(1.0f, 1.0f);
  io.DeltaTime = static_cast<float>(std::max(dt, 1e-4));
  io.MousePos = ev.mouse_x >= 0 ? ImVec2(static_cast<float>(ev.mouse_x), static_cast<float>(ev.mouse_y))
                                : ImVec2(-FLT_MAX, -FLT_MAX);
  for (int b = 0; b < teleop::kMouseButtonCount; ++b) io.MouseDown[b] = ev.mouse_down[static_cast<std::size_t>(b)];
  io.MouseWheel = static_cast<float>(ev.wheel);
  io.KeyShift = ev.shift;
  io.KeyCtrl = ev.ctrl;
  io.KeyAlt = ev.alt;
  io.KeySuper = ev.super;
  for (int k = 0; k < teleop::kKeyCount && k < 512; ++k)
    io.KeysDown[k] = ev.keys_down.test(static_cast<std::size_t>(k));
  // A press and release inside one frame still reaches ImGui as a press.
  for (const auto& p : ev.presses)
    if (p.key >= 0 && p.key < 512) io.KeysDown[p.key] = true;
  for (unsigned c : ev.chars) io.AddInputCharacter(c);
}

}  // namespace derg::gui
