// derg bench: how the cost of one simulation step grows with the swarm.
// For each swarm size, DSM type and thread count it times whole Simulation::step() calls at the
// default rates (governor and controller 500 Hz, physics 1 kHz) after a warm-up, and reports the
// median of several repetitions. In the same run it times the same swarm with the naive O(N²)
// neighbour loop and in direct mode (no governor), so the governor's own cost is a ratio.
#include "app/bench_options.h"
#include "app/commands.h"
#include "core/sim/simulation.h"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace derg::app {

namespace {

struct BenchOptions {
  std::vector<int> agents{4, 16, 64, 256, 1024, 4096, 16384};
  std::vector<governor::DsmType> dsms{governor::DsmType::Lyapunov, governor::DsmType::OptimalLyapunov,
                                      governor::DsmType::Trajectory};
  std::vector<int> threads{1, 2};
  int reps = 5;               // repetitions; the median is reported
  double rep_seconds = 0.25;  // wall time aimed at per repetition
  double warmup = 0.0;        // simulated seconds flown before timing (0: a few steps only), s; valid [0, 60]
  int naive_max = 4096;       // largest swarm timed with the O(N²) neighbour loop
  governor::Protocol protocol = governor::Protocol::Spheres;  // exchange protocol of every run
  bool json = false;
};

struct Row {
  int agents = 0;
  std::string dsm;
  int threads = 1;
  double us_per_step = 0, us_per_agent = 0, realtime_factor = 0;
  double naive_ratio = 0;   // naive O(N²) neighbour loop time / grid time (0: not measured)
  double direct_ratio = 0;  // this time / direct-mode time
  double rss_mib = 0;       // resident memory after the run, MiB
};

// A realistic room density: agents on a 0.6 m lattice in two layers (0.9 m and 1.7 m), room
// scaled to fit; each target 0.4 m away in a direction that differs per agent, so governors,
// fields and neighbours are all active.
sim::SimConfig swarm(int n, governor::DsmType dsm, governor::Protocol protocol, bool governor_on, bool naive) {
  sim::SimConfig c;
  c.use_governor = governor_on;
  c.governor.dsm = dsm;
  c.governor.protocol = protocol;
  c.brute_force_neighbours = naive;
  const int per_layer = (n + 1) / 2;
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(per_layer))));
  const double h = 0.6, span = h * (side - 1);
  c.world.room.min = Vec3(-span / 2 - 0.8, -span / 2 - 0.8, 0.0);
  c.world.room.max = Vec3(span / 2 + 0.8, span / 2 + 0.8, 2.6);
  for (int i = 0; i < n; ++i) {
    sim::AgentSetup a;
    const int k = i % per_layer, layer = i / per_layer;
    a.p0 = Vec3(-span / 2 + h * (k % side), -span / 2 + h * (k / side), layer == 0 ? 0.9 : 1.7);
    c.agents.push_back(a);
  }
  return c;
}

void set_targets(sim::Simulation& s) {
  for (int i = 0; i < s.num_agents(); ++i) {
    const double a = 2.399963 * i;  // golden angle: directions spread evenly
    s.set_target(i, s.states()[i].p + 0.4 * Vec3(std::cos(a), std::sin(a), 0.25 * std::sin(3 * a)));
  }
}

double rss_mib() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  long pages = 0, resident = 0;
  const int got = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  return got == 2 ? resident * 4096.0 / (1024.0 * 1024.0) : 0.0;
}

