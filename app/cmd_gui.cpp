// derg gui [SCENARIO] [options]: the interactive teleoperation window (ui/gui). `derg` with no
// argument opens it on the embedded default scenario when a display is present. derg gui --dds:
// the window as a viewer and teleop client of a DDS swarm (docs/dds.md "The GUI as a viewer").
#include "app/commands.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/dds/swarm_viewer.h"

#ifdef DERG_HAVE_GUI
#include "ui/gui/glfw_window.h"
#include "ui/gui/lessons.h"
#endif

namespace derg::app {

namespace {

void gui_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: derg gui [SCENARIO] [options]\n"
               "  SCENARIO              scenario YAML (default: the embedded four-drone room)\n"
               "  --lesson N            open lesson N of the Lessons menu (1 = the first)\n"
               "  --script FILE         play an event script (tests/demos; see teleop/event_script.h)\n"
               "  --gamepad FILE        gamepad mapping (default: assets/gamepad.yaml)\n"
               "  --size WxH            window size (default 1280x800)\n"
               "  --frames N            quit after N frames\n"
               "  --no-vsync            do not wait for the display (frame-time measurements)\n"
               "  --frame-times         print frame-time statistics on exit\n"
               "  --msaa N              multisample the window N times (default 4; 0 is fastest in software GL)\n"
               "  --config-dir DIR      settings and imgui.ini (default $XDG_CONFIG_HOME/derg)\n"
               "  --no-persist          do not read or write settings\n"
               "Press F1 in the window for every control.\n\n"
               "usage: derg gui --dds [SCENARIO] [--domain N] [--run R] [--stale S] [window options]\n"
               "  The window as a viewer and teleop client of a running DDS swarm (derg swarm SCENARIO --dds\n"
               "  --free-running [--until-stopped], started anywhere on this machine; docs/dds.md \"The GUI as\n"
               "  a viewer\"): the agents' states, references, targets, spheres or tubes and DSM margins from\n"
               "  their topics; dragging a drone or its target publishes the target (free-running agents\n"
               "  take it). No timeline, governor edits, lessons or take-off/land/stop: those act on an\n"
               "  in-process simulation. Closing the window leaves the swarm flying.\n"
               "  SCENARIO              the swarm's scenario (agents, room); default: the embedded one\n"
               "  --domain N            DDS domain id, [0, 230] (default 37, as derg swarm)\n"
               "  --run R               follow run R only (default: the run of the first agent heard)\n"
               "  --stale S             an agent without a state for S s is shown lost (default 0.5)\n"
               "  --size, --frames, --no-vsync, --msaa as above; --frame-times prints the last status line\n");
}

}  // namespace

#ifdef DERG_HAVE_GUI
int cmd_gui(int argc, char** argv) {
  gui::GuiOptions opt;
  gui::WindowOptions win;
  int lesson = 0;
  bool dds = false;
  gui::ViewerAppOptions vopt;
  std::string gui_only;  // an option of the in-process GUI given (refused with --dds)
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
    } else if (a == "--dds") {
      dds = true;
    } else if (a == "--domain" || a == "--run" || a == "--stale") {
      const char* v = value(a == "--stale" ? "seconds" : "a number");
      if (!v) return 2;
      char* end = nullptr;
      if (a == "--domain") {
        const long d = std::strtol(v, &end, 10);
        if (end == v || *end != '\0' || d < 0 || d > dds::kMaxDomain) {
          std::fprintf(stderr, "derg gui: --domain expects an integer in [0, %d]\n", dds::kMaxDomain);
          return 2;
        }
        vopt.dds.domain = static_cast<int>(d);
      } else if (a == "--run") {
        const unsigned long long r = std::strtoull(v, &end, 10);
        if (end == v || *end != '\0' || *v == '-' || r == 0 || r == ~0ull) {
          std::fprintf(stderr, "derg gui: --run expects an integer in [1, 2^64 - 2]\n");
          return 2;
        }
        vopt.dds.run = r;
      } else {
        const double t = std::strtod(v, &end);
        if (end == v || *end != '\0' || !(t > 0.0 && t <= 3600.0)) {
          std::fprintf(stderr, "derg gui: --stale expects seconds in (0, 3600]\n");
          return 2;
        }
        vopt.dds.stale_after = t;
      }
    } else if (a == "--script") {
      const char* v = value("a file");
      if (!v) return 2;
      opt.script = v;
      gui_only = a;
    } else if (a == "--gamepad") {
      const char* v = value("a file");
      if (!v) return 2;
      opt.gamepad_mapping = v;
      gui_only = a;
    } else if (a == "--config-dir") {
      const char* v = value("a directory");
      if (!v) return 2;
      opt.config_dir = v;
      gui_only = a;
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
      const int n_lessons = static_cast<int>(gui::lessons().size());
      const char* v = value("a lesson number");
      if (!v) return 2;
      lesson = std::atoi(v);
      if (lesson < 1 || lesson > n_lessons) {
        std::fprintf(stderr, "derg gui: --lesson expects 1 to %d\n", n_lessons);
        return 2;
      }
      gui_only = a;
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
  if (dds) {
    if (!gui_only.empty()) {
      std::fprintf(stderr, "derg gui: %s is not available with --dds (the viewer runs no simulation)\n",
                   gui_only.c_str());
      return 2;
    }
    vopt.scenario = opt.scenario;
    Error err;
    const int rc = gui::run_viewer_window(vopt, win, err);
    if (err) std::fprintf(stderr, "derg gui --dds: %s\n", err.message.c_str());
    return rc;
  }
  if (vopt.dds.domain != dds::kDefaultDomain || vopt.dds.run != 0 || vopt.dds.stale_after != dds::kDefaultStaleAfter) {
    std::fprintf(stderr, "derg gui: --domain, --run and --stale need --dds\n");
    return 2;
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
