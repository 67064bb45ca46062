#include "ui/gui/glfw_window.h"

#include "ui/render/gl_common.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <thread>
#include <vector>

namespace derg::gui {

namespace {

std::string g_glfw_error;               // last GLFW error message (GLFW reports through a C callback)
volatile std::sig_atomic_t g_stop = 0;  // SIGINT/SIGTERM: close the window cleanly (settings saved)

void on_signal(int) { g_stop = 1; }

// CPU time of the whole process (every thread, so also a software rasteriser's), ms. Unlike
// wall time it does not grow when other programs share the cores.
double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

void on_error(int code, const char* msg) {
  g_glfw_error = "GLFW error " + std::to_string(code) + ": " + (msg ? msg : "");
}

// Input gathered by the callbacks between two frames.
struct Collector {
  teleop::InputEvents ev;
  double cursor_x = -1, cursor_y = -1;  // screen coordinates
};

Collector* collector(GLFWwindow* w) { return static_cast<Collector*>(glfwGetWindowUserPointer(w)); }

void on_key(GLFWwindow* w, int key, int, int action, int) {
  Collector* c = collector(w);
  if (key < 0 || key >= teleop::kKeyCount) return;
  if (action == GLFW_PRESS || action == GLFW_REPEAT) {
    c->ev.presses.push_back({key, action == GLFW_REPEAT});
    c->ev.keys_down.set(static_cast<std::size_t>(key));
  } else if (action == GLFW_RELEASE) {
    c->ev.keys_down.reset(static_cast<std::size_t>(key));
  }
}

void on_char(GLFWwindow* w, unsigned int cp) { collector(w)->ev.chars.push_back(cp); }

void on_button(GLFWwindow* w, int button, int action, int) {
  if (button < 0 || button >= teleop::kMouseButtonCount) return;
  collector(w)->ev.mouse_down[static_cast<std::size_t>(button)] = action == GLFW_PRESS;
}

void on_scroll(GLFWwindow* w, double, double dy) { collector(w)->ev.wheel += dy; }

void on_cursor(GLFWwindow* w, double x, double y) {
  collector(w)->cursor_x = x;
  collector(w)->cursor_y = y;
}

void on_leave(GLFWwindow* w, int entered) {
  if (!entered) collector(w)->cursor_x = collector(w)->cursor_y = -1;
}

// The first connected joystick with a gamepad mapping.
void poll_gamepad(teleop::GamepadState& pad) {
  pad = teleop::GamepadState{};
  for (int j = GLFW_JOYSTICK_1; j <= GLFW_JOYSTICK_LAST; ++j) {
    if (!glfwJoystickIsGamepad(j)) continue;
    GLFWgamepadstate st;
    if (!glfwGetGamepadState(j, &st)) continue;
    pad.present = true;
    const char* n = glfwGetGamepadName(j);
    pad.name = n ? n : "gamepad";
    for (int k = 0; k < 6; ++k) pad.axes[static_cast<std::size_t>(k)] = st.axes[k];
    for (int k = 0; k < 15; ++k) pad.buttons[static_cast<std::size_t>(k)] = st.buttons[k];
    return;
  }
}

}  // namespace

bool display_available() {
  const char* x = std::getenv("DISPLAY");
  const char* wl = std::getenv("WAYLAND_DISPLAY");
  if (!((x && *x) || (wl && *wl))) return false;
  glfwSetErrorCallback(on_error);
  if (!glfwInit()) return false;
  glfwTerminate();
  return true;
}

namespace {

// Initialises GLFW and opens the window with a current OpenGL 3.3 core context (without
// multisampling under software GL unless the samples were asked for); null + err on failure
// (GLFW is then terminated).
GLFWwindow* open_window(const WindowOptions& win, const char* title, Error& err) {
  glfwSetErrorCallback(on_error);
  if (!glfwInit()) {
    err = Error{"cannot initialise GLFW (no display?): " + g_glfw_error};
    return nullptr;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, std::max(0, win.samples));
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);
  GLFWwindow* w = glfwCreateWindow(win.width, win.height, title, nullptr, nullptr);
  if (!w) {
    err = Error{"cannot open a window with OpenGL 3.3: " + g_glfw_error};
    glfwTerminate();
    return nullptr;
  }
  glfwMakeContextCurrent(w);
  // Software GL (llvmpipe, e.g. under Xvfb) pays about 3x per frame for multisampling: unless
  // the samples were asked for, reopen the window without it.
  if (win.samples > 0 && !win.samples_explicit) {
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string rs = r ? r : "";
    if (rs.find("llvmpipe") != std::string::npos || rs.find("softpipe") != std::string::npos ||
        rs.find("swrast") != std::string::npos) {
      glfwDestroyWindow(w);
      glfwWindowHint(GLFW_SAMPLES, 0);
      w = glfwCreateWindow(win.width, win.height, title, nullptr, nullptr);
      if (!w) {
        err = Error{"cannot open a window with OpenGL 3.3: " + g_glfw_error};
        glfwTerminate();
        return nullptr;
      }
      glfwMakeContextCurrent(w);
    }
  }
  glfwSwapInterval(win.vsync ? 1 : 0);
  return w;
}

}  // namespace

