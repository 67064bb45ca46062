// `derg gui --dds` rendered (docs/dds.md "The GUI as a viewer"): gui::ViewerApp in an EGL
// offscreen framebuffer watching a free-running swarm of three `derg agent` processes (domain
// 74, loopback). A mouse drag in the viewport publishes a target that the agent takes; a killed
// agent is drawn grey and labelled lost, and the status bar says so. The frames are written as
// PNGs (derg_gui_viewer_live.png, derg_gui_viewer_lost.png in the temporary folder) to look at.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/scenario/test_util.h"
#include "ui/gui/viewer_app.h"
#include "ui/render/egl_context.h"
#include "ui/render/png_writer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace derg::test {
namespace {

constexpr int kVW = 1280, kVH = 800;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

teleop::InputEvents mouse_at(const scene::Vec2& p, bool down) {
  teleop::InputEvents ev;
  ev.mouse_x = p.x();
  ev.mouse_y = p.y();
  ev.mouse_down[teleop::kMouseLeft] = down;
  ev.dt = 1.0 / 60.0;
  return ev;
}

pid_t process_with(const std::string& needle) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = read_file(e.path().string() + "/cmdline");
    for (char& c : cmd)
      if (c == '\0') c = ' ';
    if (cmd.find(needle) != std::string::npos && std::stoi(name) != getpid()) return std::stoi(name);
  }
  return -1;
}

