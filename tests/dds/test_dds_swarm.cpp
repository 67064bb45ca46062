// derg swarm --dds: one process per agent plus the coordinator over Cyclone DDS on loopback
// (docs/dds.md). A lock-step run gives the same log.csv and summary.json as `derg run`, with 4
// and 16 agent processes and both protocols; samples of another run, of an unknown sender or
// with a non-finite field are rejected and counted without changing the run; a killed agent
// ends the run with an error naming it, and no process is left behind.
//
// Every process is started in its own process group and killed with it when a test's time
// runs out. Each test uses its own DDS domain.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/dds/crazyswarm.h"
#include "core/dds/dds_transport.h"
#include "core/dds/swarm_viewer.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/sim/simulation.h"
#include "tests/dds/summary_compare.h"
#include "tests/scenario/test_util.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace derg::dds {
namespace {

std::string data(const std::string& name) { return std::string(DERG_TEST_DATA) + "/dds/" + name; }

struct Proc {
  int status = -1;  // waitpid status; -1: timed out (killed)
  double seconds = 0.0;
  std::string err;  // stderr
};

// Runs DERG_EXE with args in a new process group, stderr to a file; kills the group after
// `timeout` s. `during` is called about every 5 ms while it runs.
Proc run_derg(const std::vector<std::string>& args, double timeout, const std::string& err_file,
              const std::function<void()>& during = {}) {
  std::vector<std::string> all = {DERG_EXE};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : all) argv.push_back(s.data());
  argv.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (std::FILE* f = std::freopen(err_file.c_str(), "w", stderr); !f) _exit(99);
    std::freopen("/dev/null", "w", stdout);
    execv(DERG_EXE, argv.data());
    _exit(98);
  }
  setpgid(pid, pid);
  Proc p;
  for (;;) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) {
      p.status = st;
      break;
    }
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (p.seconds > timeout) {
      kill(-pid, SIGKILL);
      waitpid(pid, &st, 0);
      break;
    }
    if (during) during();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // Whatever the outcome, nothing of the group survives the test.
  kill(-pid, SIGKILL);
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p.err = test::read_file(err_file);
  return p;
}

// Processes whose command line contains `needle` (other than this one).
int processes_with(const std::string& needle) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::stoi(name) == getpid()) continue;
    std::string cmd = test::read_file(e.path().string() + "/cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find(needle) != std::string::npos) ++n;
  }
  return n;
}

void expect_same_as_derg_run(const std::string& scenario, const test::TempDir& dir, const std::string& swarm_out) {
  Error le;
  const scenario::Scenario sc = scenario::load_scenario(scenario, le);
  ASSERT_TRUE(le.ok()) << le.str();
  scenario::RunOptions ro;
  ro.out_dir = dir.file("run");
  scenario::RunSummary sum;
  const Error run_err = scenario::run_scenario(sc, ro, sum);
  ASSERT_TRUE(run_err.ok()) << run_err.str();
  ASSERT_LT(sum.min_separation, 0.5);  // pairs come close: the exchange matters
  const std::string a = test::read_file(dir.file("run/log.csv"));
  const std::string b = test::read_file(swarm_out + "/log.csv");
  ASSERT_FALSE(b.empty());
  EXPECT_TRUE(a == b) << "log.csv differs from derg run's at byte " << first_difference(a, b);
  EXPECT_EQ(deterministic_summary(test::read_file(dir.file("run/summary.json"))),
            deterministic_summary(test::read_file(swarm_out + "/summary.json")));
}

struct Case {
  const char* scenario;
  int domain;
};

class LockStep : public ::testing::TestWithParam<Case> {};

TEST_P(LockStep, SameLogAndSummaryAsDergRun) {
  test::TempDir dir("dds-swarm");
  const std::string out = dir.file("swarm");
  const Proc p = run_derg({"swarm", data(GetParam().scenario), "--dds", "--quiet", "--out", out, "--domain",
                           std::to_string(GetParam().domain), "--step-timeout", "10"},
                          80.0, dir.file("stderr.txt"));
  ASSERT_TRUE(p.status >= 0 && WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0)
      << "status " << p.status << " after " << p.seconds << " s: " << p.err;
  expect_same_as_derg_run(data(GetParam().scenario), dir, out);
  const std::string js = test::read_file(out + "/summary.json");
  EXPECT_NE(js.find("\"dds\": {\"transport\": \"cyclonedds\", \"mode\": \"lockstep\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"rejected_by_agents\": 0,"), std::string::npos) << js;
  EXPECT_EQ(js.find("\"exchange_latency\": {\"samples\": 0,"), std::string::npos) << js;
  std::printf("  %s: %.1f s wall\n", GetParam().scenario, p.seconds);
}

