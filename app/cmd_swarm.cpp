// derg agent, derg swarm and derg crazyswarm: the swarm over DDS (docs/dds.md).
//   derg agent SCENARIO --id I [--domain N] [--run R]   one drone: its governor and dynamics
//   derg swarm SCENARIO --dds --out DIR [options]        N agent processes and the coordinator
//   derg crazyswarm --crazyflies FILE [options]          the governors for a Crazyswarm2 server
// Exit codes: 0 ok, 1 run or output error (an agent lost, a timeout), 2 invalid scenario or usage,
// 3 violations with --fail-on-violation.
#include "app/commands.h"

#include "core/dds/crazyswarm.h"
#include "core/dds/dds_transport.h"
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace derg::app {

namespace {

bool parse_int(const char* s, long long& out) {
  char* end = nullptr;
  out = std::strtoll(s, &end, 10);
  return end && end != s && *end == '\0';
}
bool parse_u64(const char* s, std::uint64_t& out) {
  if (!s || *s == '-') return false;
  char* end = nullptr;
  out = std::strtoull(s, &end, 10);
  return end && end != s && *end == '\0';
}
bool parse_num(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end && end != s && *end == '\0';
}

bool load(const std::string& path, scenario::Scenario& sc) {
  Error err;
  sc = path.empty() ? scenario::load_default_scenario(err) : scenario::load_scenario(path, err);
  if (!err.ok()) {
    std::fprintf(stderr, "%s\n", err.str().c_str());
    return false;
  }
  return true;
}

void agent_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: derg agent [SCENARIO.yaml] --id I [options]\n"
               "One drone of a DDS swarm (docs/dds.md): its governor and, in simulation, its dynamics.\n"
               "It waits for the coordinator (derg swarm), steps on its ticks and exits when the run ends.\n\n"
               "options:\n"
               "  --id I             agent index in the scenario, 0-based (required)\n"
               "  --domain N         DDS domain id, [0, %d] (default %d)\n"
               "  --run R            run id shared with the coordinator; other runs' samples are rejected\n"
               "                     (default 1)\n"
               "  --seed K           override the scenario's seed (as derg run --seed)\n"
               "  --idle-timeout S   give up after S s without the coordinator (default 20)\n"
               "  --crash-at-step K  fault tests: end the process abruptly at step K\n"
               "  --free-running     step on the wall clock from the coordinator's start time (derg swarm\n"
               "                     --free-running); default: lock-step on the coordinator's ticks\n"
               "  --verbose          report rejected samples on stderr\n",
               dds::kMaxDomain, dds::kDefaultDomain);
}

void swarm_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: derg swarm [SCENARIO.yaml] --dds [options]\n"
               "Runs the scenario as one process per drone (derg agent) plus this coordinator, over DDS on\n"
               "the loopback interface, in lock-step: the same log.csv and summary.json as derg run, and a\n"
               "\"dds\" section (latency percentiles, rejected samples) in summary.json (docs/dds.md).\n\n"
               "options:\n"
               "  --dds                the transport (required: the only one)\n"
               "  --out DIR            output folder (default ./derg-out)\n"
               "  --domain N           DDS domain id, [0, %d] (default %d)\n"
               "  --duration S         override the scenario's duration, s, (0, 3600]\n"
               "  --seed K             override the scenario's seed\n"
               "  --step-timeout S     fail when a step's states take longer (default 10)\n"
               "  --start-timeout S    fail when the agents are not ready in time (default 30)\n"
               "  --free-running       agents step on the wall clock and hear what DDS delivers (best\n"
               "                       effort, keep last 1); a lost agent is reported, the run goes on;\n"
               "                       they also take targets from a viewer (derg gui --dds)\n"
               "  --until-stopped      with --free-running: fly past the scenario's duration until SIGINT\n"
               "                       (Ctrl-C) or SIGTERM, then end the run and write the outputs\n"
               "  --run R              run id (default: a random one); samples of other runs are rejected\n"
               "  --crash-agent I      fault tests: agent I ends abruptly at --crash-step (default 0)\n"
               "  --crash-step K\n"
               "  --fail-on-violation  exit with code 3 if any safety violation occurred\n"
               "  --quiet              no summary on stdout\n"
               "exit: 0 ok, 1 run error (agent lost, timeout, output), 2 invalid scenario or usage, 3 violation\n",
               dds::kMaxDomain, dds::kDefaultDomain);
}

}  // namespace

