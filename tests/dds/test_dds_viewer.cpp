// The data side of `derg gui --dds` (docs/dds.md "The GUI as a viewer"): a free-running swarm of
// three agent processes flying until stopped, and dds::SwarmViewer objects in this process. The
// viewer hears every agent, a target it publishes moves that agent's reference and the drone to
// it, the agents keep stepping while no viewer is attached, forged targets and exchange samples
// are refused by name, and an agent killed with SIGKILL is reported lost within the stale timeout
// while the others keep flying without a violation.
//
// Everything runs on loopback in domain 73; the swarm runs in its own process group, which the
// test kills whatever happens.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/dds/dds_transport.h"
#include "core/dds/swarm_viewer.h"
#include "core/scenario/loader.h"
#include "tests/scenario/test_util.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

namespace derg::dds {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string data(const std::string& name) { return std::string(DERG_TEST_DATA) + "/dds/" + name; }

// `derg ARGS` in its own process group, stdout and stderr to files; the group is killed when the
// object goes.
struct Background {
  pid_t pid = -1;
  int status = -1;
  bool start(const std::vector<std::string>& args, const std::string& out_file, const std::string& err_file) {
    std::vector<std::string> all = {DERG_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : all) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid = fork();
    if (pid == 0) {
      setpgid(0, 0);
      if (!std::freopen(err_file.c_str(), "w", stderr) || !std::freopen(out_file.c_str(), "w", stdout)) _exit(99);
      execv(DERG_EXE, argv.data());
      _exit(98);
    }
    if (pid > 0) setpgid(pid, pid);
    return pid > 0;
  }
  // SIGINT to the coordinator only; true when it exited within `timeout` s.
  bool interrupt_and_wait(double timeout) {
    kill(pid, SIGINT);
    const auto t0 = Clock::now();
    while (since(t0) < timeout) {
      int st = 0;
      if (waitpid(pid, &st, WNOHANG) == pid) {
        status = st;
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  ~Background() {
    if (pid <= 0) return;
    kill(-pid, SIGKILL);
    int st = 0;
    if (status == -1) waitpid(pid, &st, 0);
  }
};

// The pid of the process whose command line contains `needle`, or -1.
pid_t process_with(const std::string& needle) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = test::read_file(e.path().string() + "/cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find(needle) != std::string::npos && std::stoi(name) != getpid()) return std::stoi(name);
  }
  return -1;
}

// Polls the viewer until pred() holds or `timeout` s pass; `each` after every poll.
bool poll_until(SwarmViewer& v, double timeout, const std::function<bool()>& pred,
                const std::function<void()>& each = {}) {
  const auto t0 = Clock::now();
  while (since(t0) < timeout) {
    v.wait(0.01);
    if (each) each();
    if (pred()) return true;
  }
  return false;
}

double json_number(const std::string& js, const std::string& key) {
  const std::size_t at = js.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(js.c_str() + at + key.size() + 4, nullptr);
}

TEST(Viewer, SteersAnAgentOutlivesItsViewerAndReportsAKilledAgentLost) {
  test::TempDir dir("dds-viewer");
  const int domain = 73;
  const std::uint64_t run = 737373;
  Error le;
  const scenario::Scenario sc = scenario::load_scenario(data("viewer3.yaml"), le);
  ASSERT_TRUE(le.ok()) << le.str();
  const double R = sc.sim.agent_radius;
  Background swarm;
  ASSERT_TRUE(swarm.start({"swarm", data("viewer3.yaml"), "--dds", "--free-running", "--until-stopped", "--domain",
                           std::to_string(domain), "--run", std::to_string(run), "--out", dir.file("out")},
                          dir.file("stdout.txt"), dir.file("stderr.txt")));
  const auto t_start = Clock::now();

  // A: the viewer hears every agent and follows their run.
  auto v1 = std::make_unique<SwarmViewer>();
  ViewerOptions vo;
  vo.domain = domain;
  vo.stale_after = 0.5;
  ASSERT_EQ(v1->open(sc, vo).message, "");
  ASSERT_TRUE(poll_until(*v1, 40.0, [&] { return v1->fresh() == 3; }))
      << "heard " << v1->fresh() << " agents: " << test::read_file(dir.file("stderr.txt"));
  EXPECT_EQ(v1->run(), run);
  // The sphere from derg_exchange (the earliest broadcasts may carry radius 0).
  EXPECT_TRUE(
      poll_until(*v1, 2.0, [&] { return v1->agent(0).have_exchange && v1->agent(0).rec.gov.tube_radius > 0.0; }));
  // Bad targets are refused here, before they reach the wire.
  EXPECT_NE(v1->set_target(3, Vec3(0, 0, 1)).message.find("the swarm has 3 agents"), std::string::npos);
  EXPECT_NE(v1->set_target(0, Vec3(0, std::nan(""), 1)).message.find("not finite"), std::string::npos);

  // B: a target for agent 0 becomes its target r, its reference v moves toward it, the drone arrives.
  const Vec3 T(-0.8, -1.2, 1.0);
  const Vec3 v0 = v1->agent(0).rec.v;
  const Vec3 r1 = v1->agent(1).rec.r, r2 = v1->agent(2).rec.r;
  ASSERT_EQ(v1->set_target(0, T).message, "");
  const auto t_sent = Clock::now();
  ASSERT_TRUE(poll_until(*v1, 5.0, [&] { return (v1->agent(0).rec.r - T).norm() < 1e-12; }));
  const double t_r = since(t_sent);
  ASSERT_TRUE(poll_until(*v1, 10.0, [&] { return (v1->agent(0).rec.v - T).norm() < 0.5 * (v0 - T).norm(); }));
  const double t_half = since(t_sent);
  ASSERT_TRUE(poll_until(*v1, 15.0, [&] { return (v1->agent(0).rec.p - T).norm() < 0.05; }));
  const double t_arrive = since(t_sent);
  EXPECT_EQ(v1->agent(1).rec.r, r1);
  EXPECT_EQ(v1->agent(2).rec.r, r2);
  std::printf(
      "  target: in the agent's state after %.3f s, reference half way after %.2f s, drone within 5 cm "
      "after %.2f s\n",
      t_r, t_half, t_arrive);

  // C: the viewer goes; the swarm does not notice. A new viewer finds every agent further on.
  std::vector<std::uint64_t> s1;
  for (int i = 0; i < 3; ++i) s1.push_back(v1->agent(i).step);
  v1.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  SwarmViewer v2;
  vo.run = run;
  ASSERT_EQ(v2.open(sc, vo).message, "");
  ASSERT_TRUE(poll_until(v2, 10.0, [&] { return v2.fresh() == 3; }));
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(v2.agent(i).step, s1[static_cast<std::size_t>(i)] + 500) << "agent " << i << " stopped stepping";
    std::printf("  agent %d: step %llu with the first viewer, %llu with the second\n", i,
                static_cast<unsigned long long>(s1[static_cast<std::size_t>(i)]),
                static_cast<unsigned long long>(v2.agent(i).step));
  }
  EXPECT_LT((v2.agent(0).rec.p - T).norm(), 0.05);  // still where the first viewer sent it

  // D: forged samples: targets of another run, for an unknown agent and with a NaN, are refused
  // and counted by every agent (their `rejected` count, in their states); forged exchange
  // samples are refused and counted by the viewer, by reason.
  {
    ExchangeInjector inj;
    ASSERT_EQ(inj.open(domain, 8).message, "");
    const std::uint64_t before = v2.agent(0).rejected;
    std::uint64_t k = 0;
    const bool counted = poll_until(
        v2, 10.0,
        [&] {
          return v2.agent(0).rejected >= before + 3 && v2.rejected().other_run > 0 &&
                 v2.rejected().unknown_sender > 0 && v2.rejected().malformed > 0;
        },
        [&] {
          if (++k % 5 != 0) return;
          inj.send_target(ExchangeInjector::Fault::OtherRun, run + 1, 0, Vec3(0, 0, 1));
          inj.send_target(ExchangeInjector::Fault::UnknownSender, run, 7, Vec3(0, 0, 1));
          inj.send_target(ExchangeInjector::Fault::NotFinite, run, 0, Vec3(0, 0, 1));
          // (Under three keys: the readers keep the newest sample per sender, so a forged sample
          // under a genuine sender's key survives only until that sender's next one.)
          inj.send(ExchangeInjector::Fault::OtherRun, run + 1, 0, k);
          inj.send(ExchangeInjector::Fault::UnknownSender, run, 9, k);
          inj.send(ExchangeInjector::Fault::NotFinite, run, 1, k);
        });
    EXPECT_TRUE(counted) << "agent 0 rejected " << v2.agent(0).rejected - before << "; viewer: other run "
                         << v2.rejected().other_run << ", unknown " << v2.rejected().unknown_sender << ", malformed "
                         << v2.rejected().malformed;
    EXPECT_EQ(v2.agent(0).rec.r, T);  // no forged target was applied
    std::printf(
        "  forged: agent 0 refused %llu targets; the viewer refused exchanges: other run %llu, unknown "
        "sender %llu, malformed %llu\n",
        static_cast<unsigned long long>(v2.agent(0).rejected - before),
        static_cast<unsigned long long>(v2.rejected().other_run),
        static_cast<unsigned long long>(v2.rejected().unknown_sender),
        static_cast<unsigned long long>(v2.rejected().malformed));
  }

  // E: agent 2's process is killed. The viewer reports it lost within the stale timeout; agents 0
  // and 1 stay live. Agent 1 is sent to where agent 2 was last heard: the others' governors treat
  // its ageing message conservatively, and agent 1 stays clear of it.
  const pid_t a2 = process_with("--id 2 --domain " + std::to_string(domain) + " --run " + std::to_string(run));
  ASSERT_GT(a2, 0);
  ASSERT_TRUE(poll_until(v2, 1.0, [&] { return v2.agent(2).age < 0.05; }));
  const Vec3 P2 = v2.agent(2).rec.p;
  ASSERT_EQ(kill(a2, SIGKILL), 0);
  const auto t_kill = Clock::now();
  ASSERT_TRUE(poll_until(v2, vo.stale_after + 3.0, [&] { return v2.agent(2).lost; }));
  const double t_lost = since(t_kill);
  EXPECT_GE(t_lost, vo.stale_after - 0.06);
  EXPECT_LE(t_lost, vo.stale_after + 0.5);
  EXPECT_EQ(v2.lost(), std::vector<int>{2});
  const Vec3 T0b = T + Vec3(0.5, 0.0, 0.0);
  ASSERT_EQ(v2.set_target(1, P2).message, "");
  ASSERT_EQ(v2.set_target(0, T0b).message, "");
  const std::uint64_t k0 = v2.agent(0).step, k1 = v2.agent(1).step;
  const Vec3 p1_at_kill = v2.agent(1).rec.p;
  int lapses = 0, wall = 0;
  double closest = 1e9;
  poll_until(
      v2, 3.0, [] { return false; },
      [&] {
        lapses += (v2.agent(0).lost || v2.agent(1).lost) ? 1 : 0;
        wall += (v2.agent(0).rec.violation || v2.agent(1).rec.violation) ? 1 : 0;
        closest = std::min(closest, (v2.agent(1).rec.p - P2).norm());
      });
  EXPECT_EQ(lapses, 0);
  EXPECT_EQ(wall, 0);
  EXPECT_GT(closest, 2.0 * R) << "agent 1 flew into agent 2's last known place";
  EXPECT_EQ(v2.agent(1).rec.r, P2);
  EXPECT_GE(v2.agent(0).step, k0 + 1000);
  EXPECT_GE(v2.agent(1).step, k1 + 1000);
  std::printf(
      "  killed agent 2: lost after %.3f s (timeout %.2f s); in the next 3 s agents 0 and 1 stepped %llu and "
      "%llu times, agent 1 (sent to agent 2's last place) moved %.3f m and came no closer than %.3f m to it, "
      "agent 0 (sent 0.5 m on) moved %.3f m\n",
      t_lost, vo.stale_after, static_cast<unsigned long long>(v2.agent(0).step - k0),
      static_cast<unsigned long long>(v2.agent(1).step - k1), (v2.agent(1).rec.p - p1_at_kill).norm(), closest,
      (v2.agent(0).rec.p - T).norm());

  // F: stopped by SIGINT, the swarm ends its run cleanly, with agent 2 lost and no violation.
  const double flown = since(t_start);
  ASSERT_TRUE(swarm.interrupt_and_wait(20.0)) << test::read_file(dir.file("stderr.txt"));
  ASSERT_TRUE(WIFEXITED(swarm.status) && WEXITSTATUS(swarm.status) == 0)
      << "status " << swarm.status << ": " << test::read_file(dir.file("stderr.txt"));
  const std::string js = test::read_file(dir.file("out/summary.json"));
  EXPECT_NE(js.find("\"lost_agents\": [\"agent 2 was killed by signal 9\"]"), std::string::npos) << js;
  EXPECT_EQ(json_number(js, "violations"), 0.0) << js;
  EXPECT_GT(json_number(js, "sim_time_s"), 5.0) << js;  // past the scenario's 5 s duration
  EXPECT_LT(json_number(js, "sim_time_s"), flown) << js;
  std::printf("  swarm: %.1f s simulated in %.1f s wall, stopped by SIGINT\n", json_number(js, "sim_time_s"), flown);
}

TEST(Viewer, WithoutASwarmNothingIsHeardAndNoTargetIsSent) {
  Error le;
  const scenario::Scenario sc = scenario::load_scenario(data("viewer3.yaml"), le);
  ASSERT_TRUE(le.ok());
  SwarmViewer v;
  ViewerOptions vo;
  vo.domain = 75;
  ASSERT_EQ(v.open(sc, vo).message, "");
  v.wait(0.3);
  EXPECT_EQ(v.fresh(), 0);
  EXPECT_EQ(v.run(), 0u);
  EXPECT_FALSE(v.agent(1).heard);
  EXPECT_EQ(v.agent(1).rec.p, Vec3(0.8, 0.0, 1.0));  // drawn at the scenario's start
  EXPECT_NE(v.set_target(0, Vec3(0, 0, 1)).message.find("no swarm heard yet in domain 75"), std::string::npos);
  vo.stale_after = 0.0;
  SwarmViewer w;
  EXPECT_NE(w.open(sc, vo).message.find("stale timeout"), std::string::npos);
}

TEST(Cli, UntilStoppedNeedsFreeRunningAndViewerOptionsNeedDds) {
  test::TempDir dir("dds-viewer-cli");
  auto run = [&](const std::vector<std::string>& args) {
    Background b;
    EXPECT_TRUE(b.start(args, dir.file("o.txt"), dir.file("e.txt")));
    int st = 0;
    const auto t0 = Clock::now();
    while (waitpid(b.pid, &st, WNOHANG) != b.pid && since(t0) < 20.0)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    b.status = st;
    return std::make_pair(WIFEXITED(st) ? WEXITSTATUS(st) : -1, test::read_file(dir.file("e.txt")));
  };
  auto [c1, e1] = run({"swarm", data("viewer3.yaml"), "--dds", "--until-stopped"});
  EXPECT_EQ(c1, 2);
  EXPECT_NE(e1.find("--until-stopped needs --free-running"), std::string::npos) << e1;
  auto [c2, e2] = run({"gui", "--dds", "--lesson", "2"});
  EXPECT_EQ(c2, 2);
  EXPECT_NE(e2.find("--lesson is not available with --dds"), std::string::npos) << e2;
  auto [c3, e3] = run({"gui", "--domain", "40"});
  EXPECT_EQ(c3, 2);
  EXPECT_NE(e3.find("need --dds"), std::string::npos) << e3;
  auto [c4, e4] = run({"gui", "--dds", "--stale", "0"});
  EXPECT_EQ(c4, 2);
  EXPECT_NE(e4.find("--stale expects seconds"), std::string::npos) << e4;
}

}  // namespace
}  // namespace derg::dds