INSTANTIATE_TEST_SUITE_P(Processes, LockStep,
                         ::testing::Values(Case{"spheres4.yaml", 61}, Case{"tubes4.yaml", 62},
                                           Case{"swap16_spheres.yaml", 63}, Case{"swap16_tubes.yaml", 64}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string s = i.param.scenario;
                           return s.substr(0, s.find('.'));
                         });

TEST(Faults, StormOfForeignAndMalformedSamplesIsRejectedAndCounted) {
  test::TempDir dir("dds-foreign");
  const std::string out = dir.file("swarm");
  const int domain = 65;
  const std::uint64_t run = 424242;
  ExchangeInjector inj;
  std::string err;
  ASSERT_EQ(inj.open(domain, 8).message, "");
  std::uint64_t sent = 0;
  const Proc p = run_derg({"swarm", data("tubes4.yaml"), "--dds", "--quiet", "--out", out, "--domain",
                           std::to_string(domain), "--run", std::to_string(run)},
                          80.0, dir.file("stderr.txt"), [&] {
                            // A storm: 3 × 20 samples every 5 ms, about 12000 per second.
                            for (int b = 0; b < 20; ++b) {
                              inj.send(ExchangeInjector::Fault::OtherRun, run + 1, 1, sent);
                              inj.send(ExchangeInjector::Fault::UnknownSender, run, 99 + b, sent);
                              inj.send(ExchangeInjector::Fault::NotFinite, run, 2, sent);
                            }
                            ++sent;
                          });
  ASSERT_TRUE(p.status >= 0 && WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0)
      << "status " << p.status << ": " << p.err;
  ASSERT_GT(sent, 10u);
  // The run is unchanged, and the agents counted what they refused.
  expect_same_as_derg_run(data("tubes4.yaml"), dir, out);
  const std::string js = test::read_file(out + "/summary.json");
  const std::size_t at = js.find("\"rejected_by_agents\": ");
  ASSERT_NE(at, std::string::npos) << js;
  EXPECT_GT(std::stoull(js.substr(at + 22)), 0u) << js;
  std::printf("  storm: %llu forged samples sent, %llu rejected by the agents\n",
              static_cast<unsigned long long>(60 * sent), std::stoull(js.substr(at + 22)));
}