int run_window(const GuiOptions& app_opt_in, const WindowOptions& win, Error& err) {
  err.clear();
  GLFWwindow* w = open_window(win, "derg — D-ERG swarm teleoperation", err);
  if (!w) return 1;

  GuiOptions app_opt = app_opt_in;
  float sx = 1.0f, sy = 1.0f;
  glfwGetWindowContentScale(w, &sx, &sy);
  if (app_opt.ui_scale == 1.0 && sx > 1.0f) app_opt.ui_scale = sx;  // HiDPI

  int code = 0;
  {
    GuiApp app;
    if ((err = app.init(app_opt))) {
      glfwDestroyWindow(w);
      glfwTerminate();
      return 1;
    }
    // At UI scale 1 ImGui draws its bitmap font texel for pixel at whole-pixel positions, so
    // nearest filtering gives the same picture as linear and is cheaper in software GL.
    if (app_opt.ui_scale == 1.0 && ImGui::GetCurrentContext() && ImGui_ImplOpenGL3_CreateDeviceObjects()) {
      const auto tex = static_cast<GLuint>(reinterpret_cast<std::intptr_t>(ImGui::GetIO().Fonts->TexID));
      if (tex != 0) {
        glBindTexture(GL_TEXTURE_2D, tex);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glBindTexture(GL_TEXTURE_2D, 0);
      }
    }
    Collector col;
    glfwSetWindowUserPointer(w, &col);
    glfwSetKeyCallback(w, on_key);
    glfwSetCharCallback(w, on_char);
    glfwSetMouseButtonCallback(w, on_button);
    glfwSetScrollCallback(w, on_scroll);
    glfwSetCursorPosCallback(w, on_cursor);
    glfwSetCursorEnterCallback(w, on_leave);

    bool told_no_pad = false;
    auto last = std::chrono::steady_clock::now();
    std::vector<double> frame_ms, swap_ms, cpu_ms, app_ms, sim_ms, scene_ms, ui_ms, uib_ms, sb_ms;
    long frames = 0;
    bool idle = false;
    int last_fw = 0, last_fh = 0;
    g_stop = 0;
    auto old_int = std::signal(SIGINT, on_signal);
    auto old_term = std::signal(SIGTERM, on_signal);
    while (!glfwWindowShouldClose(w) && !g_stop) {
      // An iconified window waits for events instead of spinning; a paused, idle app waits a
      // little (input wakes it).
      if (glfwGetWindowAttrib(w, GLFW_ICONIFIED)) {
        glfwWaitEventsTimeout(0.5);  // wakes now and then to see a signal
        last = std::chrono::steady_clock::now();
        continue;
      }
      if (idle) glfwWaitEventsTimeout(0.1);
      else glfwPollEvents();

      teleop::InputEvents& ev = col.ev;
      const auto now = std::chrono::steady_clock::now();
      ev.dt = std::chrono::duration<double>(now - last).count();
      last = now;
      int fw = 0, fh = 0, ww = 0, wh = 0;
      glfwGetFramebufferSize(w, &fw, &fh);
      glfwGetWindowSize(w, &ww, &wh);
      if (fw <= 0 || fh <= 0) continue;
      last_fw = fw;
      last_fh = fh;
      // Cursor in framebuffer pixels (HiDPI: framebuffer larger than the window).
      const double kx = ww > 0 ? static_cast<double>(fw) / ww : 1.0;
      const double ky = wh > 0 ? static_cast<double>(fh) / wh : 1.0;
      ev.mouse_x = col.cursor_x >= 0 ? col.cursor_x * kx : -1.0;
      ev.mouse_y = col.cursor_y >= 0 ? col.cursor_y * ky : -1.0;
      ev.shift = ev.down(teleop::kKeyLeftShift) || ev.down(teleop::kKeyRightShift);
      ev.ctrl = ev.down(teleop::kKeyLeftControl) || ev.down(teleop::kKeyRightControl);
      ev.alt = ev.down(teleop::kKeyLeftAlt) || ev.down(teleop::kKeyRightAlt);
      ev.super = ev.down(teleop::kKeyLeftSuper) || ev.down(teleop::kKeyRightSuper);
      poll_gamepad(ev.pad);
      if (!ev.pad.present && !told_no_pad) {
        std::fprintf(stderr, "derg gui: no gamepad found; mouse and keyboard work (F1 lists the controls)\n");
        told_no_pad = true;
      }
      if (ev.pad.present) told_no_pad = false;

      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, fw, fh);
      const double cpu0 = process_cpu_ms();
      const FrameResult r = app.frame(ev, fw, fh);
      const auto before_swap = std::chrono::steady_clock::now();
      glfwSwapBuffers(w);
      // Whole frame: input, app, buffer swap (llvmpipe rasterises at the swap).
      const auto done = std::chrono::steady_clock::now();
      frame_ms.push_back(std::chrono::duration<double, std::milli>(done - now).count());
      swap_ms.push_back(std::chrono::duration<double, std::milli>(done - before_swap).count());
      cpu_ms.push_back(process_cpu_ms() - cpu0);
      app_ms.push_back(app.times().frame_ms);
      sim_ms.push_back(app.times().sim_ms);
      scene_ms.push_back(app.times().scene_ms);
      sb_ms.push_back(app.times().scene_build_ms);
      ui_ms.push_back(app.times().ui_ms);
      uib_ms.push_back(app.times().ui_build_ms);
      ++frames;
      idle = r.idle;
      // Edges of this frame are consumed; held state stays.
      ev.presses.clear();
      ev.chars.clear();
      ev.wheel = 0.0;
      if (r.quit) {
        code = r.exit_code;
        break;
      }
      if (win.max_frames >= 0 && frames >= win.max_frames) break;
    }
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    if (win.print_frame_times && !frame_ms.empty()) {
      // Skip the first frames (shader compilation, first uploads).
      auto report = [&](const char* what, const std::vector<double>& all) {
        std::vector<double> v(all.begin() + std::min<std::size_t>(10, all.size() - 1), all.end());
        std::sort(v.begin(), v.end());
        double sum = 0;
        for (double x : v) sum += x;
        std::printf("%-28s frames %zu  mean %.2f ms  median %.2f ms  p95 %.2f ms  max %.2f ms\n", what, v.size(),
                    sum / static_cast<double>(v.size()), v[v.size() / 2], v[v.size() * 95 / 100], v.back());
      };
      std::printf("%d drones, %dx%d px, sim time %.2f s, real-time factor %.2f\n", app.simulation().num_agents(),
                  app.times().frame_ms >= 0 ? last_fw : 0, last_fh, app.simulation().time(), app.real_time_factor());
      report("whole frame (incl. swap)", frame_ms);
      report("  of which the buffer swap", swap_ms);
      report("process CPU (all threads)", cpu_ms);
      report("GuiApp::frame (CPU)", app_ms);
      report("  of which sim stepping", sim_ms);
      report("  of which scene + 3-D draw", scene_ms);
      report("    of which the draw list", sb_ms);
      report("  of which ImGui panels", ui_ms);
      report("    of which building them", uib_ms);
    }
    app.shutdown();
  }
  glfwDestroyWindow(w);
  glfwTerminate();
  return code;
}