int cmd_agent(int argc, char** argv) {
  std::string path;
  long long id = -1, seed = -1;
  dds::AgentOptions opt;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](const char* name) -> const char* {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "derg agent: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++k];
    };
    long long v = 0;
    double d = 0.0;
    if (a == "--help" || a == "-h") {
      agent_usage(stdout);
      return 0;
    } else if (a == "--id") {
      const char* s = value("--id");
      if (!s || !parse_int(s, id) || id < 0) {
        std::fprintf(stderr, "derg agent: --id expects a non-negative integer\n");
        return 2;
      }
    } else if (a == "--domain") {
      const char* s = value("--domain");
      if (!s || !parse_int(s, v) || v < 0 || v > dds::kMaxDomain) {
        std::fprintf(stderr, "derg agent: --domain expects an integer in [0, %d]\n", dds::kMaxDomain);
        return 2;
      }
      opt.domain = static_cast<int>(v);
    } else if (a == "--run") {
      const char* s = value("--run");
      if (!s || !parse_u64(s, opt.run) || opt.run == dds::kHello) {
        std::fprintf(stderr, "derg agent: --run expects an unsigned integer below 2^64 - 1\n");
        return 2;
      }
    } else if (a == "--seed") {
      const char* s = value("--seed");
      if (!s || !parse_int(s, seed) || seed < 0) {
        std::fprintf(stderr, "derg agent: --seed expects a non-negative integer\n");
        return 2;
      }
    } else if (a == "--idle-timeout") {
      const char* s = value("--idle-timeout");
      if (!s || !parse_num(s, d) || !(d > 0.0 && d <= 3600.0)) {
        std::fprintf(stderr, "derg agent: --idle-timeout expects seconds in (0, 3600]\n");
        return 2;
      }
      opt.idle_timeout = d;
    } else if (a == "--crash-at-step") {
      const char* s = value("--crash-at-step");
      if (!s || !parse_int(s, v) || v < 0) {
        std::fprintf(stderr, "derg agent: --crash-at-step expects a non-negative integer\n");
        return 2;
      }
      opt.crash_at_step = v;
    } else if (a == "--verbose") {
      opt.verbose = true;
    } else if (a == "--free-running") {
      opt.free_running = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "derg agent: unknown option '%s'\n\n", a.c_str());
      agent_usage(stderr);
      return 2;
    } else if (path.empty()) {
      path = a;
    } else {
      std::fprintf(stderr, "derg agent: more than one scenario given\n");
      return 2;
    }
  }
  if (id < 0) {
    std::fprintf(stderr, "derg agent: --id is required\n");
    return 2;
  }
  scenario::Scenario sc;
  if (!load(path, sc)) return 2;
  if (seed >= 0) sc.sim.seed = static_cast<std::uint64_t>(seed);
  if (id >= static_cast<long long>(sc.sim.agents.size())) {
    std::fprintf(stderr, "derg agent: --id %lld: the scenario has %zu agents\n", id, sc.sim.agents.size());
    return 2;
  }
  if (const Error e = dds::run_agent(sc, static_cast<int>(id), opt)) {
    std::fprintf(stderr, "derg agent %lld: %s\n", id, e.message.c_str());
    return 1;
  }
  return 0;
}

