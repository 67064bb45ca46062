#include "core/scenario/runner.h"

#include "core/sim/simulation.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace derg::scenario {

namespace {

namespace fs = std::filesystem;

// Name of a DSM term for CSV columns (governor::kDsmNames, spaces as underscores).
std::string dsm_name(int k) {
  std::string s = governor::kDsmNames[static_cast<std::size_t>(k)];
  for (char& c : s)
    if (c == ' ') c = '_';
  return s;
}

void num(std::string& s, double x) {
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  s.append(buf, r.ptr);
}

// A file written under a temporary name and renamed into place by commit(); removed otherwise.
class AtomicFile {
 public:
  Error open(const fs::path& final_path) {
    final_ = final_path;
    tmp_ = final_path;
    tmp_ += ".part";
    f_ = std::fopen(tmp_.c_str(), "wb");
    if (!f_) return Error{"cannot create '" + tmp_.string() + "'"};
    return {};
  }
  bool write(const std::string& s) { return f_ && std::fwrite(s.data(), 1, s.size(), f_) == s.size(); }
  // `what` is the error when the file is not open (a failed open was reported already).
  Error commit(const std::string& what) {
    if (!f_) return Error{what};
    const bool ok = std::fflush(f_) == 0 && std::fclose(f_) == 0;
    f_ = nullptr;
    std::error_code ec;
    if (ok) fs::rename(tmp_, final_, ec);
    if (!ok || ec) {
      fs::remove(tmp_, ec);
      return Error{"cannot write '" + final_.string() + "'"};
    }
    return {};
  }
  ~AtomicFile() {
    if (f_) {
      std::fclose(f_);
      std::error_code ec;
      fs::remove(tmp_, ec);
    }
  }

 private:
  std::FILE* f_ = nullptr;
  fs::path final_, tmp_;
};

void append_row(std::string& s, const sim::AgentRecord& a, double t, int i, int motors) {
  num(s, t);
  s += ',';
  s += std::to_string(i);
  auto v3 = [&](const Vec3& v) {
    for (int k = 0; k < 3; ++k) {
      s += ',';
      num(s, v[k]);
    }
  };
  v3(a.p);
  // Quaternion in (w, x, y, z) order.
  const double q[4] = {a.q.w(), a.q.x(), a.q.y(), a.q.z()};
  for (double x : q) {
    s += ',';
    num(s, x);
  }
  v3(a.vel);
  v3(a.v);
  v3(a.r);
  for (int k = 0; k < governor::kDsmCount; ++k) {
    s += ',';
    num(s, a.gov.dsm[static_cast<std::size_t>(k)]);
  }
  s += ',';
  s += a.gov.active >= 0 ? dsm_name(a.gov.active) : std::string("none");
  s += ',';
  num(s, a.gov.delta);
  for (int k = 0; k < motors; ++k) {
    s += ',';
    num(s, a.f[k]);
  }
  // nearest_m is empty when no agent was within the simulation's nearest-neighbour search radius.
  s += ',';
  if (a.nearest_id >= 0) num(s, a.nearest);
  s += ',';
  s += std::to_string(a.nearest_id);
  s += ',';
  num(s, a.wall_clearance);
  s += a.landed ? ",1" : ",0";
  s += a.saturated ? ",1" : ",0";
  s += a.violation ? ",1" : ",0";
  s += a.stalled ? ",1" : ",0";
  // Inner-loop diagnostics (docs/robustness.md §5), appended at the row's end.
  s += ',';
  num(s, a.torque_share);
  s += ',';
  num(s, a.axis_angle);
  s += a.torque_reserve_exceeded ? ",1" : ",0";
  s += a.thrust_axis_exceeded ? ",1\n" : ",0\n";
}

std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += static_cast<char>(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += static_cast<char>(c);
    }
  }
  return o + "\"";
}

std::string json_num(double x) {
  if (!std::isfinite(x)) return "null";
  std::string s;
  num(s, x);
  return s;
}

// Separation as JSON: null when no pair came within the nearest-neighbour search radius.
std::string sep_json(double d) { return d >= 1e8 ? std::string("null") : json_num(d); }

}  // namespace

void append_log_row(std::string& s, const sim::AgentRecord& a, double t, int i, int motors) {
  append_row(s, a, t, i, motors);
}

std::string log_csv_header(int motors) {
  std::string h =
      "t_s,agent,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,vref_x_m,vref_y_m,vref_z_m,"
      "r_x_m,r_y_m,r_z_m";
  for (int k = 0; k < governor::kDsmCount; ++k) h += ",dsm_" + dsm_name(k);
  h += ",dsm_active,delta_mps";
  for (int k = 1; k <= motors; ++k) h += ",f" + std::to_string(k) + "_N";
  h += ",nearest_m,nearest_agent,wall_clearance_m,landed,"
       "saturated,violation,stalled,torque_share_N,axis_angle_rad,torque_reserve_exceeded,thrust_axis_exceeded\n";
  return h;
}

