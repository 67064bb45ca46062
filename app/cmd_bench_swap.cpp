// derg bench --workload swap: the crowd benchmark. Every (N, layout, DSM, protocol) flies the
// antipodal swap (core/scenario/swap_workload.h) with full Crazyflie dynamics until every agent
// is within 0.1 m of its goal at once (the makespan) or the duration ends, and reports arrival,
// safety (violations, minimum separation), stalls and cost (governor time per agent update,
// real-time factor).
#include "app/bench_options.h"
#include "app/commands.h"
#include "core/governor/governor_settings.h"
#include "core/scenario/swap_workload.h"
#include "core/sim/simulation.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

namespace derg::app {

namespace {

constexpr double kArriveTol = 0.1;  // an agent has arrived within this distance of its goal, m

struct SwapOptions {
  std::vector<int> agents{8, 64, 512};
  std::vector<scenario::SwapLayout> layouts{scenario::SwapLayout::Sphere, scenario::SwapLayout::Room};
  std::vector<governor::DsmType> dsms{governor::DsmType::Lyapunov, governor::DsmType::OptimalLyapunov,
                                      governor::DsmType::Trajectory};
  std::vector<governor::Protocol> protocols{governor::Protocol::Spheres, governor::Protocol::Tubes};
  int threads = 2;
  double duration = 60.0;  // simulated seconds at most, s
  bool json = false;
  std::string write_scenario;                             // write the first configuration's scenario file here and stop
  std::vector<std::pair<std::string, std::string>> sets;  // --set NAME=VALUE governor overrides
};

// Applies one --set override from the governor settings table (core/governor/governor_settings.h);
// false when the name or value is not known. Ranges are checked when the run builds its model.
bool apply_set(governor::GovernorConfig& g, const std::string& name, const std::string& value) {
  const int k = governor::setting_index(name);
  if (k < 0) return false;
  const governor::Setting& st = governor::kSettings[static_cast<std::size_t>(k)];
  if (!st.set) return false;
  double x = 0.0;
  if (st.kind == governor::SettingKind::Enum) {
    int found = -1;
    for (int j = 0; j < st.n_names; ++j)
      if (value == st.names[j]) found = j;
    if (found < 0) return false;
    x = found;
  } else if (st.kind == governor::SettingKind::Bool) {
    if (value != "true" && value != "false") return false;
    x = value == "true" ? 1.0 : 0.0;
  } else {
    char* end = nullptr;
    x = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') return false;
  }
  st.set(g, x);
  return true;
}

struct SwapRow {
  int agents = 0;
  std::string layout, dsm, protocol;
  double makespan = -1.0;               // s (< 0: not all arrived within the duration)
  double arrived30 = 0, arrived60 = 0;  // fraction of agents within kArriveTol of the goal at 30 s / 60 s
  double sim_time = 0;                  // simulated time flown, s
  std::uint64_t violations = 0;
  double min_separation = 1e9;  // m
  double gov_us = 0;            // governor wall time per agent update, µs
  double rtf = 0;               // real-time factor (simulated / wall time)
  double stalled_max = 0;       // largest number of agents stalled at once
  double stall_time = 0;        // total agent-seconds spent stalled, s
};

int arrived(const sim::Simulation& s, const std::vector<Vec3>& goals) {
  int k = 0;
  for (int i = 0; i < s.num_agents(); ++i) k += (s.states()[i].p - goals[i]).norm() <= kArriveTol;
  return k;
}

// One run; on an invalid configuration (e.g. from --set) an empty row and `err`.
SwapRow run_one(const scenario::SwapSpec& spec, const SwapOptions& o, Error& err) {
  using clock = std::chrono::steady_clock;
  scenario::SwapWorkload w = scenario::make_swap(spec);
  for (const auto& [k, v] : o.sets) apply_set(w.sim.governor, k, v);
  omp_set_num_threads(o.threads);
  const std::unique_ptr<sim::Simulation> sp = sim::Simulation::create(w.sim, err);
  if (!sp) return {};
  sim::Simulation& s = *sp;
  for (int i = 0; i < s.num_agents(); ++i) s.set_target(i, w.goals[i]);
  SwapRow row;
  row.agents = s.num_agents();
  row.layout = scenario::kSwapLayoutNames[static_cast<int>(spec.layout)];
  row.dsm = governor::kDsmTypeNames[static_cast<int>(spec.dsm)];
  row.protocol = governor::kProtocolNames[static_cast<int>(spec.protocol)];
  const double n = s.num_agents();
  double gov_sum = 0;
  std::uint64_t steps = 0;
  bool done30 = false, done60 = false;
  const auto t0 = clock::now();
  while (s.time() < o.duration - 1e-9) {
    s.step();
    ++steps;
    const sim::StepRecord& rec = s.record();
    row.min_separation = std::min(row.min_separation, rec.min_separation);
    int stalled = 0;
    for (const sim::AgentRecord& a : rec.agents) {
      gov_sum += a.gov_seconds;
      stalled += a.stalled;
    }
    row.stalled_max = std::max(row.stalled_max, static_cast<double>(stalled));
    row.stall_time += stalled * (1.0 / w.sim.control_rate);
    if (!done30 && s.time() >= 30.0 - 1e-9) {
      row.arrived30 = arrived(s, w.goals) / n;
      done30 = true;
    }
    if (!done60 && s.time() >= 60.0 - 1e-9) {
      row.arrived60 = arrived(s, w.goals) / n;
      done60 = true;
    }
    if (steps % 10 == 0 && arrived(s, w.goals) == s.num_agents()) {
      row.makespan = s.time();
      break;
    }
  }
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  row.sim_time = s.time();
  const double frac = arrived(s, w.goals) / n;
  // A run stops once every agent is there: from its makespan on, everyone has arrived. A run
  // that ends (--duration) before 30 s or 60 s reports the fraction at its end.
  if (!done30) row.arrived30 = row.makespan >= 0 ? 1.0 : frac;
  if (!done60) row.arrived60 = row.makespan >= 0 ? 1.0 : frac;
  row.violations = s.violation_count();
  row.gov_us = steps > 0 ? 1e6 * gov_sum / (static_cast<double>(steps) * n) : 0.0;
  row.rtf = wall > 0 ? row.sim_time / wall : 0.0;
  return row;
}

void usage(std::FILE* f) {
  std::fprintf(
      f,
      "usage: derg bench --workload swap [--layout sphere|room|all] [--agents N[,N...]]\n"
      "                  [--dsm lyapunov|optimal_lyapunov|trajectory|invariance|all] [--protocol spheres|tubes|all]\n"
      "                  [--threads T] [--duration S] [--set NAME=VALUE]... [--json] [--write-scenario FILE]\n"
      "Antipodal swap with full Crazyflie dynamics: agents on a Fibonacci sphere of radius\n"
      "max(1, sqrt(N*0.36/(4*pi))) m (goal: the antipodal point) or on a cubic lattice of 0.6 m\n"
      "(goal: the point reflection through its centre), 1.5 m from every wall; R = 0.15 m,\n"
      "kappa = 1 m/s, every other setting default. Each run flies until every agent is within\n"
      "0.1 m of its goal (the makespan) or --duration (default 60 s) ends, and reports arrival at\n"
      "30 s and 60 s, violations, minimum separation, stalls, governor time per agent update and\n"
      "the real-time factor. --write-scenario writes the first configuration as a scenario file\n"
      "(derg run / derg gui open it) and runs nothing. --set overrides one governor setting\n"
      "(docs/scenario-format.md), e.g. --set model_margin_auto=false.\n"
      "Defaults: --layout all --agents 8,64,512 --dsm all --protocol all --threads 2.\n");
}

}  // namespace

int cmd_bench_swap(int argc, char** argv) {
  SwapOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](const char* opt) { return option_value(argc, argv, i, opt); };
    if (a == "--workload") {
      if (!need("--workload")) return 2;  // checked by the caller
    } else if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--agents") {
      const char* v = need("--agents");
      if (!v) return 2;
      if (!parse_int_list(v, 10000, o.agents)) {
        std::fprintf(stderr, "derg bench: --agents expects whole numbers in [1, 10000] separated by commas, got '%s'\n",
                     v);
        return 2;
      }
    } else if (a == "--layout") {
      const char* v = need("--layout");
      if (!v) return 2;
      const std::string l = v;
      o.layouts.clear();
      if (l == "sphere" || l == "all") o.layouts.push_back(scenario::SwapLayout::Sphere);
      if (l == "room" || l == "all") o.layouts.push_back(scenario::SwapLayout::Room);
      if (o.layouts.empty()) {
        std::fprintf(stderr, "derg bench: --layout expects sphere, room or all, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--dsm") {
      const char* v = need("--dsm");
      if (!v || !parse_dsm_option(v, o.dsms)) return 2;
    } else if (a == "--protocol") {
      const char* v = need("--protocol");
      if (!v) return 2;
      const std::string p = v;
      o.protocols.clear();
      if (p == "spheres" || p == "all") o.protocols.push_back(governor::Protocol::Spheres);
      if (p == "tubes" || p == "all") o.protocols.push_back(governor::Protocol::Tubes);
      if (o.protocols.empty()) {
        std::fprintf(stderr, "derg bench: --protocol expects spheres, tubes or all, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--threads") {
      const char* v = need("--threads");
      if (!v || !parse_whole_option("--threads", v, 1, 256, "a whole number in [1, 256]", o.threads)) return 2;
    } else if (a == "--duration") {
      const char* v = need("--duration");
      if (!v || !parse_number_option("--duration", v, 0.0, 3600.0, true, "simulated seconds in (0, 3600]", o.duration))
        return 2;
    } else if (a == "--set") {
      const char* v = need("--set");
      if (!v) return 2;
      const std::string kv = v;
      const std::size_t eq = kv.find('=');
      governor::GovernorConfig probe;
      if (eq == std::string::npos || !apply_set(probe, kv.substr(0, eq), kv.substr(eq + 1))) {
        std::fprintf(stderr, "derg bench: --set expects NAME=VALUE with a governor setting, got '%s'\n", v);
        return 2;
      }
      o.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (a == "--write-scenario") {
      const char* v = need("--write-scenario");
      if (!v) return 2;
      o.write_scenario = v;
    } else {
      std::fprintf(stderr, "derg bench: unknown option '%s' for --workload swap\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (!o.write_scenario.empty()) {
    scenario::SwapSpec spec;
    spec.layout = o.layouts.front();
    spec.agents = o.agents.front();
    spec.dsm = o.dsms.front();
    spec.protocol = o.protocols.front();
    const std::string text = scenario::swap_scenario_yaml(spec, scenario::make_swap(spec), o.duration);
    std::ofstream f(o.write_scenario, std::ios::binary);
    f << text;
    f.close();
    if (!f) {
      std::fprintf(stderr, "derg bench: cannot write '%s'\n", o.write_scenario.c_str());
      return 1;
    }
    std::printf("wrote %s\n", o.write_scenario.c_str());
    return 0;
  }
  std::vector<SwapRow> rows;
  if (!o.json)
    std::printf("%6s %-6s %-16s %-8s %9s %6s %6s %5s %8s %8s %8s %9s %7s\n", "agents", "layout", "dsm", "protocol",
                "makespan", "arr30", "arr60", "viol", "min sep", "stall", "stall s", "gov us", "x rt");
  for (int n : o.agents)
    for (scenario::SwapLayout layout : o.layouts)
      for (governor::Protocol protocol : o.protocols)
        for (governor::DsmType dsm : o.dsms) {
          scenario::SwapSpec spec;
          spec.layout = layout;
          spec.agents = n;
          spec.dsm = dsm;
          spec.protocol = protocol;
          Error err;
          const SwapRow r = run_one(spec, o, err);
          if (err) {
            std::fprintf(stderr, "derg bench: %d agents, %s layout: %s\n", n,
                         scenario::kSwapLayoutNames[static_cast<int>(layout)], err.message.c_str());
            return 1;
          }
          rows.push_back(r);
          if (!o.json) {
            char mk[32] = "-";
            if (r.makespan >= 0) std::snprintf(mk, sizeof mk, "%.2f s", r.makespan);
            // The simulation looks for each agent's nearest neighbour within 0.5 m only.
            char sep[32] = "> 0.50";
            if (r.min_separation < 0.5) std::snprintf(sep, sizeof sep, "%.3f", r.min_separation);
            std::printf("%6d %-6s %-16s %-8s %9s %6.3f %6.3f %5llu %8s %8.0f %8.1f %9.2f %7.2f\n", r.agents,
                        r.layout.c_str(), r.dsm.c_str(), r.protocol.c_str(), mk, r.arrived30, r.arrived60,
                        static_cast<unsigned long long>(r.violations), sep, r.stalled_max, r.stall_time, r.gov_us,
                        r.rtf);
            std::fflush(stdout);
          }
        }
  if (o.json) {
    std::printf("[\n");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const SwapRow& r = rows[k];
      std::printf(
          "  {\"workload\": \"swap\", \"agents\": %d, \"layout\": \"%s\", \"dsm\": \"%s\", \"protocol\": \"%s\", "
          "\"threads\": %d, \"makespan_s\": %s, \"arrived_30s\": %.4f, \"arrived_60s\": %.4f, "
          "\"sim_time_s\": %.3f, \"violations\": %llu, \"min_separation_m\": %.4f, \"stalled_max\": %.0f, "
          "\"stall_time_s\": %.3f, \"governor_us_per_agent\": %.3f, \"realtime_factor\": %.4f}%s\n",
          r.agents, r.layout.c_str(), r.dsm.c_str(), r.protocol.c_str(), o.threads,
          r.makespan >= 0 ? std::to_string(r.makespan).c_str() : "null", r.arrived30, r.arrived60, r.sim_time,
          static_cast<unsigned long long>(r.violations), r.min_separation, r.stalled_max, r.stall_time, r.gov_us, r.rtf,
          k + 1 < rows.size() ? "," : "");
    }
    std::printf("]\n");
  }
  return 0;
}

}  // namespace derg::app
