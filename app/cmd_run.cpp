// derg run [SCENARIO] [options]: headless replay of a scenario (docs/scenario-format.md).
// Writes OUT/log.csv and OUT/summary.json (temporary names, renamed at the end); nothing is
// written when the scenario or an option is invalid. Exit codes: 0 ok, 1 run or output error,
// 2 invalid scenario or usage, 3 violations with --fail-on-violation.
#include "app/commands.h"

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"

#ifdef DERG_HAVE_RENDER
#include "ui/render/frame_output.h"
#endif

namespace derg::app {

namespace {

void run_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: derg run [SCENARIO.yaml] [options]\n"
               "Runs a scenario headless, faster than real time. Without SCENARIO: the embedded\n"
               "default scenario (four Crazyflies, infeasible targets).\n\n"
               "options:\n"
               "  --out DIR             output folder for log.csv and summary.json (default ./derg-out)\n"
               "  --inputs FILE         replay recorded operator commands: targets, governor changes,\n"
               "                        land, emergency stop, arm (CSV, docs/scenario-format.md)\n"
               "  --no-script           ignore the scenario's target script and take-off targets\n"
               "  --record-inputs FILE  record every applied command to FILE\n"
               "  --duration S          override the scenario's duration, s, (0, 3600]\n"
               "  --seed K              override the scenario's seed (noise and loss realisation)\n"
               "  --fail-on-violation   exit with code 3 if any safety violation occurred\n"
               "  --frames DIR          write PNG frames to DIR (needs the EGL renderer)\n"
               "  --video FILE.mp4      write a video through ffmpeg (needs the EGL renderer)\n"
               "  --fps N               frame rate of --frames/--video, frames/s (default 30)\n"
               "  --size WxH            frame size in pixels (default 1280x720)\n"
               "  --quiet               no progress bar and no summary on stdout\n"
               "exit: 0 ok, 1 run/output error, 2 invalid scenario or usage, 3 violation (--fail-on-violation)\n");
}

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end && *end == '\0' && end != s;
}

}  // namespace