// Median wall time of one step, µs.
double time_steps(sim::Simulation& s, const BenchOptions& o) {
  using clock = std::chrono::steady_clock;
  // Optional flight before timing: references spread and neighbour sets grow as agents move.
  s.run_until(o.warmup);
  // Warm-up: caches, first-touch pages, the governor's start-up transient.
  auto t0 = clock::now();
  int warm = 0;
  while (warm < 3 || (warm < 50 && std::chrono::duration<double>(clock::now() - t0).count() < 0.1)) {
    s.step();
    ++warm;
  }
  const double one = std::chrono::duration<double>(clock::now() - t0).count() / warm;
  const int steps = std::clamp(static_cast<int>(o.rep_seconds / std::max(one, 1e-9)), 2, 2000);
  std::vector<double> per;
  for (int r = 0; r < o.reps; ++r) {
    t0 = clock::now();
    for (int k = 0; k < steps; ++k) s.step();
    per.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count() / steps);
  }
  std::nth_element(per.begin(), per.begin() + per.size() / 2, per.end());
  return per[per.size() / 2];
}

double time_config(int n, governor::DsmType dsm, bool gov, bool naive, int threads, const BenchOptions& o) {
  omp_set_num_threads(threads);
  sim::Simulation s(swarm(n, dsm, o.protocol, gov, naive));
  set_targets(s);
  return time_steps(s, o);
}

