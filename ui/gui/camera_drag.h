// The mouse's camera control, shared by the GUI (GuiApp) and the DDS viewer (ViewerApp): right
// drag orbits, Shift-right or middle drag pans in the view plane, the wheel zooms.
#pragma once

#include "core/scene/camera.h"
#include "teleop/input_events.h"

namespace derg::gui {

struct CameraDrag {
  double last_mx = -1, last_my = -1;  // cursor last frame, px
  bool orbiting = false, panning = false;
  // One frame: `free` says the cursor is outside the panels (a drag starts only there but
  // continues over them), `wheel_used` that a panel took the wheel, h the framebuffer height.
  void update(scene::Camera& cam, const teleop::InputEvents& ev, bool free, bool wheel_used, int h);
};

}  // namespace derg::gui