int run_viewer_window(const ViewerAppOptions& app_opt_in, const WindowOptions& win, Error& err) {
  err.clear();
  GLFWwindow* w = open_window(win, "derg — DDS swarm viewer", err);
  if (!w) return 1;
  ViewerAppOptions app_opt = app_opt_in;
  float sx = 1.0f, sy = 1.0f;
  glfwGetWindowContentScale(w, &sx, &sy);
  if (app_opt.ui_scale == 1.0 && sx > 1.0f) app_opt.ui_scale = sx;  // HiDPI
  {
    ViewerApp app;
    if ((err = app.init(app_opt))) {
      glfwDestroyWindow(w);
      glfwTerminate();
      return 1;
    }
    Collector col;
    glfwSetWindowUserPointer(w, &col);
    glfwSetKeyCallback(w, on_key);
    glfwSetMouseButtonCallback(w, on_button);
    glfwSetScrollCallback(w, on_scroll);
    glfwSetCursorPosCallback(w, on_cursor);
    glfwSetCursorEnterCallback(w, on_leave);
    auto last = std::chrono::steady_clock::now();
    long frames = 0;
    g_stop = 0;
    auto old_int = std::signal(SIGINT, on_signal);
    auto old_term = std::signal(SIGTERM, on_signal);
    // The swarm moves whether or not there is input: a frame at the display rate, always.
    while (!glfwWindowShouldClose(w) && !g_stop) {
      if (glfwGetWindowAttrib(w, GLFW_ICONIFIED)) {
        glfwWaitEventsTimeout(0.5);
        last = std::chrono::steady_clock::now();
        continue;
      }
      glfwPollEvents();
      teleop::InputEvents& ev = col.ev;
      const auto now = std::chrono::steady_clock::now();
      ev.dt = std::chrono::duration<double>(now - last).count();
      last = now;
      int fw = 0, fh = 0, ww = 0, wh = 0;
      glfwGetFramebufferSize(w, &fw, &fh);
      glfwGetWindowSize(w, &ww, &wh);
      if (fw <= 0 || fh <= 0) continue;
      const double kx = ww > 0 ? static_cast<double>(fw) / ww : 1.0;
      const double ky = wh > 0 ? static_cast<double>(fh) / wh : 1.0;
      ev.mouse_x = col.cursor_x >= 0 ? col.cursor_x * kx : -1.0;
      ev.mouse_y = col.cursor_y >= 0 ? col.cursor_y * ky : -1.0;
      ev.shift = ev.down(teleop::kKeyLeftShift) || ev.down(teleop::kKeyRightShift);
      ev.ctrl = ev.down(teleop::kKeyLeftControl) || ev.down(teleop::kKeyRightControl);
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, fw, fh);
      app.frame(ev, fw, fh);
      glfwSwapBuffers(w);
      ++frames;
      ev.presses.clear();
      ev.chars.clear();
      ev.wheel = 0.0;
      if (win.max_frames >= 0 && frames >= win.max_frames) break;
      if (!win.vsync) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    if (win.print_frame_times) std::printf("%s\n", app.status_line().c_str());
    app.shutdown();
  }
  glfwDestroyWindow(w);
  glfwTerminate();
  return 0;
}

}  // namespace derg::gui
