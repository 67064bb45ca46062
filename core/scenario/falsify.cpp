// Falsifier (falsify.h): candidates are lists of operator moves, expanded into target commands and
// flown with run_scenario(); the search keeps the candidate with the smallest margin.
#include "core/scenario/falsify.h"

#include "core/common/rng.h"
#include "core/governor/governor_config.h"
#include "core/scenario/inputs.h"

#include <omp.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>

namespace derg::scenario {

namespace {

constexpr double kDragRate = 25.0;    // target updates of a drag per second, Hz (an operator's mouse drag)
constexpr double kReach = 1.0;        // targets lie in the room grown by this much on every side, m
constexpr double kMaxDragTime = 5.0;  // s
constexpr int kStallGenerations = 8;  // generations without improvement before a restart

// Counter-based random numbers (core/common/rng.h): one stream per candidate.
struct Rng {
  std::uint64_t key = 0, n = 0;
  double u() { return u01(hash_u64(key, n++)); }
  double u(double lo, double hi) { return lo + (hi - lo) * u(); }
  double normal() {
    const std::uint64_t a = hash_u64(key, n++);
    const std::uint64_t b = hash_u64(key, n++);
    return standard_normal(a, b);
  }
  int below(int k) { return std::min(k - 1, static_cast<int>(u() * k)); }
};

// One operator move: the target of `agent` goes from a to b over [t, t + dur] (dur = 0: a jump to b).
struct Move {
  int agent = 0;
  double t = 0.0;                           // s
  double dur = 0.0;                         // s
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();  // m
};
using Candidate = std::vector<Move>;

struct Space {
  const Scenario* sc = nullptr;
  double horizon = 0.0;  // s
  int n = 0;             // agents
  int max_moves = 6;
  Vec3 lo, hi;  // bounds of target points, m

  Vec3 clamp(const Vec3& p) const { return p.cwiseMax(lo).cwiseMin(hi); }
  double clamp_t(double t) const { return std::clamp(t, 0.0, 0.999 * horizon); }

  // The target agent i aims at at time t: its start (or take-off) point, then the script's and
  // the candidate's commands up to t (the later one wins).
  Vec3 target_at(const Candidate& c, int i, double t) const {
    const sim::AgentSetup& ag = sc->sim.agents[static_cast<std::size_t>(i)];
    Vec3 r = ag.p0;
    if (ag.landed) r.z() = sc->sim.world.room.min.z() + sc->takeoff.height;
    double tr = -1.0;
    for (const TargetCommand& s : sc->script) {
      if (s.t > t) break;
      if (s.kind == CommandKind::Target && s.agent == i) {
        r = s.r;
        tr = s.t;
      }
    }
    double tm = -1.0;
    for (const Move& m : c)
      if (m.agent == i && m.t <= t && m.t >= tm && m.t >= tr) {
        tm = m.t;
        r = m.b;
      }
    return r;
  }

  Vec3 random_point(Rng& g) const { return Vec3(g.u(lo.x(), hi.x()), g.u(lo.y(), hi.y()), g.u(lo.z(), hi.z())); }

  // Appends one random move (two for a swap) to c.
  void add_random(Rng& g, Candidate& c) const {
    Move m;
    m.agent = g.below(n);
    m.t = clamp_t(g.u(0.0, horizon));
    m.dur = g.u() < 0.3 ? 0.0 : g.u(0.2, 3.0);
    m.a = target_at(c, m.agent, m.t);
    const world::World& w = sc->sim.world;
    int kind = g.below(5);
    if ((kind == 2 || kind == 3) && n < 2) kind = 0;
    if (kind == 4 && w.cylinders.empty()) kind = 1;
    switch (kind) {
      case 0:  // anywhere, walls and ceiling included
        m.b = random_point(g);
        break;
      case 1: {  // through a wall: one coordinate beyond it
        m.b = random_point(g);
        const int plane = g.below(6);
        const int axis = plane < 4 ? plane / 2 : 2;
        const bool high = plane < 4 ? (plane % 2 == 1) : (plane == 5);
        m.b[axis] = high ? w.room.max[axis] + g.u(-0.1, kReach) : w.room.min[axis] - g.u(-0.1, kReach);
        break;
      }
      case 2: {  // through a neighbour: past its target, on the line from ours
        int j = g.below(n - 1);
        if (j >= m.agent) ++j;
        const Vec3 rj = target_at(c, j, m.t);
        m.b = rj + (rj - m.a) * g.u(0.0, 1.0);
        break;
      }
      case 3: {  // swap with a neighbour
        int j = g.below(n - 1);
        if (j >= m.agent) ++j;
        Move o = m;
        o.agent = j;
        o.a = target_at(c, j, m.t);
        m.b = o.a;
        o.b = m.a;
        c.push_back(m);
        c.back().b = clamp(c.back().b);
        m = o;
        break;
      }
      default: {  // through an obstacle
        const int which = g.below(static_cast<int>(w.cylinders.size()));
        const world::Cylinder& cy = w.cylinders[static_cast<std::size_t>(which)];
        const Vec3 axis_pt(cy.x, cy.y, m.a.z() + g.u(-0.3, 0.3));
        m.b = axis_pt + (axis_pt - m.a) * g.u(0.0, 1.0);
        break;
      }
    }
    m.b = clamp(m.b);
    c.push_back(m);
  }

