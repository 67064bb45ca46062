#include "core/dds/swarm_run.h"

#include "core/scenario/inputs.h"
#include "core/scenario/runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

namespace derg::dds {

namespace fs = std::filesystem;

LocalAgents::LocalAgents(const sim::SimConfig& cfg) {
  for (int i = 0; i < static_cast<int>(cfg.agents.size()); ++i) agents_.push_back(std::make_unique<AgentCore>(cfg, i));
  all_.resize(agents_.size());
}

Error LocalAgents::step(std::uint64_t k, std::span<const scenario::TargetCommand> cmds, std::vector<AgentPart>& parts) {
  const std::size_t n = agents_.size();
  for (const scenario::TargetCommand& c : cmds) {
    if (c.agent < 0 || c.agent >= static_cast<int>(n)) continue;
    (void)agents_[static_cast<std::size_t>(c.agent)]->apply(c);  // refused kinds are checked before the run
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (agents_[i]->step_count() != k) {
      return Error{"agent " + std::to_string(i) + " is at step " + std::to_string(agents_[i]->step_count()) + ", not " +
                   std::to_string(k)};
    }
    all_[i] = agents_[i]->governor_phase();
  }
  for (std::size_t i = 0; i < n; ++i)
    if (agents_[i]->governed()) agents_[i]->exchange(all_);
  parts.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    agents_[i]->physics_phase();
    parts[i].rec = agents_[i]->record();
    parts[i].sub = agents_[i]->substeps();
    parts[i].wall_violations = agents_[i]->wall_violations();
  }
  return {};
}

std::string check_script(const scenario::Scenario& sc, bool use_script) {
  for (const sim::AgentSetup& a : sc.sim.agents)
    if (a.params.type == model::VehicleType::Hexrotor)
      return "the hexrotor (vehicle.type: hexrotor) flies in the simulator only: derg's wire carries four motor "
             "thrusts per agent (docs/dds.md \"Limits\")";
  if (!use_script) return {};
  for (const scenario::TargetCommand& c : sc.script)
    if (!command_supported(c.kind)) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "the script's command at t = %g s is a %s command, which is not carried to the agents "
                    "(targets, land and emergency stop are; docs/dds.md \"Limits\")",
                    c.t, scenario::command_kind_word(c.kind));
      return buf;
    }
  return {};
}

namespace {

// Writes text to path through a temporary file renamed into place.
Error write_file(const fs::path& path, const std::string& text) {
  fs::path tmp = path;
  tmp += ".part";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.flush();
    if (!f) {
      return Error{"cannot write '" + tmp.string() + "'"};
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    return Error{"cannot write '" + path.string() + "': " + ec.message()};
  }
  return {};
}

}  // namespace

Error run_swarm(const scenario::Scenario& sc, SwarmTransport& transport, const SwarmRunOptions& opt,
                scenario::RunSummary& out) {
  out = scenario::RunSummary{};
  if (std::string e = check_script(sc, opt.use_script); !e.empty()) {
    return Error{e};
  }
  const int n = static_cast<int>(sc.sim.agents.size());
  const double rate = sc.sim.control_rate;
  const double dt = 1.0 / rate;
  const auto steps = opt.stop ? std::numeric_limits<std::uint64_t>::max()
                              : static_cast<std::uint64_t>(std::ceil(sc.duration * rate - 1e-9));
  const auto decim = static_cast<std::uint64_t>(std::max(1L, std::lround(rate / std::max(sc.outputs.log_rate, 1e-9))));
  // The script in the order scenario::CommandQueue applies it.
  const scenario::CommandQueue queue(opt.use_script ? sc.script : std::vector<scenario::TargetCommand>{});
  const std::vector<scenario::TargetCommand>& cmds = queue.commands();
  std::size_t next = 0;
  SwarmRecord record(sc);
  std::vector<AgentPart> parts(static_cast<std::size_t>(n));
  std::vector<scenario::TargetCommand> due;
  const bool write_log = !opt.out_dir.empty() && sc.outputs.log_csv;
  std::string log;
  if (write_log) log = scenario::log_csv_header();
  std::uint64_t log_rows = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    if (opt.stop && opt.stop()) break;
    // Due commands: time ≤ the step's start time (scenario::CommandQueue::apply_due); the ones
    // scenario::apply_command would refuse are not sent and not counted.
    const double now = static_cast<double>(k) * dt;
    due.clear();
    while (next < cmds.size() && cmds[next].t <= now) {
      const scenario::TargetCommand& c = cmds[next++];
      if (c.agent < 0 || c.agent >= n) continue;
      if (c.kind == scenario::CommandKind::Target && !c.r.allFinite()) continue;
      due.push_back(c);
      record.count_command();
    }
    const auto s0 = std::chrono::steady_clock::now();
    if (const Error e = transport.step(k, due, parts)) return Error{"step " + std::to_string(k) + ": " + e.message};
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    const sim::StepRecord& r = record.step(k, parts, secs);
    if (write_log && (k + 1) % decim == 0) {
      for (int i = 0; i < n; ++i) scenario::append_log_row(log, r.agents[static_cast<std::size_t>(i)], r.t, i);
      log_rows += static_cast<std::uint64_t>(n);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out = record.summary();
  out.scenario = sc.name;
  out.source = sc.source;
  out.wall_time = wall;
  out.real_time_factor = wall > 0.0 ? out.sim_time / wall : 0.0;
  out.log_rows = log_rows;
  if (opt.out_dir.empty()) return {};
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) {
    return Error{"cannot create output folder '" + opt.out_dir + "': " + ec.message()};
  }
  if (write_log)
    if (Error e = write_file(fs::path(opt.out_dir) / "log.csv", log)) return e;
  std::string js = scenario::summary_json(out);
  if (opt.extra_json) {
    const std::string extra = opt.extra_json();
    const std::size_t close = js.rfind("\n}");
    if (!extra.empty() && close != std::string::npos) js.insert(close, ",\n  " + extra);
  }
  return write_file(fs::path(opt.out_dir) / "summary.json", js);
}

}  // namespace derg::dds