TEST(Faults, KilledAgentEndsTheRunNamingItAndLeavesNoProcess) {
  test::TempDir dir("dds-kill");
  const std::string out = dir.file("swarm");
  const std::string run = "515151";
  const Proc p = run_derg({"swarm", data("spheres4.yaml"), "--dds", "--quiet", "--out", out, "--domain", "66", "--run",
                           run, "--crash-agent", "2", "--crash-step", "150", "--step-timeout", "5"},
                          60.0, dir.file("stderr.txt"));
  ASSERT_GE(p.status, 0) << "timed out: " << p.err;
  ASSERT_TRUE(WIFEXITED(p.status));
  EXPECT_EQ(WEXITSTATUS(p.status), 1) << p.err;
  EXPECT_NE(p.err.find("agent 2 exited with status 70"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("step 150"), std::string::npos) << p.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/log.csv"));
  EXPECT_LT(p.seconds, 30.0);
  // No agent outlives the coordinator.
  int left = 0;
  for (int k = 0; k < 100 && (left = processes_with("--run " + run)) > 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(left, 0);
}

// The first number after "key": in js (NaN when absent or null).
double json_number(const std::string& js, const std::string& key) {
  const std::size_t at = js.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  const std::string rest = js.substr(at + key.size() + 4);
  if (rest.rfind("null", 0) == 0) return std::nan("");
  return std::stod(rest);
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(FreeRunning, ArrivesWithoutViolationAndReportsLatency) {
  test::TempDir dir("dds-free");
  const std::string out = dir.file("swarm");
  const Proc p =
      run_derg({"swarm", data("free4.yaml"), "--dds", "--free-running", "--quiet", "--out", out, "--domain", "67"},
               60.0, dir.file("stderr.txt"));
  ASSERT_TRUE(p.status >= 0 && WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0)
      << "status " << p.status << ": " << p.err;
  const std::string js = test::read_file(out + "/summary.json");
  EXPECT_NE(js.find("\"mode\": \"free_running\""), std::string::npos) << js;
  EXPECT_EQ(json_number(js, "violations"), 0.0) << js;
  // Arrival: every target change settled.
  EXPECT_EQ(count(js, "\"settling_time_s\": "), 4) << js;
  EXPECT_EQ(count(js, "\"settling_time_s\": null"), 0) << js;
  // Latencies DDS produced, measured: finite, ordered percentiles; most samples delivered.
  const std::string lat = js.substr(js.find("\"exchange_latency\""));
  const double p50 = json_number(lat, "p50_us"), p95 = json_number(lat, "p95_us"), p99 = json_number(lat, "p99_us");
  EXPECT_GT(p50, 0.0) << js;
  EXPECT_LE(p50, p95);
  EXPECT_LE(p95, p99);
  EXPECT_GT(json_number(js, "exchange_delivered_fraction"), 0.5) << js;
  EXPECT_LE(json_number(js, "exchange_delivered_fraction"), 1.0) << js;
  std::printf("  free-running: exchange latency p50 %.1f us, p95 %.1f us, p99 %.1f us, delivered %.4f\n", p50, p95, p99,
              json_number(js, "exchange_delivered_fraction"));
}

TEST(FreeRunning, KilledAgentIsReportedAndTheOthersGoOn) {
  test::TempDir dir("dds-free-kill");
  const std::string out = dir.file("swarm");
  const Proc p = run_derg({"swarm", data("free4.yaml"), "--dds", "--free-running", "--quiet", "--out", out, "--domain",
                           "68", "--crash-agent", "2", "--crash-step", "500"},
                          60.0, dir.file("stderr.txt"));
  ASSERT_TRUE(p.status >= 0 && WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0)
      << "status " << p.status << ": " << p.err;
  const std::string js = test::read_file(out + "/summary.json");
  EXPECT_NE(js.find("\"lost_agents\": [\"agent 2 exited with status 70\"]"), std::string::npos) << js;
  // Agent 2's states stop at step 500 of 2500; the others' keep coming.
  const std::string miss = js.substr(js.find("\"missing_states\": [") + 19);
  std::vector<double> m;
  for (std::size_t at = 0; m.size() < 4; at = miss.find(',', at) + 1) m.push_back(std::stod(miss.substr(at)));
  // (On a loaded machine a starved coordinator closes some steps of the others too: at most a
  // fraction of them, against all of agent 2's from its crash on.)
  EXPECT_GE(m[2], 1900.0) << js;
  for (int i : {0, 1, 3}) EXPECT_LT(m[static_cast<std::size_t>(i)], 1000.0) << js;
  EXPECT_EQ(json_number(js, "violations"), 0.0) << js;
}

// ---------------------------------------------------------------------------------------------
// Crazyswarm2 (docs/dds.md "Crazyswarm2").

TEST(Crazyswarm, WireNamesAreRos2s) {
  EXPECT_EQ(ros2_topic("poses"), "rt/poses");
  EXPECT_EQ(ros2_topic("/cf231/cmd_position"), "rt/cf231/cmd_position");
  EXPECT_EQ(poses_type_name(), "motion_capture_tracking_interfaces::msg::dds_::NamedPoseArray_");
  EXPECT_EQ(position_type_name(), "crazyflie_interfaces::msg::dds_::Position_");
}

// (type, name) of each field: of struct NAME_ in the IDL, of a .msg file (types mapped to IDL).
using Fields = std::vector<std::pair<std::string, std::string>>;
Fields idl_fields(const std::string& idl, const std::string& name) {
  const std::regex re("struct " + name + "_ \\{([^}]*)\\};");
  std::smatch m;
  if (!std::regex_search(idl, m, re)) return {};
  Fields out;
  std::stringstream body(m[1].str());
  for (std::string f; std::getline(body, f, ';');) {
    f = std::regex_replace(f, std::regex("^\\s+|\\s+$"), "");
    if (f.empty()) continue;
    const std::size_t sp = f.find_last_of(' ');
    out.emplace_back(f.substr(0, sp), f.substr(sp + 1));
  }
  return out;
}
Fields msg_fields(const std::string& pkg, const std::string& name) {
  std::istringstream in(
      test::read_file(std::string(DERG_TEST_DATA) + "/crazyswarm2/interfaces/" + pkg + "/msg/" + name + ".msg"));
  Fields out;
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find('#'));
    std::istringstream ls(line);
    std::string type, field;
    if (!(ls >> type >> field) || field.find('=') != std::string::npos) continue;
    const bool seq = type.size() > 2 && type.compare(type.size() - 2, 2, "[]") == 0;
    if (seq) type.resize(type.size() - 2);
    static const std::map<std::string, std::string> prim = {{"float32", "float"},
                                                            {"float64", "double"},
                                                            {"string", "string"},
                                                            {"int32", "long"},
                                                            {"uint32", "unsigned long"}};
    if (prim.count(type)) {
      type = prim.at(type);
    } else {
      const std::size_t slash = type.find('/');
      type = (slash == std::string::npos ? pkg : type.substr(0, slash)) +
             "::msg::dds_::" + (slash == std::string::npos ? type : type.substr(slash + 1)) + "_";
    }
    out.emplace_back(seq ? "sequence<" + type + ">" : type, field);
  }
  return out;
}

TEST(Crazyswarm, IdlMatchesTheMsgFiles) {
  const std::string idl = test::read_file(std::string(DERG_SOURCE_DIR) + "/core/dds/ros2_wire.idl");
  for (const auto& [pkg, name] :
       {std::pair<std::string, std::string>{"motion_capture_tracking_interfaces", "NamedPose"},
        {"motion_capture_tracking_interfaces", "NamedPoseArray"},
        {"crazyflie_interfaces", "Position"}}) {
    const Fields want = msg_fields(pkg, name);
    ASSERT_FALSE(want.empty()) << pkg << "/" << name;
    EXPECT_EQ(idl_fields(idl, name), want) << pkg << "/msg/" << name;
  }
}

TEST(Crazyswarm, BridgeFliesTheStandInsDronesToTheirTargets) {
  test::TempDir dir("dds-cs2");
  const std::string scen = data("crazyswarm4.yaml");
  Error le;
  const scenario::Scenario sc = scenario::load_scenario(scen, le);
  ASSERT_TRUE(le.ok()) << le.str();
  // The stand-in: derg's simulated Crazyflies flown in direct mode to the setpoints received
  // on rt/NAME/cmd_position, their poses published on rt/poses at the control rate.
  sim::SimConfig cfg = sc.sim;
  cfg.use_governor = false;
  sim::Simulation sim(cfg);
  std::vector<std::string> names;
  for (const sim::AgentSetup& a : cfg.agents) names.push_back(a.name);
  CrazyswarmServer server;
  std::string err;
  const int domain = 69;
  ASSERT_EQ(server.open(domain, names).message, "");
  std::vector<std::uint64_t> setpoints(names.size(), 0);
  std::vector<NamedPose> poses(names.size());
  const double Ts = 1.0 / cfg.control_rate;
  auto t0 = std::chrono::steady_clock::now();
  std::uint64_t k = 0;
  const Proc p =
      run_derg({"crazyswarm", scen, "--domain", std::to_string(domain), "--quiet"}, 40.0, dir.file("stderr.txt"), [&] {
        // Catch up with the wall clock, 500 Hz.
        const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (; static_cast<double>(k) * Ts <= now; ++k) {
          for (int i = 0; i < static_cast<int>(names.size()); ++i) {
            Vec3 r;
            double yaw = 0.0;
            if (server.take_position(i, r, yaw)) {
              sim.set_target(i, r);
              ++setpoints[static_cast<std::size_t>(i)];
            }
          }
          sim.step();
          for (std::size_t i = 0; i < names.size(); ++i)
            poses[i] = NamedPose{names[i], sim.states()[i].p, sim.states()[i].q};
          server.publish_poses(poses, sim.time());
        }
      });
  ASSERT_TRUE(p.status >= 0 && WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0)
      << "status " << p.status << ": " << p.err;
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_GT(setpoints[i], 100u) << names[i];
  EXPECT_EQ(sim.violation_count(), 0u);
  // Arrival: each drone near the last target of the script (the next corner, 0.8 m away).
  for (std::size_t i = 0; i < names.size(); ++i) {
    Vec3 goal = cfg.agents[i].p0;
    for (const scenario::TargetCommand& c : sc.script)
      if (c.agent == static_cast<int>(i)) goal = c.r;
    EXPECT_LT((sim.states()[i].p - goal).norm(), 0.1) << names[i] << " at " << sim.states()[i].p.transpose();
  }
}

// The GUI on the bridge (docs/dds.md "The GUI on the bridge"): a viewer in this process hears
// both robots' states from `derg crazyswarm`, publishes a target for cf1 on derg_target, and the
// stand-in's drone flies there; a target for an agent the bridge does not have is refused.
TEST(Crazyswarm, AViewerSeesTheBridgesRobotsAndSteersOne) {
  test::TempDir dir("dds-cs2-view");
  const std::string scen = data("crazyswarm2_view.yaml");
  Error le;
  const scenario::Scenario sc = scenario::load_scenario(scen, le);
  ASSERT_TRUE(le.ok()) << le.str();
  sim::SimConfig cfg = sc.sim;
  cfg.use_governor = false;
  sim::Simulation sim(cfg);
  std::vector<std::string> names;
  for (const sim::AgentSetup& a : cfg.agents) names.push_back(a.name);
  const int domain = 73;
  CrazyswarmServer server;
  ASSERT_EQ(server.open(domain, names).message, "");
  SwarmViewer viewer;
  ViewerOptions vo;
  vo.domain = domain;
  ASSERT_EQ(viewer.open(sc, vo).message, "");
  const Vec3 goal(0.4, 0.6, 1.2);
  bool sent = false, refused_ok = false;
  int most_fresh = 0;
  double sent_at = -1.0;
  const double Ts = 1.0 / cfg.control_rate;
  auto t0 = std::chrono::steady_clock::now();
  std::uint64_t k = 0;
  std::vector<NamedPose> poses(names.size());
  const Proc p =
      run_derg({"crazyswarm", scen, "--domain", std::to_string(domain), "--quiet"}, 40.0, dir.file("stderr.txt"), [&] {
        const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (; static_cast<double>(k) * Ts <= now; ++k) {
          for (int i = 0; i < static_cast<int>(names.size()); ++i) {
            Vec3 r;
            double yaw = 0.0;
            if (server.take_position(i, r, yaw)) sim.set_target(i, r);
          }
          sim.step();
          for (std::size_t i = 0; i < names.size(); ++i)
            poses[i] = NamedPose{names[i], sim.states()[i].p, sim.states()[i].q};
          server.publish_poses(poses, sim.time());
        }
        viewer.poll();
        most_fresh = std::max(most_fresh, viewer.fresh());
        if (!sent && viewer.fresh() == 2 && sim.time() > 0.5) {
          sent = viewer.set_target(0, goal).ok();
          refused_ok = !viewer.set_target(2, goal).ok();  // the swarm has 2 agents
          sent_at = sim.time();
        }
      });
  ASSERT_TRUE(p.status >= 0 && WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0)
      << "status " << p.status << ": " << p.err;
  EXPECT_EQ(most_fresh, 2);
  ASSERT_TRUE(sent) << "the viewer never heard both robots";
  EXPECT_TRUE(refused_ok);
  EXPECT_NE(viewer.run(), 0u);
  std::printf("target sent at %.2f s; cf1 ends %.3f m from it\n", sent_at, (sim.states()[0].p - goal).norm());
  EXPECT_LT((sim.states()[0].p - goal).norm(), 0.1) << sim.states()[0].p.transpose();
  EXPECT_LT((sim.states()[1].p - cfg.agents[1].p0).norm(), 0.1);  // the other one held its place
  EXPECT_EQ((viewer.agent(0).rec.r - goal).norm(), 0.0);          // the bridge reports the target
  EXPECT_EQ(sim.violation_count(), 0u);
}

TEST(Cli, SwarmRefusesBadUsageWithAMessage) {
  test::TempDir dir("dds-cli");
  Proc p = run_derg({"swarm", data("tubes4.yaml"), "--out", dir.file("o")}, 20.0, dir.file("e1.txt"));
  ASSERT_GE(p.status, 0);
  EXPECT_EQ(WEXITSTATUS(p.status), 2);
  EXPECT_NE(p.err.find("--dds"), std::string::npos) << p.err;
  p = run_derg({"swarm", data("tubes4.yaml"), "--dds", "--domain", "231"}, 20.0, dir.file("e2.txt"));
  EXPECT_EQ(WEXITSTATUS(p.status), 2);
  EXPECT_NE(p.err.find("--domain"), std::string::npos) << p.err;
  p = run_derg({"agent", data("tubes4.yaml"), "--id", "4"}, 20.0, dir.file("e3.txt"));
  EXPECT_EQ(WEXITSTATUS(p.status), 2);
  EXPECT_NE(p.err.find("4 agents"), std::string::npos) << p.err;
  // The bridge without a Crazyswarm2 server: no poses, an error naming the robot.
  p = run_derg({"crazyswarm", "--crazyflies", std::string(DERG_TEST_DATA) + "/crazyswarm2/crazyflies.yaml",
                "--start-timeout", "0.5", "--domain", "72", "--quiet"},
               20.0, dir.file("e4.txt"));
  EXPECT_EQ(WEXITSTATUS(p.status), 1);
  EXPECT_NE(p.err.find("no pose on rt/poses for cf231 within 0.5 s"), std::string::npos) << p.err;
}

}  // namespace
}  // namespace derg::dds