  Candidate random_candidate(Rng& g) const {
    Candidate c;
    const int k = 1 + g.below(max_moves);
    while (static_cast<int>(c.size()) < k) add_random(g, c);
    return c;
  }

  // A perturbation of c of size sigma (1: times by ~0.5 s, points by ~0.3 m).
  Candidate mutate(Rng& g, const Candidate& c0, double sigma) const {
    Candidate c = c0;
    const double r = g.u();
    if (c.empty() || (r < 0.15 && static_cast<int>(c.size()) < max_moves)) {
      add_random(g, c);
      return c;
    }
    if (r < 0.25 && c.size() > 1) {
      c.erase(c.begin() + g.below(static_cast<int>(c.size())));
      return c;
    }
    const int must = g.below(static_cast<int>(c.size()));
    for (int k = 0; k < static_cast<int>(c.size()); ++k) {
      if (k != must && g.u() >= 0.2) continue;
      Move& m = c[static_cast<std::size_t>(k)];
      if (n > 1 && g.u() < 0.05) m.agent = g.below(n);
      m.t = clamp_t(m.t + 0.5 * sigma * g.normal());
      if (g.u() < 0.1) m.dur = m.dur > 0.0 ? 0.0 : g.u(0.2, 3.0);
      if (m.dur > 0.0) m.dur = std::clamp(m.dur * std::exp(0.3 * sigma * g.normal()), 0.05, kMaxDragTime);
      for (int a = 0; a < 3; ++a) {
        m.a[a] += 0.2 * sigma * g.normal();
        m.b[a] += 0.3 * sigma * g.normal();
      }
      m.a = clamp(m.a);
      m.b = clamp(m.b);
    }
    return c;
  }

  // The commands of a candidate (after `prefix`), sorted stably by time; none at or after the horizon.
  std::vector<TargetCommand> commands(const Candidate& c, const std::vector<TargetCommand>& prefix) const {
    std::vector<TargetCommand> out = prefix;
    for (const Move& m : c) {
      const int steps = m.dur > 0.0 ? std::max(1, static_cast<int>(std::ceil(m.dur * kDragRate))) : 0;
      for (int k = 0; k <= steps; ++k) {
        const double f = steps == 0 ? 1.0 : static_cast<double>(k) / steps;
        const double t = m.t + m.dur * f;
        if (t >= horizon) break;
        TargetCommand cmd;
        cmd.t = t;
        cmd.agent = m.agent;
        cmd.r = m.a + (m.b - m.a) * f;
        out.push_back(cmd);
      }
    }
    std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(prefix.size()), out.end(),
                     [](const TargetCommand& x, const TargetCommand& y) { return x.t < y.t; });
    return out;
  }
};

std::string agent_name(const Scenario& sc, int i) {
  if (i < 0 || i >= static_cast<int>(sc.sim.agents.size())) return "?";
  const std::string& nm = sc.sim.agents[static_cast<std::size_t>(i)].name;
  return nm.empty() ? "agent " + std::to_string(i) : nm;
}

// The wall or obstacle nearest to the body at p.
std::string surface_name(const Scenario& sc, const Vec3& p) {
  const world::World& w = sc.sim.world;
  const auto planes = w.room.planes();
  double best = 1e18;
  std::string name = "room";
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const double d = planes[k].n.dot(p) + planes[k].d;
    if (d < best) {
      best = d;
      name = world::Room::kPlaneNames[k];
    }
  }
  for (std::size_t k = 0; k < w.cylinders.size(); ++k) {
    const double d = w.cylinders[k].clearance(p);
    if (d < best) {
      best = d;
      name = "obstacle " + std::to_string(k);
    }
  }
  return name;
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

// Shortest text that reads back to the same double.
std::string exact(double x) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

std::string margin_text(const Margin& m) {
  if (m.value >= 1e8) return "none (nothing came near)";
  return fmt("%.4f m", m.value) + " (" + m.where + " at " + fmt("%.3f", m.t) + " s)";
}

}  // namespace

