// derg falsify SCENARIO [options]: searches operator inputs that bring the swarm closest to (or
// into) a collision or a wall, and writes the worst case as an input file that `derg run
// SCENARIO --inputs FILE` replays (core/scenario/falsify.h, docs/scenario-format.md "Falsifier").
// Exit codes: 0 no violation found, 1 run or output error, 2 invalid scenario or usage,
// 3 a violation (negative margin) found.
#include "app/commands.h"

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/scenario/falsify.h"
#include "core/scenario/loader.h"

namespace derg::app {

namespace {

void falsify_usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: derg falsify SCENARIO.yaml [options]\n"
      "Searches operator inputs (target jumps, drags through walls, obstacles and neighbours,\n"
      "swaps, their timing) that minimise the smallest safety margin of the run:\n"
      "min(pair distance - 2R, body clearance to walls and obstacles). Random restarts plus a\n"
      "local search; the worst case found is written as an input file that\n"
      "'derg run SCENARIO --inputs FILE' replays bit for bit.\n\n"
      "options:\n"
      "  --budget-evals N      candidate runs (default 200; 0: no limit, needs --budget-seconds)\n"
      "  --budget-seconds S    wall-time budget, s (default: none)\n"
      "  --seed K              seed of the search (default 1)\n"
      "  --duration S          simulated time of each candidate run, s (default: the scenario's);\n"
      "                        the worst case is then flown once more over the whole scenario\n"
      "  --out FILE            input file of the worst case (default ./falsify-inputs.csv)\n"
      "  --dsm NAME            lyapunov | optimal_lyapunov | trajectory | invariance (set at t = 0 in the file)\n"
      "  --protocol NAME       spheres | tubes (set at t = 0 in the file)\n"
      "  --governor on|off     off: direct mode (set at t = 0 in the file)\n"
      "  --moves N             operator moves per candidate, [1, 100] (default 6)\n"
      "  --vary-seed           also search the scenario's seed (its noise and loss\n"
      "                        realisation); the replay then needs derg run --seed K\n"
      "  --batch N             candidates per generation (default 8; results depend on it)\n"
      "  --threads N           OpenMP threads over candidates (default: all; results do not\n"
      "                        depend on it with an evaluation budget)\n"
      "  --quiet               no progress bar and no summary\n"
      "exit: 0 no violation found, 1 run/output error, 2 invalid scenario or usage, 3 violation found\n");
}

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end && *end == '\0' && end != s;
}
bool parse_int(const char* s, long long& out) {
  char* end = nullptr;
  out = std::strtoll(s, &end, 10);
  return end && *end == '\0' && end != s;
}

}  // namespace

