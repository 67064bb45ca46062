// The GLFW platform adapter: opens a window with an OpenGL 3.3 core context, turns GLFW's
// callbacks and gamepad state into teleop::InputEvents, and runs GuiApp::frame() once per
// displayed frame (or ViewerApp's, `derg gui --dds`). The only file of the GUI that includes GLFW.
#pragma once

#include "ui/gui/gui_app.h"
#include "ui/gui/viewer_app.h"

#include <string>

namespace derg::gui {

struct WindowOptions {
  int width = 1280, height = 800;  // initial window size, screen coordinates
  bool vsync = true;               // swap interval 1 (display rate)
  int samples = 4;                 // MSAA samples of the window's framebuffer (0: none)
  bool samples_explicit = false;   // false: software GL drops to 0 samples (much faster there)
  long max_frames = -1;            // stop after this many frames (< 0: until closed)
  bool print_frame_times = false;  // print mean / p95 frame time on exit (stdout)
};

// True when a display is there: DISPLAY or WAYLAND_DISPLAY is set and glfwInit() succeeds.
bool display_available();

// Opens the window, runs the app until it quits or the window closes. Returns the exit code;
// `err` is set when the window or the app could not start (exit code 1).
int run_window(const GuiOptions& app_opt, const WindowOptions& win, Error& err);
// The same window as a viewer of a DDS swarm (ViewerApp, `derg gui --dds`) until it is closed
// (or max_frames); closing it leaves the swarm flying. print_frame_times prints the last status
// line (agents live and lost) on exit.
int run_viewer_window(const ViewerAppOptions& app_opt, const WindowOptions& win, Error& err);

}  // namespace derg::gui
