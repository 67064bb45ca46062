// derg gui [SCENARIO] [options]: the interactive teleoperation window (ui/gui). `derg` with no
// argument opens it on the embedded default scenario when a display is present.
#include "app/commands.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#ifdef DERG_HAVE_GUI
#include "ui/gui/glfw_window.h"
#endif

namespace derg::app {

namespace {

void gui_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: derg gui [SCENARIO] [options]\n"
               "  SCENARIO              scenario YAML (default: the embedded four-drone room)\n"
               "  --lesson N            open lesson N (1-6) of the Lessons menu\n"
               "  --script FILE         play an event script (tests/demos; see teleop/event_script.h)\n"
               "  --gamepad FILE        gamepad mapping (default: assets/gamepad.yaml)\n"
               "  --size WxH            window size (default 1280x800)\n"
               "  --frames N            quit after N frames\n"
               "  --no-vsync            do not wait for the display (frame-time measurements)\n"
               "  --frame-times         print frame-time statistics on exit\n"
               "  --msaa N              multisample the window N times (default 4; 0 is fastest in software GL)\n"
               "  --config-dir DIR      settings and imgui.ini (default $XDG_CONFIG_HOME/derg)\n"
               "  --no-persist          do not read or write settings\n"
               "Press F1 in the window for every control.\n");
}

}  // namespace

#ifdef DERG_HAVE_GUI
int cmd_gui(int argc, char** argv) {
  gui::GuiOptions opt;
  gui::WindowOptions win;
  int lesson = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "derg gui: %s needs %s\n", a.c_str(), what);
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      gui_usage(stdout);
      return 0;
    } else if (a == "--script") {
      const char* v = value("a file");
      if (!v) return 2;
      opt.script = v;
    } else if (a == "--gamepad") {
      const char* v = value("a file");
      if (!v) return 2;
      opt.gamepad_mapping = v;
    } else if (a == "--config-dir") {
      const char* v = value("a directory");
      if (!v) return 2;
      opt.config_dir = v;
    } else if (a == "--no-persist") {
      opt.persist = false;
    } else if (a == "--no-vsync") {
      win.vsync = false;
    } else if (a == "--msaa") {
      const char* v = value("a sample count");
      if (!v) return 2;
      win.samples = std::atoi(v);
      win.samples_explicit = true;
      if (win.samples < 0 || win.samples > 16) {
        std::fprintf(stderr, "derg gui: --msaa expects 0 to 16\n");
        return 2;
      }
    } else if (a == "--frame-times") {
      win.print_frame_times = true;
    } else if (a == "--size") {
      const char* v = value("WxH");
      if (!v || std::sscanf(v, "%dx%d", &win.width, &win.height) != 2 || win.width < 64 || win.height < 64 ||
          win.width > 16384 || win.height > 16384) {
        std::fprintf(stderr, "derg gui: --size expects WxH, e.g. 1280x800\n");
        return 2;
      }
    } else if (a == "--frames") {
      const char* v = value("a number");
      if (!v) return 2;
      win.max_frames = std::atol(v);
      if (win.max_frames <= 0) {
        std::fprintf(stderr, "derg gui: --frames expects a positive number\n");
        return 2;
      }
    } else if (a == "--lesson") {
      const char* v = value("a number 1-6");
      if (!v) return 2;
      lesson = std::atoi(v);
      if (lesson < 1 || lesson > 6) {
        std::fprintf(stderr, "derg gui: --lesson expects 1 to 6\n");
        return 2;
      }
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "derg gui: unknown option '%s'\n\n", a.c_str());
      gui_usage(stderr);
      return 2;
    } else if (opt.scenario.empty()) {
      opt.scenario = a;
    } else {
      std::fprintf(stderr, "derg gui: more than one scenario given ('%s')\n", a.c_str());
      return 2;
    }
  }
  opt.lesson = lesson - 1;
  Error err;
  const int rc = gui::run_window(opt, win, err);
  if (err) std::fprintf(stderr, "derg gui: %s\n", err.message.c_str());
  return rc;
}

bool gui_available() { return gui::display_available(); }
#else
int cmd_gui(int, char**) {
  std::fprintf(stderr,
               "derg gui: this build has no GUI (configure with -DDERG_BUILD_GUI=ON and GLFW, ImGui installed)\n");
  return 2;
}
bool gui_available() { return false; }
#endif

}  // namespace derg::app
