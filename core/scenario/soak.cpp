// Soak run (soak.h): the script loops, seeded drags move one agent's target at a time.
#include "core/scenario/soak.h"

#include "core/common/rng.h"
#include "core/scenario/inputs.h"
#include "core/sim/simulation.h"

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

namespace derg::scenario {

namespace {

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

bool state_finite(const model::QuadState& s) {
  return s.p.allFinite() && s.v.allFinite() && s.q.coeffs().allFinite() && s.w.allFinite() && s.f.allFinite();
}

}  // namespace

std::uint64_t resident_set_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long long size = 0, resident = 0;
  const int got = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  if (got != 2) return 0;
  const long page = sysconf(_SC_PAGESIZE);
  return resident * static_cast<std::uint64_t>(page > 0 ? page : 4096);
}

Error run_soak(const Scenario& sc, const SoakOptions& o, SoakResult& out) {
  out = SoakResult{};
  if (!(o.duration > 0.0 && o.duration <= 1e6)) {
    return Error{"soak duration must be in (0, 1e6] s, got " + fmt("%g", o.duration)};
  }
  if (!(o.drag_gap > 0.0 && std::isfinite(o.drag_gap))) {
    return Error{"drag gap must be > 0 s, got " + fmt("%g", o.drag_gap)};
  }
  if (!(o.check_rate > 0.0 && o.check_rate <= sc.sim.control_rate)) {
    return Error{"check rate must be in (0, " + fmt("%g", sc.sim.control_rate) + "] Hz, got " +
                 fmt("%g", o.check_rate)};
  }
  if (!(o.warmup >= 0.0 && o.warmup < o.duration)) {
    return Error{"warm-up must be in [0, duration) s, got " + fmt("%g", o.warmup)};
  }
  Error serr;
  const std::unique_ptr<sim::Simulation> simp = sim::Simulation::create(sc.sim, serr);
  if (!simp) {
    return Error{"cannot start the simulation: " + serr.message};
  }
  sim::Simulation& sim = *simp;
  const int n = sim.num_agents();
  const double rate = sc.sim.control_rate;
  const auto steps = static_cast<std::uint64_t>(std::ceil(o.duration * rate - 1e-9));
  const auto check_every = static_cast<std::uint64_t>(std::max(1L, std::lround(rate / o.check_rate)));
  const double period = sc.duration;  // the script repeats with this period
  const world::Room& room = sc.sim.world.room;
  const Vec3 lo = room.min - Vec3::Constant(0.5), hi = room.max + Vec3::Constant(0.5);
  const double two_r = 2.0 * sc.sim.agent_radius;

  // The looping script: the next command is script[next] shifted by loop·period.
  std::size_t next = 0;
  int loop = 0;
  out.loops = sc.script.empty() ? 0 : 1;
  // The drag in progress (one at a time): agent's target from a to b over [t0, t0 + dur].
  std::uint64_t draw = 0;
  auto u = [&] { return u01(hash_u64(o.seed, 0xd4a6, draw++)); };
  int drag_agent = -1;
  double drag_t0 = 0.0, drag_dur = 0.0, next_drag = o.drag_gap * 2.0 * u();
  Vec3 drag_a = Vec3::Zero(), drag_b = Vec3::Zero();

  int last_progress = -1;
  bool warm = false;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    const double t = sim.time();
    // Script commands due (shifted by the loop).
    while (!sc.script.empty() && sc.script[next].t + loop * period <= t) {
      TargetCommand c = sc.script[next];
      c.t += loop * period;
      if (apply_command(sim, c).ok()) ++out.commands;
      if (++next == sc.script.size()) {
        next = 0;
        ++loop;
        ++out.loops;
      }
    }
    // Drags: through a wall (a point outside the room) or through a neighbour (past its target).
    if (drag_agent < 0 && t >= next_drag) {
      drag_agent = std::min(n - 1, static_cast<int>(u() * n));
      drag_t0 = t;
      drag_dur = 0.3 + 1.7 * u();
      drag_a = sim.targets()[static_cast<std::size_t>(drag_agent)];
      if (n > 1 && u() < 0.5) {
        int j = std::min(n - 2, static_cast<int>(u() * (n - 1)));
        if (j >= drag_agent) ++j;
        const Vec3 rj = sim.targets()[static_cast<std::size_t>(j)];
        drag_b = rj + (rj - drag_a) * u();
      } else {
        drag_b =
            Vec3(lo.x() + u() * (hi.x() - lo.x()), lo.y() + u() * (hi.y() - lo.y()), lo.z() + u() * (hi.z() - lo.z()));
      }
      drag_b = drag_b.cwiseMax(lo).cwiseMin(hi);
      ++out.drags;
    }
    if (drag_agent >= 0) {
      const double f = std::min(1.0, (t - drag_t0) / drag_dur);
      TargetCommand c;
      c.t = t;
      c.agent = drag_agent;
      c.r = drag_a + (drag_b - drag_a) * f;
      if (apply_command(sim, c).ok()) ++out.commands;
      if (f >= 1.0) {
        drag_agent = -1;
        next_drag = t + o.drag_gap * 2.0 * u();
      }
    }

    sim.step();
    const sim::StepRecord& r = sim.record();
    out.violations += r.violations.size();
    out.min_margin = std::min(out.min_margin, std::min(r.min_separation - two_r, r.min_clearance));
    if ((k + 1) % check_every == 0 || k + 1 == steps) {
      ++out.checks;
      for (const model::QuadState& s : sim.states()) {
        if (!state_finite(s)) {
          ++out.nan_states;
          continue;
        }
        out.max_quat_error = std::max(out.max_quat_error, std::abs(s.q.norm() - 1.0));
      }
      if (!warm && sim.time() >= o.warmup) {
        warm = true;
        out.rss_warm = resident_set_bytes();
        out.rss_max = out.rss_warm;
      } else if (warm) {
        out.rss_max = std::max(out.rss_max, resident_set_bytes());
      }
    }
    if (o.progress) {
      const int p = static_cast<int>(200.0 * static_cast<double>(k + 1) / static_cast<double>(steps));
      if (p != last_progress) {
        last_progress = p;
        o.progress(static_cast<double>(k + 1) / static_cast<double>(steps));
      }
    }
  }
  out.rss_end = resident_set_bytes();
  out.rss_max = std::max(out.rss_max, out.rss_end);
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out.steps = steps;
  out.sim_time = sim.time();
  return {};
}

std::string soak_summary_text(const SoakResult& r) {
  const double mb = 1.0 / (1024.0 * 1024.0);
  std::string s = "soak: " + fmt("%.0f", r.sim_time) + " s simulated in " + fmt("%.1f", r.wall_time) + " s (" +
                  std::to_string(r.loops) + " script loops, " + std::to_string(r.drags) + " drags, " +
                  std::to_string(r.commands) + " target commands)\n";
  s += "  checks: " + std::to_string(r.checks) + "   non-finite states: " + std::to_string(r.nan_states) +
       "   max |‖q‖ − 1|: " + fmt("%.3g", r.max_quat_error) + "\n";
  s += "  violations: " + std::to_string(r.violations) + "   min margin: " + fmt("%.4f", r.min_margin) + " m\n";
  s += "  resident set: " + fmt("%.2f", static_cast<double>(r.rss_warm) * mb) + " MiB after warm-up, " +
       fmt("%.2f", static_cast<double>(r.rss_end) * mb) + " MiB at the end (max " +
       fmt("%.2f", static_cast<double>(r.rss_max) * mb) + " MiB)\n";
  return s;
}

}  // namespace derg::scenario