namespace {

// The agent processes of one swarm: started by fork/exec, killed with the coordinator (each
// asks the kernel for SIGKILL when its parent dies, so none outlives a crashed coordinator).
class Children {
 public:
  ~Children() { kill_all(); }
  // ignore_sigint: the agent ignores SIGINT, so that a Ctrl-C at the terminal (sent to the whole
  // foreground process group) reaches only the coordinator, which then ends the run for all.
  Error spawn(const std::vector<std::string>& args, bool ignore_sigint = false) {
    std::vector<char*> argv;
    for (const std::string& s : args) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) {
      return Error{"fork failed"};
    }
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(71);
      if (ignore_sigint) signal(SIGINT, SIG_IGN);  // kept across execv
      execv("/proc/self/exe", argv.data());
      _exit(72);
    }
    pids_.push_back(pid);
    status_.push_back(-1);
    return {};
  }
  // The first agent that ended before the run did, as a message; empty when all run.
  std::string lost() {
    for (std::size_t i = 0; i < pids_.size(); ++i) {
      if (status_[i] != -1) continue;
      int st = 0;
      if (waitpid(pids_[i], &st, WNOHANG) == pids_[i]) {
        status_[i] = st;
        if (WIFSIGNALED(st))
          return "agent " + std::to_string(i) + " was killed by signal " + std::to_string(WTERMSIG(st));
        return "agent " + std::to_string(i) + " exited with status " + std::to_string(WEXITSTATUS(st));
      }
    }
    return {};
  }
  // Waits up to `timeout` s for every agent to exit; then kills the rest. True when all exited
  // with status 0 by themselves.
  bool join(double timeout) {
    const auto t0 = std::chrono::steady_clock::now();
    bool ok = true;
    for (std::size_t i = 0; i < pids_.size(); ++i) {
      while (status_[i] == -1) {
        int st = 0;
        if (waitpid(pids_[i], &st, WNOHANG) == pids_[i]) {
          status_[i] = st;
          break;
        }
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      if (status_[i] == -1 || !WIFEXITED(status_[i]) || WEXITSTATUS(status_[i]) != 0) ok = false;
    }
    kill_all();
    return ok;
  }
  void kill_all() {
    for (std::size_t i = 0; i < pids_.size(); ++i)
      if (status_[i] == -1) {
        kill(pids_[i], SIGKILL);
        int st = 0;
        waitpid(pids_[i], &st, 0);
        status_[i] = st;
      }
  }

 private:
  std::vector<pid_t> pids_;
  std::vector<int> status_;
};

// --until-stopped: SIGINT or SIGTERM ends the run at the next step.
volatile std::sig_atomic_t g_stop_swarm = 0;
void on_stop_signal(int) { g_stop_swarm = 1; }

}  // namespace