TEST(GuiViewer, DrawsADdsSwarmPublishesADragAndShowsAKilledAgentLost) {
  TempDir dir("gui-viewer");
  const std::string scen = std::string(DERG_TEST_DATA) + "/dds/viewer3.yaml";
  const int domain = 74;
  const std::string run = "747474";
  // The swarm, in its own process group (killed with it at the end, whatever happens).
  std::vector<std::string> args = {DERG_EXE,   "swarm", scen,    "--dds", "--free-running", "--until-stopped",
                                   "--domain", "74",    "--run", run,     "--out",          dir.file("out")};
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t swarm = fork();
  if (swarm == 0) {
    setpgid(0, 0);
    if (!std::freopen(dir.file("err.txt").c_str(), "w", stderr) || !std::freopen("/dev/null", "w", stdout)) _exit(99);
    execv(DERG_EXE, argv.data());
    _exit(98);
  }
  ASSERT_GT(swarm, 0);
  setpgid(swarm, swarm);
  struct Reaper {
    pid_t pid;
    bool reaped = false;
    ~Reaper() {
      kill(-pid, SIGKILL);
      int st = 0;
      if (!reaped) waitpid(pid, &st, 0);
    }
  } reaper{swarm};

  Error e;
  auto ctx = ui::EglContext::create(e);
  ASSERT_TRUE(e.ok()) << e.message;
  ui::OffscreenTarget fb;
  ASSERT_EQ(fb.create(kVW, kVH, 0).message, "");
  gui::ViewerApp app;
  gui::ViewerAppOptions vo;
  vo.scenario = scen;
  vo.dds.domain = domain;
  vo.dds.stale_after = 0.5;
  ASSERT_EQ(app.init(vo).message, "");
  auto frame = [&](const teleop::InputEvents& ev) {
    fb.bind();
    app.frame(ev, kVW, kVH);
  };
  auto frames_until = [&](double timeout, const std::function<bool()>& pred) {
    const auto t0 = Clock::now();
    while (since(t0) < timeout) {
      frame(mouse_at(scene::Vec2(5, 5), false));
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  ASSERT_TRUE(frames_until(40.0, [&] { return app.viewer().fresh() == 3; })) << app.status_line() << "\n"
                                                                             << read_file(dir.file("err.txt"));
  EXPECT_NE(app.status_line().find("3 of 3 agents live"), std::string::npos) << app.status_line();

  // A drag of agent 0 (its target sits on it while it hovers) 120 px to the right.
  const Vec3 r0 = app.viewer().agent(0).rec.r;
  scene::Vec2 a(-1, -1);
  ASSERT_TRUE(app.camera().project(r0, kVW, kVH, a));
  frame(mouse_at(a, false));
  frame(mouse_at(a, true));
  for (int k = 1; k <= 12; ++k) frame(mouse_at(a + scene::Vec2(10.0 * k, 0.0), true));
  frame(mouse_at(a + scene::Vec2(120.0, 0.0), false));
  ASSERT_GT(app.viewer().targets_sent(), 0u) << "the drag published no target";
  ASSERT_TRUE(frames_until(5.0, [&] { return (app.viewer().agent(0).rec.r - r0).norm() > 0.1; }))
      << "agent 0 did not take the dragged target";
  const Vec3 r_new = app.viewer().agent(0).rec.r;
  EXPECT_NEAR(r_new.z(), r0.z(), 1e-6);  // a plain drag keeps the altitude
  ASSERT_TRUE(frames_until(10.0, [&] { return (app.viewer().agent(0).rec.p - r_new).norm() < 0.1; }))
      << "agent 0 did not fly to the dragged target";
  std::printf("  dragged agent 0's target by %.3f m; it flew there\n", (r_new - r0).norm());

  std::vector<unsigned char> rgb(static_cast<std::size_t>(kVW) * kVH * 3);
  fb.read_rgb(rgb.data());
  const std::string live = (std::filesystem::temp_directory_path() / "derg_gui_viewer_live.png").string();
  EXPECT_EQ(ui::write_png(live, kVW, kVH, rgb.data()).message, "");
  // Every drone drawn in its colour, none labelled lost; the agents' panel is there.
  ASSERT_EQ(app.draw_list().drones.size(), 3u);
  for (const auto& l : app.draw_list().labels) EXPECT_EQ(l.text.rfind("lost", 0), std::string::npos) << l.text;
  float px, py, pw, ph;
  EXPECT_TRUE(app.panel_rect("Swarm over DDS", px, py, pw, ph));

  // Agent 2 killed: grey, labelled lost, and the status bar names it.
  const pid_t a2 = process_with("--id 2 --domain 74 --run " + run);
  ASSERT_GT(a2, 0);
  ASSERT_EQ(kill(a2, SIGKILL), 0);
  ASSERT_TRUE(frames_until(5.0, [&] { return app.viewer().agent(2).lost; }));
  for (int k = 0; k < 30; ++k) frame(mouse_at(scene::Vec2(5, 5), false));  // age it past a second
  EXPECT_NE(app.status_line().find("agent 2 LOST"), std::string::npos) << app.status_line();
  EXPECT_NE(app.status_line().find("2 of 3 agents live"), std::string::npos) << app.status_line();
  const scene::Drone& d2 = app.draw_list().drones[2];
  EXPECT_EQ(d2.id, 2);
  EXPECT_NEAR(d2.color.r, d2.color.g, 0.05f);  // grey
  EXPECT_NEAR(d2.color.g, d2.color.b, 0.05f);
  EXPECT_NE(app.draw_list().drones[0].color.r, d2.color.r);
  int lost_labels = 0;
  for (const auto& l : app.draw_list().labels) lost_labels += l.text.rfind("lost ", 0) == 0 ? 1 : 0;
  EXPECT_EQ(lost_labels, 1);
  fb.read_rgb(rgb.data());
  const std::string lost = (std::filesystem::temp_directory_path() / "derg_gui_viewer_lost.png").string();
  EXPECT_EQ(ui::write_png(lost, kVW, kVH, rgb.data()).message, "");
  std::printf("screenshots: %s %s\n", live.c_str(), lost.c_str());

  // The viewer goes; the swarm flies on and ends cleanly on SIGINT.
  app.shutdown();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  int st = 0;
  EXPECT_EQ(waitpid(swarm, &st, WNOHANG), 0) << "the swarm ended with its viewer";
  kill(swarm, SIGINT);
  const auto t0 = Clock::now();
  pid_t got = 0;
  while ((got = waitpid(swarm, &st, WNOHANG)) == 0 && since(t0) < 20.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(got, swarm) << "the swarm did not stop on SIGINT";
  reaper.reaped = true;
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << read_file(dir.file("err.txt"));
  const std::string js = read_file(dir.file("out/summary.json"));
  EXPECT_NE(js.find("\"violations\": 0"), std::string::npos) << js;
}

}  // namespace
}  // namespace derg::test