int cmd_falsify(int argc, char** argv) {
  std::string scenario_path, out_path = "falsify-inputs.csv";
  bool quiet = false;
  scenario::FalsifyOptions fo;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "derg falsify: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++i];
    };
    auto integer = [&](const char* name, long long lo, long long hi, long long& v) {
      const char* s = value(name);
      if (!s) return false;
      if (!parse_int(s, v) || v < lo || v > hi) {
        std::fprintf(stderr, "derg falsify: %s expects an integer in [%lld, %lld], got '%s'\n", name, lo, hi, s);
        return false;
      }
      return true;
    };
    long long iv = 0;
    if (a == "--help" || a == "-h") {
      falsify_usage(stdout);
      return 0;
    } else if (a == "--budget-evals") {
      if (!integer("--budget-evals", 0, 100000000, iv)) return 2;
      fo.budget_evals = static_cast<int>(iv);
    } else if (a == "--budget-seconds") {
      const char* v = value("--budget-seconds");
      if (!v) return 2;
      if (!parse_double(v, fo.budget_seconds) || !(fo.budget_seconds >= 0.0 && fo.budget_seconds <= 1e7)) {
        std::fprintf(stderr, "derg falsify: --budget-seconds expects seconds in [0, 1e7], got '%s'\n", v);
        return 2;
      }
    } else if (a == "--seed") {
      if (!integer("--seed", 0, 0x7fffffffffffffffLL, iv)) return 2;
      fo.seed = static_cast<std::uint64_t>(iv);
    } else if (a == "--duration") {
      const char* v = value("--duration");
      if (!v) return 2;
      if (!parse_double(v, fo.duration) || !(fo.duration > 0.0)) {
        std::fprintf(stderr, "derg falsify: --duration expects seconds > 0, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--out") {
      const char* v = value("--out");
      if (!v) return 2;
      out_path = v;
    } else if (a == "--dsm") {
      const char* v = value("--dsm");
      if (!v) return 2;
      fo.dsm = v;
    } else if (a == "--protocol") {
      const char* v = value("--protocol");
      if (!v) return 2;
      fo.protocol = v;
    } else if (a == "--governor") {
      const char* v = value("--governor");
      if (!v) return 2;
      const std::string s = v;
      if (s != "on" && s != "off") {
        std::fprintf(stderr, "derg falsify: --governor expects on or off, got '%s'\n", v);
        return 2;
      }
      fo.governor = s == "on" ? 1 : 0;
    } else if (a == "--moves") {
      if (!integer("--moves", 1, 100, iv)) return 2;
      fo.max_moves = static_cast<int>(iv);
    } else if (a == "--batch") {
      if (!integer("--batch", 1, 4096, iv)) return 2;
      fo.batch = static_cast<int>(iv);
    } else if (a == "--threads") {
      if (!integer("--threads", 1, 1024, iv)) return 2;
      fo.threads = static_cast<int>(iv);
    } else if (a == "--vary-seed") {
      fo.vary_seed = true;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "derg falsify: unknown option '%s'\n\n", a.c_str());
      falsify_usage(stderr);
      return 2;
    } else if (scenario_path.empty()) {
      scenario_path = a;
    } else {
      std::fprintf(stderr, "derg falsify: more than one scenario given ('%s' and '%s')\n", scenario_path.c_str(),
                   a.c_str());
      return 2;
    }
  }
  if (scenario_path.empty()) {
    std::fprintf(stderr, "derg falsify: no scenario given\n\n");
    falsify_usage(stderr);
    return 2;
  }
  Error err;
  const scenario::Scenario sc = scenario::load_scenario(scenario_path, err);
  if (!err.ok()) {
    std::fprintf(stderr, "%s\n", err.str().c_str());
    return 2;
  }
  if (const Error bad = scenario::validate_falsify_options(sc, fo)) {
    std::fprintf(stderr, "derg falsify: %s\n", bad.message.c_str());
    return 2;
  }
  // Progress bar on a terminal only (stderr).
  const bool tty = !quiet && isatty(STDERR_FILENO);
  if (tty) {
    fo.progress = [](const scenario::FalsifyProgress& p) {
      const int w = 40;
      const int filled = static_cast<int>(p.fraction * w + 0.5);
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(w, '.');
      std::fprintf(stderr, "\r[%s] %3d%%  %d runs  best margin %.4f m ", bar.c_str(),
                   static_cast<int>(p.fraction * 100.0 + 0.5), p.evaluations, p.best_margin);
      std::fflush(stderr);
    };
  }
  scenario::FalsifyResult res;
  const Error ferr = scenario::falsify(sc, fo, res);
  if (tty) std::fprintf(stderr, "\n");
  if (ferr) {
    std::fprintf(stderr, "derg falsify: %s\n", ferr.message.c_str());
    return 1;
  }
  if (const Error werr = scenario::write_falsify_inputs(out_path, sc, res)) {
    std::fprintf(stderr, "derg falsify: %s\n", werr.message.c_str());
    return 1;
  }
  if (!quiet) {
    std::printf("%s", scenario::falsify_summary_text(sc, res).c_str());
    const std::string seed_opt = res.seed != sc.sim.seed ? " --seed " + std::to_string(res.seed) : "";
    std::printf("  written: %s   replay: derg run %s --inputs %s%s\n", out_path.c_str(), scenario_path.c_str(),
                out_path.c_str(), seed_opt.c_str());
  }
  return res.best.value < 0.0 ? 3 : 0;
}

}  // namespace derg::app