double summary_margin(const Scenario& sc, const RunSummary& s) {
  return std::min(s.min_separation - 2.0 * sc.sim.agent_radius, s.min_clearance);
}

Error evaluate_margin(const Scenario& sc, const std::vector<TargetCommand>& inputs, double duration, Margin& m) {
  const Scenario* run = &sc;
  Scenario shortened;
  if (duration > 0.0 && duration != sc.duration) {
    shortened = sc;
    shortened.duration = duration;
    run = &shortened;
  }
  const double two_r = 2.0 * sc.sim.agent_radius;
  // Where: from every step's record (a frame per control step).
  double best = 1e18;
  double t_best = 0.0;
  int a = -1, b = -1;
  Vec3 p_best = Vec3::Zero();
  RunOptions opts;
  opts.inputs = inputs;
  opts.frame_fps = sc.sim.control_rate;
  opts.on_frame = [&](const sim::Simulation& s) -> Error {
    const sim::StepRecord& r = s.record();
    if (r.agents.empty()) return {};
    const double pair = r.min_separation - two_r;
    const double v = std::min(pair, r.min_clearance);
    if (v >= best) return {};
    best = v;
    t_best = r.t;
    const int n = static_cast<int>(r.agents.size());
    for (int i = 0; i < n; ++i) {
      const sim::AgentRecord& ag = r.agents[static_cast<std::size_t>(i)];
      if (pair <= r.min_clearance ? ag.nearest == r.min_separation : ag.wall_clearance == r.min_clearance) {
        a = i;
        b = pair <= r.min_clearance ? ag.nearest_id : -1;
        p_best = ag.p;
        break;
      }
    }
    return {};
  };
  RunSummary sum;
  if (Error e = run_scenario(*run, opts, sum)) return e;
  m = Margin{};
  m.value = summary_margin(sc, sum);
  if (m.value >= 1e8) return {};
  m.t = t_best;
  m.a = a;
  m.b = b;
  if (a < 0) m.where = "?";
  else if (b >= 0) m.where = "pair " + agent_name(sc, std::min(a, b)) + "-" + agent_name(sc, std::max(a, b));
  else m.where = agent_name(sc, a) + " / " + surface_name(sc, p_best);
  return {};
}

Error validate_falsify_options(const Scenario& sc, const FalsifyOptions& o) {
  if (o.budget_evals < 0) return Error{"budget of evaluations must be ≥ 0, got " + std::to_string(o.budget_evals)};
  if (!(o.budget_seconds >= 0.0) || !std::isfinite(o.budget_seconds))
    return Error{"budget of seconds must be ≥ 0, got " + fmt("%g", o.budget_seconds)};
  if (o.budget_evals == 0 && o.budget_seconds == 0.0)
    return Error{"no budget: give an evaluation budget (≥ 1) or a time budget (> 0 s)"};
  if (!(o.duration >= 0.0) || o.duration > sc.duration)
    return Error{"duration must be in (0, " + fmt("%g", sc.duration) + "] s (the scenario's), got " +
                 fmt("%g", o.duration)};
  if (o.threads < 0) return Error{"threads must be ≥ 0, got " + std::to_string(o.threads)};
  if (o.batch < 1) return Error{"batch must be ≥ 1, got " + std::to_string(o.batch)};
  if (o.max_moves < 1 || o.max_moves > 100)
    return Error{"moves per candidate must be in [1, 100], got " + std::to_string(o.max_moves)};
  if (o.governor < -1 || o.governor > 1) return Error{"governor must be -1 (keep), 0 (off) or 1 (on)"};
  auto known = [](const auto& names, const std::string& v) {
    return std::find_if(names.begin(), names.end(), [&](const char* s) { return v == s; }) != names.end();
  };
  if (!o.dsm.empty() && !known(governor::kDsmTypeNames, o.dsm))
    return Error{"unknown DSM '" + o.dsm + "' (lyapunov, optimal_lyapunov, trajectory, invariance)"};
  if (!o.protocol.empty() && !known(governor::kProtocolNames, o.protocol))
    return Error{"unknown protocol '" + o.protocol + "' (spheres, tubes)"};
  if (sc.sim.agents.empty()) return Error{"the scenario has no agents"};
  return {};
}