void usage(std::FILE* f) {
  std::fprintf(f,
               "usage: derg bench [--agents N[,N...]] [--dsm lyapunov|optimal_lyapunov|trajectory|invariance|all]\n"
               "                  [--protocol spheres|tubes] [--threads T[,T...]] [--reps R]\n"
               "                  [--rep-seconds S] [--warmup S] [--naive-max N] [--json]\n"
               "Times Simulation::step() (governor 500 Hz, physics 1 kHz) per swarm size, DSM type and\n"
               "thread count; median of R repetitions after a warm-up. Also: ratio to the naive O(N^2)\n"
               "neighbour loop (sizes <= --naive-max, default 4096) and to direct mode (no governor).\n"
               "Defaults: --agents 4,16,64,256,1024,4096,16384 --dsm all --protocol spheres --threads 1,2\n"
               "--reps 5 --warmup 0. --warmup S first flies S simulated seconds untimed (agents moving,\n"
               "larger neighbour sets: the cost in steady flight). Swarm: a 0.6 m lattice in two layers\n"
               "(0.9 m, 1.7 m), targets 0.4 m away (--workload lattice, the default).\n"
               "derg bench --workload swap: the crowd benchmark (antipodal swaps; see its --help).\n"
               "derg bench --compare dmpc: D-ERG vs the priority-based D-MPC baseline (see its --help).\n");
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  // The D-ERG vs D-MPC comparison (cmd_bench_compare.cpp) and the crowd workload
  // (cmd_bench_swap.cpp) have their own options.
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--compare") == 0) return cmd_bench_compare(argc, argv);
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--workload") == 0) {
      if (i + 1 < argc && std::strcmp(argv[i + 1], "swap") == 0) return cmd_bench_swap(argc, argv);
      if (i + 1 < argc && std::strcmp(argv[i + 1], "lattice") == 0) break;
      std::fprintf(stderr, "derg bench: --workload expects lattice (the default) or swap, got '%s'\n",
                   i + 1 < argc ? argv[i + 1] : "nothing");
      return 2;
    }
  BenchOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](const char* opt) { return option_value(argc, argv, i, opt); };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--workload") {
      ++i;  // lattice (checked above)
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--agents" || a == "--threads") {
      const char* v = need(a.c_str());
      if (!v) return 2;
      if (!parse_int_list(v, 1000000, a == "--agents" ? o.agents : o.threads)) {
        std::fprintf(stderr, "derg bench: %s expects positive whole numbers separated by commas, got '%s'\n", a.c_str(),
                     v);
        return 2;
      }
    } else if (a == "--dsm") {
      const char* v = need("--dsm");
      if (!v || !parse_dsm_option(v, o.dsms)) return 2;
    } else if (a == "--protocol") {
      const char* v = need("--protocol");
      if (!v) return 2;
      const std::string p = v;
      if (p == "spheres") o.protocol = governor::Protocol::Spheres;
      else if (p == "tubes") o.protocol = governor::Protocol::Tubes;
      else {
        std::fprintf(stderr, "derg bench: --protocol expects spheres or tubes, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--reps" || a == "--naive-max") {
      const char* v = need(a.c_str());
      if (!v || !parse_whole_option(a.c_str(), v, a == "--reps" ? 1 : 0, 1000000, "a whole number",
                                    a == "--reps" ? o.reps : o.naive_max))
        return 2;
    } else if (a == "--warmup") {
      const char* v = need("--warmup");
      if (!v || !parse_number_option("--warmup", v, 0.0, 60.0, false, "simulated seconds in [0, 60]", o.warmup))
        return 2;
    } else if (a == "--rep-seconds") {
      const char* v = need("--rep-seconds");
      if (!v || !parse_number_option("--rep-seconds", v, 0.0, 60.0, true, "a number in (0, 60]", o.rep_seconds))
        return 2;
    } else {
      std::fprintf(stderr, "derg bench: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  const int max_threads = omp_get_num_procs();
  std::vector<Row> rows;
  if (!o.json)
    std::printf("%7s %-17s %3s %12s %10s %9s %10s %10s %9s\n", "agents", "dsm", "thr", "us/step", "us/agent",
                "x realtime", "naive/grid", "vs direct", "RSS MiB");
  for (int n : o.agents) {
    for (int t : o.threads) {
      if (t > max_threads && !o.json) std::fprintf(stderr, "note: %d threads on %d processors\n", t, max_threads);
      const double direct = time_config(n, governor::DsmType::Lyapunov, false, false, t, o);
      for (governor::DsmType dsm : o.dsms) {
        Row r;
        r.agents = n;
        r.dsm = governor::kDsmTypeNames[static_cast<int>(dsm)];
        r.threads = t;
        r.us_per_step = time_config(n, dsm, true, false, t, o);
        r.us_per_agent = r.us_per_step / n;
        r.realtime_factor = 2000.0 / r.us_per_step;  // one step is 2 ms of simulated time
        r.direct_ratio = r.us_per_step / direct;
        if (n <= o.naive_max && dsm == governor::DsmType::Lyapunov)
          r.naive_ratio = time_config(n, dsm, true, true, t, o) / r.us_per_step;
        r.rss_mib = rss_mib();
        rows.push_back(r);
        if (!o.json) {
          char naive[16] = "-";
          if (r.naive_ratio > 0) std::snprintf(naive, sizeof naive, "%.2f", r.naive_ratio);
          std::printf("%7d %-17s %3d %12.1f %10.3f %9.2f %10s %10.2f %9.0f\n", r.agents, r.dsm.c_str(), r.threads,
                      r.us_per_step, r.us_per_agent, r.realtime_factor, naive, r.direct_ratio, r.rss_mib);
          std::fflush(stdout);
        }
      }
    }
  }
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double peak_mib = ru.ru_maxrss / 1024.0;
  if (o.json) {
    std::printf("[\n");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& r = rows[k];
      std::printf(
          "  {\"agents\": %d, \"dsm\": \"%s\", \"protocol\": \"%s\", \"threads\": %d, \"us_per_step\": %.3f, "
          "\"us_per_agent\": %.4f, \"realtime_factor\": %.4f, \"naive_over_grid\": %s, "
          "\"governor_over_direct\": %.4f, \"rss_mib\": %.1f, \"peak_rss_mib\": %.1f}%s\n",
          r.agents, r.dsm.c_str(), governor::kProtocolNames[static_cast<int>(o.protocol)], r.threads, r.us_per_step,
          r.us_per_agent, r.realtime_factor, r.naive_ratio > 0 ? std::to_string(r.naive_ratio).c_str() : "null",
          r.direct_ratio, r.rss_mib, peak_mib, k + 1 < rows.size() ? "," : "");
    }
    std::printf("]\n");
  } else {
    std::printf("peak resident memory: %.0f MiB\n", peak_mib);
  }
  return 0;
}

}  // namespace derg::app