int cmd_swarm(int argc, char** argv) {
  std::string path, out_dir = "derg-out";
  bool dds_on = false, quiet = false, fail_on_violation = false, free_running = false, until_stopped = false;
  long long domain = dds::kDefaultDomain, seed = -1, crash_agent = 0, crash_step = -1;
  double duration = 0.0, step_timeout = 10.0, start_timeout = 30.0;
  std::uint64_t run = 0;  // 0: a random one
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](const char* name) -> const char* {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "derg swarm: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++k];
    };
    auto seconds = [&](const char* name, double& out, double hi) {
      const char* s = value(name);
      if (!s || !parse_num(s, out) || !(out > 0.0 && out <= hi)) {
        std::fprintf(stderr, "derg swarm: %s expects seconds in (0, %g]\n", name, hi);
        return false;
      }
      return true;
    };
    auto integer = [&](const char* name, long long& out, long long lo, long long hi) {
      const char* s = value(name);
      if (!s || !parse_int(s, out) || out < lo || out > hi) {
        std::fprintf(stderr, "derg swarm: %s expects an integer in [%lld, %lld]\n", name, lo, hi);
        return false;
      }
      return true;
    };
    if (a == "--help" || a == "-h") {
      swarm_usage(stdout);
      return 0;
    } else if (a == "--dds") {
      dds_on = true;
    } else if (a == "--out") {
      const char* s = value("--out");
      if (!s) return 2;
      out_dir = s;
    } else if (a == "--domain") {
      if (!integer("--domain", domain, 0, dds::kMaxDomain)) return 2;
    } else if (a == "--seed") {
      if (!integer("--seed", seed, 0, (1LL << 62))) return 2;
    } else if (a == "--duration") {
      if (!seconds("--duration", duration, scenario::kMaxDuration)) return 2;
    } else if (a == "--step-timeout") {
      if (!seconds("--step-timeout", step_timeout, 3600.0)) return 2;
    } else if (a == "--start-timeout") {
      if (!seconds("--start-timeout", start_timeout, 3600.0)) return 2;
    } else if (a == "--run") {
      const char* s = value("--run");
      if (!s || !parse_u64(s, run) || run == 0 || run == dds::kHello) {
        std::fprintf(stderr, "derg swarm: --run expects an integer in [1, 2^64 - 2]\n");
        return 2;
      }
    } else if (a == "--crash-agent") {
      if (!integer("--crash-agent", crash_agent, 0, scenario::kMaxAgents)) return 2;
    } else if (a == "--crash-step") {
      if (!integer("--crash-step", crash_step, 0, 1LL << 40)) return 2;
    } else if (a == "--fail-on-violation") {
      fail_on_violation = true;
    } else if (a == "--free-running") {
      free_running = true;
    } else if (a == "--until-stopped") {
      until_stopped = true;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "derg swarm: unknown option '%s'\n\n", a.c_str());
      swarm_usage(stderr);
      return 2;
    } else if (path.empty()) {
      path = a;
    } else {
      std::fprintf(stderr, "derg swarm: more than one scenario given\n");
      return 2;
    }
  }
  if (!dds_on) {
    std::fprintf(stderr, "derg swarm: give --dds (the transport between the processes)\n");
    return 2;
  }
  if (until_stopped && !free_running) {
    std::fprintf(stderr,
                 "derg swarm: --until-stopped needs --free-running (a lock-step run plays the scenario's "
                 "duration)\n");
    return 2;
  }
  scenario::Scenario sc;
  if (!load(path, sc)) return 2;
  if (duration > 0.0) sc.duration = duration;
  if (seed >= 0) sc.sim.seed = static_cast<std::uint64_t>(seed);
  const int n = static_cast<int>(sc.sim.agents.size());
  if (std::string e = dds::check_script(sc, true); !e.empty()) {
    std::fprintf(stderr, "derg swarm: %s\n", e.c_str());
    return 2;
  }
  if (crash_step >= 0 && crash_agent >= n) {
    std::fprintf(stderr, "derg swarm: --crash-agent %lld: the scenario has %d agents\n", crash_agent, n);
    return 2;
  }
  // A run id of this run only: samples of other runs in the same domain are rejected.
  if (run == 0) {
    std::random_device rd;
    run = ((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(getpid())) >> 1;
    if (run == 0) run = 1;
  }

  dds::DdsCoordinator coord;
  if (const Error e = coord.open(static_cast<int>(domain), run, n, free_running, sc.sim.control_rate)) {
    std::fprintf(stderr, "derg swarm: %s\n", e.message.c_str());
    return 1;
  }
  coord.step_timeout = step_timeout;
  Children kids;
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> args = {"derg",
                                     "agent",
                                     path.empty() ? std::string() : path,
                                     "--id",
                                     std::to_string(i),
                                     "--domain",
                                     std::to_string(domain),
                                     "--run",
                                     std::to_string(run),
                                     "--idle-timeout",
                                     std::to_string(std::max(step_timeout, start_timeout) + 5.0)};
    if (path.empty()) args.erase(args.begin() + 2);
    if (seed >= 0) args.insert(args.end(), {"--seed", std::to_string(seed)});
    if (free_running) args.push_back("--free-running");
    if (crash_step >= 0 && i == crash_agent) args.insert(args.end(), {"--crash-at-step", std::to_string(crash_step)});
    if (const Error e = kids.spawn(args, until_stopped)) {
      std::fprintf(stderr, "derg swarm: %s\n", e.message.c_str());
      return 1;
    }
  }
  coord.watchdog = [&kids]() { return kids.lost(); };
  {
    std::vector<Vec3> p0;
    for (const sim::AgentSetup& a : sc.sim.agents)
      p0.push_back(a.landed ? Vec3(a.p0.x(), a.p0.y(), sc.sim.world.room.min.z()) : a.p0);
    coord.initial_positions(p0);
  }
  if (const Error e = coord.wait_ready(start_timeout)) {
    std::fprintf(stderr, "derg swarm: %s\n", e.message.c_str());
    return 1;
  }
  dds::SwarmRunOptions ro;
  ro.out_dir = out_dir;
  ro.extra_json = [&coord]() { return coord.summary_json(); };
  void (*old_int)(int) = SIG_DFL;
  void (*old_term)(int) = SIG_DFL;
  if (until_stopped) {
    g_stop_swarm = 0;
    old_int = std::signal(SIGINT, on_stop_signal);
    old_term = std::signal(SIGTERM, on_stop_signal);
    ro.stop = []() { return g_stop_swarm != 0; };
    if (!quiet) std::printf("derg swarm: flying until stopped (Ctrl-C or SIGTERM)\n");
    std::fflush(stdout);
  }
  scenario::RunSummary sum;
  const Error run_error = dds::run_swarm(sc, coord, ro, sum);
  if (until_stopped) {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
  }
  const bool ok = run_error.ok();
  coord.finish();
  const bool clean = kids.join(5.0);
  if (!ok) {
    std::fprintf(stderr, "derg swarm: %s\n", run_error.message.c_str());
    return 1;
  }
  if (!clean) std::fprintf(stderr, "derg swarm: some agent processes did not exit cleanly\n");
  // Free-running, an agent lost during the run is part of the result (summary.json "lost_agents").
  const bool clean_enough = clean || free_running;
  if (!quiet) {
    std::printf("%s", scenario::summary_text(sum).c_str());
    std::printf("  DDS: %d agent processes, exchange latency p50 %.1f us, p99 %.1f us, %llu samples rejected\n", n,
                coord.exchange_latency(0.5) * 1e6, coord.exchange_latency(0.99) * 1e6,
                static_cast<unsigned long long>(coord.rejected_total()));
    std::printf("  outputs: %s/log.csv, %s/summary.json\n", out_dir.c_str(), out_dir.c_str());
  }
  if (fail_on_violation && sum.violations > 0) return 3;
  return clean_enough ? 0 : 1;
}

