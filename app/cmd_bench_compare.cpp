// derg bench --compare dmpc: the D-ERG variants and the priority-based D-MPC baseline
// (docs/theory.md §8.2, §8.3) fly the same workloads with the same full Crazyflie dynamics, in
// one run: the antipodal swap (sphere and room layouts) and the UTM-style crossing, at each swarm
// size. One table row per (scenario, N, method): makespan, arrival, violations, minimum
// separation, planner time per agent per control step, and for the D-MPC its QP cost; --json for
// the rows, --plot for a PNG of makespan, minimum separation and cost against N.
#include "app/bench_options.h"
#include "app/commands.h"
#include "core/baselines/compare.h"
#include "core/scenario/crossing_workload.h"
#include "core/scenario/swap_workload.h"

#ifdef DERG_HAVE_RENDER
#include "ui/render/chart.h"
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace derg::app {

namespace {

constexpr const char* kScenarioNames[3] = {"swap-sphere", "swap-room", "crossing"};

struct CompareOptions {
  std::vector<int> agents{8, 16, 32, 64};
  std::vector<int> scenarios{0, 1, 2};
  std::vector<baselines::Method> methods{baselines::Method::DergLyapunovTubes, baselines::Method::DergLyapunovSpheres,
                                         baselines::Method::DergTrajectoryTubes, baselines::Method::Dmpc};
  baselines::FlightOptions flight;
  bool json = false;
  std::string plot;
};

struct Row {
  std::string scenario;
  baselines::FlightResult r;
};

scenario::SwapWorkload workload(int scenario_index, int n) {
  if (scenario_index == 2) {
    scenario::CrossingSpec c;
    c.agents = n;
    return scenario::make_crossing(c);
  }
  scenario::SwapSpec s;
  s.agents = n;
  s.layout = scenario_index == 0 ? scenario::SwapLayout::Sphere : scenario::SwapLayout::Room;
  return scenario::make_swap(s);
}

// A comma-separated list of names, each one of `names` (or "all"), into indices.
bool parse_names(const char* v, const char* const* names, int count, std::vector<int>& out) {
  out.clear();
  const std::string s(v);
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = s.find(',', pos);
    const std::string tok = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    bool found = false;
    for (int k = 0; k < count; ++k)
      if (tok == "all" || tok == names[k]) {
        out.push_back(k);
        found = true;
      }
    if (!found) return false;
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return !out.empty();
}

void usage(std::FILE* f) {
  std::fprintf(f,
               "usage: derg bench --compare dmpc [--agents N[,N...]] [--scenarios LIST] [--methods LIST]\n"
               "                  [--duration S] [--threads T] [--json] [--plot FILE.png]\n"
               "Flies each scenario at each N with every method, all with full Crazyflie dynamics and\n"
               "the Lee controller, and reports makespan (every agent within 0.1 m of its goal), the\n"
               "fraction arrived, violations (pairs closer than 2R = 0.3 m, wall contacts), minimum\n"
               "separation, planner time per agent per 500 Hz step (D-ERG: governor update; D-MPC:\n"
               "conflict check + 3 QPs, averaged over the steps), QP cost, real-time factor.\n"
               "  --scenarios  swap-sphere, swap-room, crossing or all (comma-separated; default all):\n"
               "               the antipodal swap (derg bench --workload swap) and 4 streams crossing\n"
               "               at one point (headings 0, 45, 90, 135 deg, 0.6 m apart in file)\n"
               "  --methods    derg-lyap-tubes, derg-lyap-spheres, derg-traj-tubes, dmpc or all\n"
               "  --agents     default 8,16,32,64; --duration default 60 s; --threads default 2\n"
               "  --plot       writes a PNG: makespan, minimum separation and cost against N\n");
}

void print_row(const Row& w) {
  const baselines::FlightResult& r = w.r;
  char mk[32] = "-", sep[32] = "> 0.50", qp[48] = "-";
  if (r.makespan >= 0) std::snprintf(mk, sizeof mk, "%.2f s", r.makespan);
  if (r.min_separation < 0.5) std::snprintf(sep, sizeof sep, "%.3f", r.min_separation);
  if (r.qps > 0)
    std::snprintf(qp, sizeof qp, "%.0f/%.1f/%llu", r.us_per_qp, r.evals_per_qp,
                  static_cast<unsigned long long>(r.relaxed));
  std::printf("%-11s %5d %-17s %9s %6.3f %6llu %7s %9.2f %14s %7.2f\n", w.scenario.c_str(), r.agents, r.method.c_str(),
              mk, r.arrived, static_cast<unsigned long long>(r.violations), sep, r.us_per_agent_step, qp, r.rtf);
  std::fflush(stdout);
}

#ifdef DERG_HAVE_RENDER
Error plot(const std::string& path, const std::vector<Row>& rows, const CompareOptions& o) {
  ui::ChartFigure fig;
  fig.title = "D-ERG vs priority-based D-MPC: full Crazyflie dynamics, R = 0.15 m, speed bound 1 m/s";
  fig.notes = {"hollow marker: a bound, not a measurement (makespan: not all arrived by the end of the run;",
               "  minimum separation: no pair closer than 0.5 m). Planner time: governor update (D-ERG) or",
               "  conflict check + QPs (D-MPC), per agent per 500 Hz step. swap-room rounds N up to a cube."};
  const ui::Rgb colors[4] = {{31, 119, 180}, {44, 160, 44}, {148, 103, 189}, {214, 39, 40}};
  for (int sc : o.scenarios) {
    std::vector<double> ticks;  // the swarm sizes flown (the room layout rounds up to a cube)
    for (const Row& w : rows)
      if (w.scenario == kScenarioNames[sc] && std::find(ticks.begin(), ticks.end(), w.r.agents) == ticks.end())
        ticks.push_back(w.r.agents);
    ui::ChartPanel mk, sep, cost;
    const std::string name = kScenarioNames[sc];
    mk.title = name + ": makespan";
    mk.y_label = "s";
    sep.title = name + ": minimum separation";
    sep.y_label = "m";
    sep.ref_y = 0.3;
    sep.ref_label = "2R: collision";
    sep.y_min = 0.0;
    sep.y_max = 0.55;
    cost.title = name + ": planner time";
    cost.y_label = "us per agent per step";
    cost.log_y = true;
    for (ui::ChartPanel* p : {&mk, &sep, &cost}) {
      p->x_label = "agents N";
      p->log_x = true;
      p->x_ticks = ticks;
    }
    for (baselines::Method m : o.methods) {
      const auto mi = static_cast<std::size_t>(m);
      ui::ChartSeries s;
      s.name = baselines::kMethodNames[mi];
      s.color = colors[mi];
      s.dashed = m == baselines::Method::Dmpc;
      ui::ChartSeries a = s, b = s, c = s;
      for (const Row& w : rows) {
        if (w.scenario != name || w.r.method != s.name) continue;
        const double n = w.r.agents;
        a.x.push_back(n);
        a.y.push_back(w.r.makespan >= 0 ? w.r.makespan : w.r.sim_time);
        a.hollow.push_back(w.r.makespan < 0);
        b.x.push_back(n);
        b.y.push_back(std::min(w.r.min_separation, 0.5));
        b.hollow.push_back(w.r.min_separation >= 0.5);
        c.x.push_back(n);
        c.y.push_back(std::max(w.r.us_per_agent_step, 1e-3));
      }
      mk.series.push_back(a);
      sep.series.push_back(b);
      cost.series.push_back(c);
    }
    fig.panels.push_back(mk);
    fig.panels.push_back(sep);
    fig.panels.push_back(cost);
  }
  return ui::write_chart_png(path, fig);
}
#endif

}  // namespace

int cmd_bench_compare(int argc, char** argv) {
  CompareOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](const char* opt) { return option_value(argc, argv, i, opt); };
    if (a == "--compare") {
      const char* v = need("--compare");
      if (!v) return 2;
      if (std::strcmp(v, "dmpc") != 0) {
        std::fprintf(stderr, "derg bench: --compare expects dmpc, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--agents") {
      const char* v = need("--agents");
      if (!v) return 2;
      if (!parse_int_list(v, 4096, o.agents)) {
        std::fprintf(stderr, "derg bench: --agents expects whole numbers in [1, 4096] separated by commas, got '%s'\n",
                     v);
        return 2;
      }
    } else if (a == "--scenarios") {
      const char* v = need("--scenarios");
      if (!v) return 2;
      if (!parse_names(v, kScenarioNames, 3, o.scenarios)) {
        std::fprintf(stderr,
                     "derg bench: --scenarios expects swap-sphere, swap-room, crossing or all (comma-separated), "
                     "got '%s'\n",
                     v);
        return 2;
      }
    } else if (a == "--methods") {
      const char* v = need("--methods");
      if (!v) return 2;
      std::vector<int> idx;
      if (!parse_names(v, baselines::kMethodNames.data(), static_cast<int>(baselines::kMethodNames.size()), idx)) {
        std::fprintf(stderr,
                     "derg bench: --methods expects derg-lyap-tubes, derg-lyap-spheres, derg-traj-tubes, dmpc or all "
                     "(comma-separated), got '%s'\n",
                     v);
        return 2;
      }
      o.methods.clear();
      for (int k : idx) o.methods.push_back(static_cast<baselines::Method>(k));
    } else if (a == "--duration") {
      const char* v = need("--duration");
      if (!v ||
          !parse_number_option("--duration", v, 0.0, 3600.0, true, "simulated seconds in (0, 3600]", o.flight.duration))
        return 2;
    } else if (a == "--threads") {
      const char* v = need("--threads");
      if (!v || !parse_whole_option("--threads", v, 1, 256, "a whole number in [1, 256]", o.flight.threads)) return 2;
    } else if (a == "--plot") {
      const char* v = need("--plot");
      if (!v) return 2;
      o.plot = v;
#ifndef DERG_HAVE_RENDER
      std::fprintf(stderr, "derg bench: --plot needs the renderer (built with DERG_BUILD_GUI=ON)\n");
      return 2;
#endif
    } else {
      std::fprintf(stderr, "derg bench: unknown option '%s' for --compare dmpc\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  std::vector<Row> rows;
  if (!o.json)
    std::printf("%-11s %5s %-17s %9s %6s %6s %7s %9s %14s %7s\n", "scenario", "N", "method", "makespan", "arr", "viol",
                "min sep", "us/ag/st", "us/QP/ev/rlx", "x rt");
  for (int sc : o.scenarios) {
    std::vector<std::size_t> flown;  // agent counts flown (the room layout rounds N up to a cube)
    for (int n : o.agents) {
      const scenario::SwapWorkload w = workload(sc, n);
      if (std::find(flown.begin(), flown.end(), w.sim.agents.size()) != flown.end()) continue;
      flown.push_back(w.sim.agents.size());
      for (baselines::Method m : o.methods) {
        Error err;
        Row row{kScenarioNames[sc], baselines::fly(w, m, o.flight, err)};
        if (err) {
          std::fprintf(stderr, "derg bench: %s, %d agents, %s: %s\n", kScenarioNames[sc], n,
                       baselines::kMethodNames[static_cast<std::size_t>(m)], err.message.c_str());
          return 1;
        }
        rows.push_back(row);
        if (!o.json) print_row(row);
      }
    }
  }
  if (o.json) {
    std::printf("[\n");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const baselines::FlightResult& r = rows[k].r;
      std::printf(
          "  {\"scenario\": \"%s\", \"agents\": %d, \"method\": \"%s\", \"threads\": %d, \"makespan_s\": %s, "
          "\"arrived\": %.4f, \"sim_time_s\": %.3f, \"violations\": %llu, \"min_separation_m\": %s, "
          "\"us_per_agent_step\": %.3f, \"us_per_qp\": %.3f, \"evaluations_per_qp\": %.3f, \"qps\": %llu, "
          "\"relaxed_qps\": %llu, \"failed_qps\": %llu, \"yields\": %llu, \"realtime_factor\": %.4f}%s\n",
          rows[k].scenario.c_str(), r.agents, r.method.c_str(), o.flight.threads,
          r.makespan >= 0 ? std::to_string(r.makespan).c_str() : "null", r.arrived, r.sim_time,
          static_cast<unsigned long long>(r.violations),
          r.min_separation < 0.5 ? std::to_string(r.min_separation).c_str() : "null", r.us_per_agent_step, r.us_per_qp,
          r.evals_per_qp, static_cast<unsigned long long>(r.qps), static_cast<unsigned long long>(r.relaxed),
          static_cast<unsigned long long>(r.failed), static_cast<unsigned long long>(r.yields), r.rtf,
          k + 1 < rows.size() ? "," : "");
    }
    std::printf("]\n");
  }
#ifdef DERG_HAVE_RENDER
  if (!o.plot.empty()) {
    if (Error e = plot(o.plot, rows, o)) {
      std::fprintf(stderr, "derg bench: %s\n", e.message.c_str());
      return 1;
    }
    if (!o.json) std::printf("wrote %s\n", o.plot.c_str());
  }
#endif
  return 0;
}

}  // namespace derg::app