Error run_scenario(const Scenario& sc, const RunOptions& opts, RunSummary& out) {
  out = RunSummary{};
  Error serr;
  const std::unique_ptr<Session> session = Session::create(sc, SessionOptions{opts.use_script, opts.inputs}, serr);
  if (!session) return Error{"cannot start the simulation: " + serr.message};
  const sim::Simulation& sim = session->sim();
  const int n = sim.num_agents();
  const int motors = sc.sim.agents.front().params.motors();  // one vehicle type per scenario (§16)
  const double rate = sc.sim.control_rate;
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * rate - 1e-9));
  const auto decim = static_cast<std::uint64_t>(std::max(1L, std::lround(rate / std::max(sc.outputs.log_rate, 1e-9))));

  // Outputs: temporary files, renamed at the end.
  AtomicFile log_file;
  const bool write_files = !opts.out_dir.empty();
  const bool write_log = write_files && sc.outputs.log_csv;
  if (write_files) {
    std::error_code ec;
    fs::create_directories(opts.out_dir, ec);
    if (ec) return Error{"cannot create output folder '" + opts.out_dir + "': " + ec.message()};
    if (write_log) {
      if (Error e = log_file.open(fs::path(opts.out_dir) / "log.csv")) return e;
      log_file.write(log_csv_header(motors));
    }
  }
  InputRecorder rec;
  if (!opts.record_inputs.empty()) {
    if (Error e = rec.open(opts.record_inputs)) return e;
  }
  if (rec.is_open()) session->set_recorder(&rec);

  // Frames at t = k / fps.
  std::uint64_t next_frame = 0;
  auto frames_due = [&](double t) -> Error {
    while (opts.on_frame && opts.frame_fps > 0.0 && static_cast<double>(next_frame) / opts.frame_fps <= t + 1e-9) {
      if (Error e = opts.on_frame(sim)) return e;
      ++next_frame;
    }
    return {};
  };
  if (Error e = frames_due(0.0)) return e;

  std::string buf;
  buf.reserve(1 << 20);
  int last_progress = -1;
  std::uint64_t log_rows = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    session->step();
    const sim::StepRecord& r = sim.record();
    // Log rows.
    if (write_log && (k + 1) % decim == 0) {
      for (int i = 0; i < n; ++i) append_row(buf, r.agents[static_cast<std::size_t>(i)], r.t, i, motors);
      log_rows += static_cast<std::uint64_t>(n);
      if (buf.size() > (1u << 20)) {
        if (!log_file.write(buf)) return Error{"write to log.csv failed"};
        buf.clear();
      }
    }
    if (Error e = frames_due(sim.time())) return e;
    if (opts.progress) {
      const int p = static_cast<int>(200.0 * static_cast<double>(k + 1) / static_cast<double>(steps));
      if (p != last_progress) {
        last_progress = p;
        opts.progress(static_cast<double>(k + 1) / static_cast<double>(steps));
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (opts.on_finish) opts.on_finish(sim);
  out = session->summary();
  out.scenario = sc.name;
  out.source = sc.source;
  out.wall_time = wall;
  out.real_time_factor = out.wall_time > 0.0 ? out.sim_time / out.wall_time : 0.0;
  out.log_rows = log_rows;

  // Commit the outputs.
  if (Error e = rec.close()) return e;
  if (write_log) {
    if (!log_file.write(buf)) return Error{"write to log.csv failed"};
    if (Error e = log_file.commit("write to log.csv failed")) return e;
  }
  if (write_files) {
    AtomicFile js;
    if (Error e = js.open(fs::path(opts.out_dir) / "summary.json")) return e;
    if (!js.write(summary_json(out))) return Error{"write to summary.json failed"};
    if (Error e = js.commit("write to summary.json failed")) return e;
  }
  return {};
}

std::string summary_json(const RunSummary& s) {
  std::string o = "{\n";
  auto kv = [&](const char* k, const std::string& v, bool comma = true) {
    o += "  \"";
    o += k;
    o += "\": ";
    o += v;
    o += comma ? ",\n" : "\n";
  };
  kv("scenario", json_str(s.scenario));
  kv("source", json_str(s.source));
  kv("agents", std::to_string(s.agents));
  kv("steps", std::to_string(s.steps));
  kv("sim_time_s", json_num(s.sim_time));
  kv("violations", std::to_string(s.violations));
  kv("min_separation_m", sep_json(s.min_separation));
  kv("min_wall_clearance_m", json_num(s.min_clearance));
  kv("stalls", std::to_string(s.stalls));
  kv("stall_time_s", json_num(s.stall_time));
  kv("stalled_max", std::to_string(s.stalled_max));
  kv("torque_reserve_exceeded_steps", std::to_string(s.torque_reserve_steps));
  kv("torque_reserve_exceeded_s", json_num(static_cast<double>(s.torque_reserve_steps) * s.control_period));
  kv("thrust_axis_exceeded_steps", std::to_string(s.thrust_axis_steps));
  kv("thrust_axis_exceeded_s", json_num(static_cast<double>(s.thrust_axis_steps) * s.control_period));
  kv("movers", std::to_string(s.movers));
  kv("mover_bound_exceeded", std::to_string(s.mover_bound_exceeded));
  kv("mover_cornered", std::to_string(s.mover_cornered));
  kv("min_mover_clearance_m", sep_json(s.min_mover_clearance));
  kv("settle_tolerance_m", json_num(s.settle_tolerance));
  kv("commands_applied", std::to_string(s.commands_applied));
  kv("log_rows", std::to_string(s.log_rows));
  kv("wall_time_s", json_num(s.wall_time));
  kv("real_time_factor", json_num(s.real_time_factor));
  kv("step_time_mean_s", json_num(s.step_time_mean));
  kv("step_time_max_s", json_num(s.step_time_max));
  kv("governor_time_mean_s", json_num(s.gov_time_mean));
  kv("governor_time_max_s", json_num(s.gov_time_max));
  kv("governor_step_time_mean_s", json_num(s.gov_step_mean));
  kv("governor_step_time_max_s", json_num(s.gov_step_max));
  o += "  \"per_agent\": [\n";
  for (std::size_t i = 0; i < s.per_agent.size(); ++i) {
    const AgentSummary& a = s.per_agent[i];
    o += "    {\"agent\": " + std::to_string(i) + ", \"name\": " + json_str(a.name) +
         ", \"violations\": " + std::to_string(a.violations) + ", \"min_separation_m\": " + sep_json(a.min_separation) +
         ", \"min_wall_clearance_m\": " + json_num(a.min_clearance) + ", \"stalls\": " + std::to_string(a.stalls) +
         ", \"stall_time_s\": " + json_num(a.stall_time) +
         ", \"torque_reserve_exceeded_steps\": " + std::to_string(a.torque_reserve_steps) +
         ", \"thrust_axis_exceeded_steps\": " + std::to_string(a.thrust_axis_steps) +
         ", \"governor_time_mean_s\": " + json_num(a.gov_time_mean) +
         ", \"governor_time_max_s\": " + json_num(a.gov_time_max) + ", \"settling\": [";
    for (std::size_t k = 0; k < a.settles.size(); ++k) {
      const Settle& st = a.settles[k];
      o += std::string(k ? ", " : "") + "{\"t_change_s\": " + json_num(st.t_change) + ", \"target_m\": [" +
           json_num(st.target.x()) + ", " + json_num(st.target.y()) + ", " + json_num(st.target.z()) +
           "], \"settling_time_s\": " + (st.time ? json_num(*st.time) : std::string("null")) + "}";
    }
    o += std::string("]}") + (i + 1 < s.per_agent.size() ? ",\n" : "\n");
  }
  o += "  ]\n}\n";
  return o;
}

std::string summary_text(const RunSummary& s) {
  char buf[1024];
  int settled = 0, changes = 0;
  double worst = 0.0;
  for (const AgentSummary& a : s.per_agent)
    for (const Settle& st : a.settles) {
      ++changes;
      if (st.time) {
        ++settled;
        worst = std::max(worst, *st.time);
      }
    }
  char sep[64];
  if (s.min_separation >= 1e8) std::snprintf(sep, sizeof sep, "no pair within search radius");
  else std::snprintf(sep, sizeof sep, "%.3f m", s.min_separation);
  std::snprintf(buf, sizeof buf,
                "scenario %s: %d agents, %.2f s simulated in %.2f s wall (real-time factor %.1fx)\n"
                "  violations: %llu   min separation: %s   min wall clearance: %.3f m\n"
                "  target changes settled within %.3f m: %d of %d (slowest %.2f s)\n"
                "  stalls: %llu (%.1f agent-s, at most %d agents at once)\n"
                "  inner loop: torque reserve exceeded %.3f agent-s, thrust axis exceeded %.3f agent-s\n"
                "  governor update: mean %.2f us, max %.2f us per agent; step mean %.3f ms\n",
                s.scenario.c_str(), s.agents, s.sim_time, s.wall_time, s.real_time_factor,
                static_cast<unsigned long long>(s.violations), sep, s.min_clearance, s.settle_tolerance, settled,
                changes, worst, static_cast<unsigned long long>(s.stalls), s.stall_time, s.stalled_max,
                static_cast<double>(s.torque_reserve_steps) * s.control_period,
                static_cast<double>(s.thrust_axis_steps) * s.control_period, s.gov_time_mean * 1e6,
                s.gov_time_max * 1e6, s.step_time_mean * 1e3);
  std::string out = buf;
  if (s.movers > 0) {
    // Movers (docs/theory.md §15): a bound exceeded voids the guarantee and is said so.
    std::snprintf(buf, sizeof buf, "  movers: %d   min clearance to a mover: %.3f m   bound exceeded: %llu steps%s\n",
                  s.movers, s.min_mover_clearance, static_cast<unsigned long long>(s.mover_bound_exceeded),
                  s.mover_bound_exceeded > 0 ? " (WARNING: a mover broke its stated bound)" : "");
    out += buf;
    if (s.mover_cornered > 0) {
      std::snprintf(buf, sizeof buf,
                    "  WARNING: cornered by a mover for %llu agent-steps (no room to retreat, contact possible)\n",
                    static_cast<unsigned long long>(s.mover_cornered));
      out += buf;
    }
  }
  return out;
}

}  // namespace derg::scenario