namespace {

void crazyswarm_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: derg crazyswarm (--crazyflies crazyflies.yaml | SCENARIO.yaml) [options]\n"
               "The governors of a Crazyswarm2 swarm, over DDS with ROS 2's wire names and no ROS\n"
               "installation (docs/dds.md \"Crazyswarm2\"): reads rt/poses\n"
               "(motion_capture_tracking_interfaces/msg/NamedPoseArray), publishes each robot's applied\n"
               "reference on rt/NAME/cmd_position (crazyflie_interfaces/msg/Position) at the control rate.\n"
               "Robot names: the crazyflies.yaml robots (enabled ones) or the scenario's agents.\n\n"
               "options:\n"
               "  --crazyflies FILE   Crazyswarm2 crazyflies.yaml (default room and governor settings)\n"
               "  --inputs FILE       targets over time (derg input file: t_s,agent,x_m,y_m,z_m)\n"
               "  --duration S        how long the bridge runs, s (default: the scenario's, 60 with\n"
               "                      --crazyflies)\n"
               "  --domain N          DDS domain id, [0, %d] (default %d)\n"
               "  --start-timeout S   wait this long for every robot's pose (default 10)\n"
               "  --run R             run id of derg's viewer topics (default: from the clock, printed)\n"
               "  --no-viewer         do not publish derg_agent_state / derg_exchange or read\n"
               "                      derg_target (by default `derg gui --dds` views and steers the\n"
               "                      bridge's robots, docs/dds.md \"The GUI on the bridge\")\n"
               "  --quiet             no report on stdout\n",
               dds::kMaxDomain, dds::kDefaultDomain);
}

}  // namespace