int cmd_run(int argc, char** argv) {
  std::string scenario_path, out_dir = "derg-out", inputs_path, record_path, frames_dir, video;
  bool fail_on_violation = false, no_script = false, quiet = false;
  double fps = 30.0, duration = 0.0;
  long long seed = -1;
  int width = 1280, height = 720;
  // Options.
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "derg run: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      run_usage(stdout);
      return 0;
    } else if (a == "--out") {
      const char* v = value("--out");
      if (!v) return 2;
      out_dir = v;
    } else if (a == "--inputs") {
      const char* v = value("--inputs");
      if (!v) return 2;
      inputs_path = v;
    } else if (a == "--record-inputs") {
      const char* v = value("--record-inputs");
      if (!v) return 2;
      record_path = v;
    } else if (a == "--frames") {
      const char* v = value("--frames");
      if (!v) return 2;
      frames_dir = v;
    } else if (a == "--video") {
      const char* v = value("--video");
      if (!v) return 2;
      video = v;
    } else if (a == "--fps") {
      const char* v = value("--fps");
      if (!v) return 2;
      if (!parse_double(v, fps) || !(fps > 0.0 && fps <= 240.0)) {
        std::fprintf(stderr, "derg run: --fps expects a number in (0, 240], got '%s'\n", v);
        return 2;
      }
    } else if (a == "--duration") {
      const char* v = value("--duration");
      if (!v) return 2;
      if (!parse_double(v, duration) || !(duration > 0.0 && duration <= scenario::kMaxDuration)) {
        std::fprintf(stderr, "derg run: --duration expects seconds in (0, 3600], got '%s'\n", v);
        return 2;
      }
    } else if (a == "--seed") {
      const char* v = value("--seed");
      if (!v) return 2;
      char* end = nullptr;
      seed = std::strtoll(v, &end, 10);
      if (!end || *end != '\0' || end == v || seed < 0) {
        std::fprintf(stderr, "derg run: --seed expects a non-negative integer, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--size") {
      const char* v = value("--size");
      if (!v) return 2;
      char x = 0;
      char rest = 0;
      if (std::sscanf(v, "%d%c%d%c", &width, &x, &height, &rest) != 3 || (x != 'x' && x != 'X') || width < 16 ||
          height < 16 || width > 8192 || height > 8192) {
        std::fprintf(stderr, "derg run: --size expects WxH with 16 ≤ W, H ≤ 8192, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--fail-on-violation") {
      fail_on_violation = true;
    } else if (a == "--no-script") {
      no_script = true;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "derg run: unknown option '%s'\n\n", a.c_str());
      run_usage(stderr);
      return 2;
    } else if (scenario_path.empty()) {
      scenario_path = a;
    } else {
      std::fprintf(stderr, "derg run: more than one scenario given ('%s' and '%s')\n", scenario_path.c_str(),
                   a.c_str());
      return 2;
    }
  }

  // Scenario: a file or the embedded default. Invalid: report and write nothing.
  Error err;
  scenario::Scenario sc =
      scenario_path.empty() ? scenario::load_default_scenario(err) : scenario::load_scenario(scenario_path, err);
  if (!err.ok()) {
    std::fprintf(stderr, "%s\n", err.str().c_str());
    return 2;
  }
  if (duration > 0.0) sc.duration = duration;
  if (seed >= 0) sc.sim.seed = static_cast<std::uint64_t>(seed);
  scenario::RunOptions opts;
  opts.out_dir = out_dir;
  opts.use_script = !no_script;
  opts.record_inputs = record_path;
  if (!inputs_path.empty()) {
    opts.inputs = scenario::read_inputs(inputs_path, static_cast<int>(sc.sim.agents.size()), err);
    if (!err.ok()) {
      std::fprintf(stderr, "%s\n", err.str().c_str());
      return 2;
    }
  }

  // Frames and video through the EGL renderer.
#ifdef DERG_HAVE_RENDER
  std::unique_ptr<ui::FrameOutput> frames;
#endif
  if (!frames_dir.empty() || !video.empty()) {
#ifdef DERG_HAVE_RENDER
    ui::FrameOptions fo;
    fo.frames_dir = frames_dir;
    fo.video_path = video;
    fo.fps = fps;
    fo.width = width;
    fo.height = height;
    Error ferr;
    frames = ui::FrameOutput::open(fo, sc.sim, ferr);
    if (!frames) {
      std::fprintf(stderr, "derg run: cannot open frame output: %s\n", ferr.message.c_str());
      return 1;
    }
    opts.frame_fps = fps;
    opts.on_frame = [&frames](const sim::Simulation& s) { return frames->write(s); };
#else
    std::fprintf(stderr,
                 "derg run: --frames/--video need the EGL renderer, which this build does not have "
                 "(configure with DERG_BUILD_GUI=ON and the render library)\n");
    return 2;
#endif
  }

  // Progress bar on a terminal only.
  const bool tty = !quiet && isatty(STDOUT_FILENO);
  if (tty) {
    opts.progress = [](double f) {
      const int w = 40;
      const int filled = static_cast<int>(f * w + 0.5);
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(w, '.');
      std::printf("\r[%s] %3d%%", bar.c_str(), static_cast<int>(f * 100.0 + 0.5));
      std::fflush(stdout);
    };
  }

  scenario::RunSummary sum;
  const Error rerr = scenario::run_scenario(sc, opts, sum);
  if (tty) std::printf("\n");
#ifdef DERG_HAVE_RENDER
  if (frames) {
    const Error ferr = frames->close();
    if (ferr && rerr.ok()) {
      std::fprintf(stderr, "derg run: frame output: %s\n", ferr.message.c_str());
      return 1;
    }
  }
#endif
  if (rerr) {
    std::fprintf(stderr, "derg run: %s\n", rerr.message.c_str());
    return 1;
  }
  if (!quiet) {
    std::printf("%s", scenario::summary_text(sum).c_str());
    std::printf("  outputs: %s/log.csv, %s/summary.json\n", out_dir.c_str(), out_dir.c_str());
  }
  if (fail_on_violation && sum.violations > 0) {
    std::fprintf(stderr, "derg run: %llu safety violation(s)\n", static_cast<unsigned long long>(sum.violations));
    return 3;
  }
  return 0;
}

}  // namespace derg::app
