// derg soak [SCENARIO] [options]: long flight with the scenario's script looping and seeded random
// drags; reports non-finite states, the quaternion norm error, violations and the resident set
// size (core/scenario/soak.h). Exit codes: 0 clean, 1 run error, 2 invalid scenario or usage,
// 3 a check failed (non-finite state, violation, |‖q‖ − 1| > 1e-9).
#include "app/commands.h"

#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/scenario/loader.h"
#include "core/scenario/soak.h"

namespace derg::app {

namespace {

void soak_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: derg soak [SCENARIO.yaml] [options]\n"
               "Flies a scenario (default: the embedded default) for a long time with its target\n"
               "script repeating and seeded random drags of one target at a time through walls and\n"
               "neighbours; checks states stay finite, quaternions unit, no violation, memory flat.\n\n"
               "options:\n"
               "  --duration S     simulated time, s (default 3600)\n"
               "  --seed K         seed of the drags (default 1)\n"
               "  --drag-gap S     mean pause between drags, s (default 2)\n"
               "  --quiet          no progress bar\n"
               "exit: 0 clean, 1 run error, 2 invalid scenario or usage, 3 a check failed\n");
}

}  // namespace

int cmd_soak(int argc, char** argv) {
  std::string scenario_path;
  bool quiet = false;
  scenario::SoakOptions so;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto number = [&](const char* name, double& out) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "derg soak: %s needs a value\n", name);
        return false;
      }
      const char* s = argv[++i];
      char* end = nullptr;
      out = std::strtod(s, &end);
      if (!end || *end != '\0' || end == s) {
        std::fprintf(stderr, "derg soak: %s expects a number, got '%s'\n", name, s);
        return false;
      }
      return true;
    };
    double v = 0.0;
    if (a == "--help" || a == "-h") {
      soak_usage(stdout);
      return 0;
    } else if (a == "--duration") {
      if (!number("--duration", so.duration)) return 2;
    } else if (a == "--drag-gap") {
      if (!number("--drag-gap", so.drag_gap)) return 2;
    } else if (a == "--seed") {
      if (!number("--seed", v)) return 2;
      if (!(v >= 0.0 && v < 9e15) || v != static_cast<double>(static_cast<std::uint64_t>(v))) {
        std::fprintf(stderr, "derg soak: --seed expects a non-negative integer\n");
        return 2;
      }
      so.seed = static_cast<std::uint64_t>(v);
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "derg soak: unknown option '%s'\n\n", a.c_str());
      soak_usage(stderr);
      return 2;
    } else if (scenario_path.empty()) {
      scenario_path = a;
    } else {
      std::fprintf(stderr, "derg soak: more than one scenario given\n");
      return 2;
    }
  }
  Error err;
  const scenario::Scenario sc =
      scenario_path.empty() ? scenario::load_default_scenario(err) : scenario::load_scenario(scenario_path, err);
  if (!err.ok()) {
    std::fprintf(stderr, "%s\n", err.str().c_str());
    return 2;
  }
  so.warmup = std::min(30.0, 0.25 * so.duration);
  const bool tty = !quiet && isatty(STDERR_FILENO);
  if (tty) {
    so.progress = [](double f) {
      const int w = 40;
      std::string bar(static_cast<std::size_t>(f * w + 0.5), '#');
      bar.resize(w, '.');
      std::fprintf(stderr, "\r[%s] %3d%%", bar.c_str(), static_cast<int>(f * 100.0 + 0.5));
      std::fflush(stderr);
    };
  }
  scenario::SoakResult r;
  const Error serr = scenario::run_soak(sc, so, r);
  if (tty) std::fprintf(stderr, "\n");
  if (serr) {
    std::fprintf(stderr, "derg soak: %s\n", serr.message.c_str());
    return serr.message.find("must be") != std::string::npos ? 2 : 1;
  }
  std::printf("%s", scenario::soak_summary_text(r).c_str());
  return (r.nan_states > 0 || r.violations > 0 || r.max_quat_error > 1e-9) ? 3 : 0;
}

}  // namespace derg::app