int cmd_crazyswarm(int argc, char** argv) {
  std::string path, crazyflies, inputs;
  long long domain = dds::kDefaultDomain;
  double duration = 0.0;
  bool quiet = false;
  dds::BridgeOptions opt;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](const char* name) -> const char* {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "derg crazyswarm: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++k];
    };
    const char* v = nullptr;
    if (a == "--help" || a == "-h") {
      crazyswarm_usage(stdout);
      return 0;
    } else if (a == "--crazyflies" || a == "--inputs") {
      if (!(v = value(a.c_str()))) return 2;
      (a == "--inputs" ? inputs : crazyflies) = v;
    } else if (a == "--domain") {
      if (!(v = value("--domain")) || !parse_int(v, domain) || domain < 0 || domain > dds::kMaxDomain) {
        std::fprintf(stderr, "derg crazyswarm: --domain expects an integer in [0, %d]\n", dds::kMaxDomain);
        return 2;
      }
    } else if (a == "--duration" || a == "--start-timeout") {
      double d = 0.0;
      if (!(v = value(a.c_str())) || !parse_num(v, d) || !(d > 0.0 && d <= scenario::kMaxDuration)) {
        std::fprintf(stderr, "derg crazyswarm: %s expects seconds in (0, 3600]\n", a.c_str());
        return 2;
      }
      (a == "--duration" ? duration : opt.start_timeout) = d;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (a == "--no-viewer") {
      opt.viewer_topics = false;
    } else if (a == "--run") {
      if (!(v = value("--run")) || !parse_u64(v, opt.run) || opt.run == 0 || opt.run == dds::kHello) {
        std::fprintf(stderr, "derg crazyswarm: --run expects an integer in [1, 2^64 - 2]\n");
        return 2;
      }
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "derg crazyswarm: unknown option '%s'\n\n", a.c_str());
      crazyswarm_usage(stderr);
      return 2;
    } else if (path.empty()) {
      path = a;
    } else {
      std::fprintf(stderr, "derg crazyswarm: more than one scenario given\n");
      return 2;
    }
  }
  if (path.empty() == crazyflies.empty()) {
    std::fprintf(stderr, "derg crazyswarm: give either --crazyflies FILE or a SCENARIO\n");
    return 2;
  }
  scenario::Scenario sc;
  if (!crazyflies.empty()) {
    // The robots of crazyflies.yaml in the default room, flying (their poses say where they are).
    Error err;
    const std::string abs = std::filesystem::absolute(crazyflies).string();
    std::string text = "version: 1\nname: crazyswarm\nduration: 60\ncrazyflies: {file: \"";
    for (char c : abs) text += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    text += "\"}\n";
    sc = scenario::load_scenario_from_string(text, crazyflies, err);
    if (!err.ok()) {
      std::fprintf(stderr, "%s\n", err.str().c_str());
      return 2;
    }
  } else if (!load(path, sc)) {
    return 2;
  }
  if (duration > 0.0) sc.duration = duration;
  opt.domain = static_cast<int>(domain);
  if (!inputs.empty()) {
    Error err;
    sc.script = scenario::read_inputs(inputs, static_cast<int>(sc.sim.agents.size()), err);
    if (!err.ok()) {
      std::fprintf(stderr, "%s\n", err.str().c_str());
      return 2;
    }
  }
  dds::BridgeReport rep;
  if (opt.viewer_topics && !quiet) {
    std::printf("derg crazyswarm: viewer topics on domain %d (derg gui --dds --domain %d)\n", opt.domain, opt.domain);
    std::fflush(stdout);
  }
  const Error bridge_error = dds::run_crazyswarm_bridge(sc, opt, rep);
  const bool ok = bridge_error.ok();
  if (!quiet || !ok)
    std::printf(
        "derg crazyswarm: %zu robots, %llu steps, %llu setpoints, %llu pose arrays, %llu targets, %llu late "
        "steps, min separation %.3f m; run %llu, %llu viewer targets (%llu refused)\n",
        sc.sim.agents.size(), static_cast<unsigned long long>(rep.steps),
        static_cast<unsigned long long>(rep.setpoints), static_cast<unsigned long long>(rep.pose_updates),
        static_cast<unsigned long long>(rep.commands), static_cast<unsigned long long>(rep.late_steps),
        rep.min_separation, static_cast<unsigned long long>(rep.run),
        static_cast<unsigned long long>(rep.viewer_targets), static_cast<unsigned long long>(rep.viewer_rejected));
  if (!ok) {
    std::fprintf(stderr, "derg crazyswarm: %s\n", bridge_error.message.c_str());
    return 1;
  }
  return 0;
}

}  // namespace derg::app