Error falsify(const Scenario& sc, const FalsifyOptions& o, FalsifyResult& out) {
  out = FalsifyResult{};
  if (Error e = validate_falsify_options(sc, o)) return e;
  const auto wall0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };

  // Overrides: governor commands at t = 0 (so a replay of the file flies the same).
  governor::GovernorConfig to = sc.sim.governor;
  for (std::size_t k = 0; k < governor::kDsmTypeNames.size(); ++k)
    if (o.dsm == governor::kDsmTypeNames[k]) to.dsm = static_cast<governor::DsmType>(k);
  for (std::size_t k = 0; k < governor::kProtocolNames.size(); ++k)
    if (o.protocol == governor::kProtocolNames[k]) to.protocol = static_cast<governor::Protocol>(k);
  const bool to_on = o.governor < 0 ? sc.sim.use_governor : o.governor == 1;
  {
    sim::SimConfig check = sc.sim;
    check.governor = to;
    check.use_governor = to_on;
    if (const Error bad = check.validate()) {
      return Error{"the governor overrides make an invalid configuration: " + bad.message};
    }
  }
  const std::vector<TargetCommand> prefix = governor_changes(0.0, sc.sim, sc.sim.use_governor, to, to_on);

  Space sp;
  sp.sc = &sc;
  sp.horizon = o.duration > 0.0 ? o.duration : sc.duration;
  sp.n = static_cast<int>(sc.sim.agents.size());
  sp.max_moves = o.max_moves;
  sp.lo = sc.sim.world.room.min - Vec3::Constant(kReach);
  sp.hi = sc.sim.world.room.max + Vec3::Constant(kReach);
  out.duration = sp.horizon;

  const int threads = o.threads > 0 ? o.threads : omp_get_max_threads();
  Candidate incumbent, best;
  std::uint64_t incumbent_seed = sc.sim.seed, best_seed = sc.sim.seed;  // scenario seeds (noise, loss)
  bool have_incumbent = false;
  double inc_margin = 1e18;
  out.search_best.value = 1e18;
  double sigma = 1.0;
  int stall = 0;
  for (std::uint64_t gen = 0;; ++gen) {
    if (o.budget_evals > 0 && out.evaluations >= o.budget_evals) break;
    if (gen > 0 && o.budget_seconds > 0.0 && elapsed() >= o.budget_seconds) break;  // the first generation always runs
    int count = o.batch;
    if (o.budget_evals > 0) count = std::min(count, o.budget_evals - out.evaluations);
    // Candidates of this generation (sequential, seeded by generation and index).
    std::vector<Candidate> cands(static_cast<std::size_t>(count));
    std::vector<std::uint64_t> seeds(static_cast<std::size_t>(count), sc.sim.seed);
    for (int k = 0; k < count; ++k) {
      Rng g{hash_u64(o.seed, gen, static_cast<std::uint64_t>(k), 0x5a17)};
      if (gen == 0 && k == 0) continue;  // the nominal run: no moves, the scenario's seed
      const bool fresh = !have_incumbent || k == count - 1;
      if (fresh) cands[static_cast<std::size_t>(k)] = sp.random_candidate(g);
      else cands[static_cast<std::size_t>(k)] = sp.mutate(g, incumbent, sigma);
      // Noise and loss realisation: drawn after the moves, so the moves do not depend on it.
      if (o.vary_seed) {
        seeds[static_cast<std::size_t>(k)] = incumbent_seed;
        if (fresh || g.u() < 0.25)
          seeds[static_cast<std::size_t>(k)] = hash_u64(o.seed, gen, static_cast<std::uint64_t>(k), g.n++) >> 33;
      }
    }
    std::vector<Margin> ms(static_cast<std::size_t>(count));
    std::vector<std::string> errs(static_cast<std::size_t>(count));
    std::vector<char> ok(static_cast<std::size_t>(count), 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int k = 0; k < count; ++k) {
      try {
        const std::size_t kk = static_cast<std::size_t>(k);
        const std::vector<TargetCommand> cmds = sp.commands(cands[kk], prefix);
        Error e;
        if (seeds[kk] == sc.sim.seed) {
          e = evaluate_margin(sc, cmds, sp.horizon, ms[kk]);
        } else {
          Scenario other = sc;
          other.sim.seed = seeds[kk];
          e = evaluate_margin(other, cmds, sp.horizon, ms[kk]);
        }
        ok[kk] = e.ok();
        errs[kk] = std::move(e.message);
      } catch (const std::exception& ex) {
        errs[static_cast<std::size_t>(k)] = ex.what();
      }
    }
    // Selection (sequential, in index order).
    int gen_best = -1;
    for (int k = 0; k < count; ++k) {
      if (!ok[static_cast<std::size_t>(k)]) {
        return Error{"candidate run failed: " + errs[static_cast<std::size_t>(k)]};
      }
      if (gen == 0 && k == 0) out.nominal = ms[0];
      if (gen_best < 0 || ms[static_cast<std::size_t>(k)].value < ms[static_cast<std::size_t>(gen_best)].value)
        gen_best = k;
    }
    out.evaluations += count;
    const Margin& mb = ms[static_cast<std::size_t>(gen_best)];
    if (mb.value < out.search_best.value) {
      out.search_best = mb;
      best = cands[static_cast<std::size_t>(gen_best)];
      best_seed = seeds[static_cast<std::size_t>(gen_best)];
    }
    if (mb.value < inc_margin) {
      incumbent = cands[static_cast<std::size_t>(gen_best)];
      incumbent_seed = seeds[static_cast<std::size_t>(gen_best)];
      inc_margin = mb.value;
      have_incumbent = true;
      sigma = std::min(3.0, sigma * 1.5);
      stall = 0;
    } else {
      sigma = std::max(0.05, sigma * 0.85);
      if (++stall >= kStallGenerations) {  // restart from fresh random candidates
        have_incumbent = false;
        inc_margin = 1e18;
        sigma = 1.0;
        stall = 0;
      }
    }
    if (o.progress) {
      FalsifyProgress p;
      p.evaluations = out.evaluations;
      if (o.budget_evals > 0) p.fraction = static_cast<double>(out.evaluations) / o.budget_evals;
      if (o.budget_seconds > 0.0) p.fraction = std::max(p.fraction, std::min(1.0, elapsed() / o.budget_seconds));
      p.best_margin = out.search_best.value;
      o.progress(p);
    }
  }
  out.inputs = sp.commands(best, prefix);
  out.seed = best_seed;
  // The worst case over the scenario's whole duration: what `derg run SCENARIO --inputs FILE` flies.
  if (sp.horizon < sc.duration) {
    Scenario full = sc;
    full.sim.seed = best_seed;
    if (Error e = evaluate_margin(full, out.inputs, sc.duration, out.best)) return e;
  } else {
    out.best = out.search_best;
  }
  out.wall_time = elapsed();
  return {};
}

Error write_falsify_inputs(const std::string& path, const Scenario& sc, const FalsifyResult& r) {
  std::string text = "# derg inputs v2\n";
  text += "# derg falsify: scenario " + sc.name + " (" + sc.source + "), " + std::to_string(r.evaluations) +
          " evaluations of " + fmt("%g", r.duration) + " s\n";
  text += "# worst margin over the whole " + fmt("%g", sc.duration) + " s run: " + margin_text(r.best) + "\n";
  text += "# margin_m = " + exact(r.best.value) +
          " (summary.json: min_separation_m - 2 agent_radius or min_wall_clearance_m)\n";
  text += "# nominal margin (no operator moves): " + margin_text(r.nominal) + "\n";
  if (r.seed != sc.sim.seed)
    text += "# replay: derg run SCENARIO --inputs FILE --seed " + std::to_string(r.seed) +
            " (noise and loss realisation; the scenario's script applies too)\n";
  else text += "# replay: derg run SCENARIO --inputs FILE (the scenario's script applies too)\n";
  text += "t_s,agent,x_m,y_m,z_m\n";
  for (const TargetCommand& c : r.inputs) text += format_command(c) + "\n";
  const std::string tmp = path + ".part";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) {
      return Error{"cannot create '" + tmp + "'"};
    }
    f << text;
    f.flush();
    if (!f) {
      return Error{"write to '" + tmp + "' failed"};
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return Error{"cannot rename '" + tmp + "' to '" + path + "'"};
  }
  return {};
}

std::string falsify_summary_text(const Scenario& sc, const FalsifyResult& r) {
  std::string s = "falsify " + sc.name + ": " + std::to_string(r.evaluations) + " evaluations of " +
                  fmt("%g", r.duration) + " s of flight in " + fmt("%.1f", r.wall_time) + " s\n";
  s += "  nominal margin: " + margin_text(r.nominal) + "\n";
  if (r.duration < sc.duration) s += "  best in search: " + margin_text(r.search_best) + "\n";
  s += "  worst margin:   " + margin_text(r.best) + " over the whole " + fmt("%g", sc.duration) + " s run" +
       (r.best.value < 0.0 ? "  VIOLATION" : "") + "\n";
  s += "  inputs: " + std::to_string(r.inputs.size()) + " commands";
  if (r.seed != sc.sim.seed) s += ", scenario seed " + std::to_string(r.seed) + " (replay with --seed)";
  s += "\n";
  return s;
}

}  // namespace derg::scenario
