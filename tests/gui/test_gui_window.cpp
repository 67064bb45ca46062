// The real window: starts Xvfb on a free display, runs `derg gui --script` (a drag into the
// wall, a screenshot, quit) and checks the screenshot shows the room and the panels. Skips only
// when Xvfb is not installed.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

extern "C" unsigned char* stbi_load(const char* filename, int* x, int* y, int* comp, int req_comp);
extern "C" void stbi_image_free(void* p);

namespace fs = std::filesystem;

namespace {

std::string find_xvfb() {
  for (const char* p : {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb", "/bin/Xvfb"})
    if (fs::exists(p)) return p;
  return {};
}

struct Xvfb {
  pid_t pid = -1;
  int display = -1;
  ~Xvfb() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      int st = 0;
      waitpid(pid, &st, 0);
    }
  }
  bool start(const std::string& exe, std::string& err) {
    for (int n = 91; n < 160; ++n) {
      const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n);
      const std::string lock = "/tmp/.X" + std::to_string(n) + "-lock";
      if (fs::exists(sock) || fs::exists(lock)) continue;
      pid = fork();
      if (pid == 0) {
        const std::string d = ":" + std::to_string(n);
        std::freopen("/dev/null", "w", stdout);
        std::freopen("/dev/null", "w", stderr);
        execl(exe.c_str(), exe.c_str(), d.c_str(), "-screen", "0", "1280x800x24", "-nolisten", "tcp",
              static_cast<char*>(nullptr));
        _exit(127);
      }
      // Wait for its socket (up to 10 s).
      for (int i = 0; i < 100; ++i) {
        if (fs::exists(sock)) {
          display = n;
          return true;
        }
        int st = 0;
        if (waitpid(pid, &st, WNOHANG) == pid) {
          pid = -1;
          break;  // lost a race for this number: try the next
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (pid > 0) {
        kill(pid, SIGTERM);
        waitpid(pid, nullptr, 0);
        pid = -1;
      }
    }
    err = "could not start Xvfb on any display :91..:159";
    return false;
  }
};

}  // namespace

TEST(GuiWindow, DergOpensAWindowDrawsTheRoomAndTakesAScreenshot) {
  const std::string xvfb = find_xvfb();
  if (xvfb.empty()) GTEST_SKIP() << "Xvfb is not installed (apt-get install xvfb)";
  Xvfb x;
  std::string err;
  ASSERT_TRUE(x.start(xvfb, err)) << err;

  const fs::path dir = fs::temp_directory_path() / ("derg_gui_window_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path shot = dir / "window.png";
  const fs::path script = dir / "script.txt";
  // Drag cf1's target into the +x wall, record a short video, screenshot, quit.
  std::ofstream(script) << "fixed_dt 0.0333\n"
                           "at 5 move_world 0.5 0.5 0.8\n"
                           "at 6 down left\n"
                           "at 8 move_world 1.2 0.5 0.8\n"
                           "at 10 move_world 2.8 0.5 0.8\n"
                           "at 12 up left\n"
                           "at 14 key F9\n"  // video on (ffmpeg child)
                           "at 30 key F9\n"  // and off
                           "at 40 screenshot "
                        << shot.string() << "\nat 40 quit\n";
  const std::string cmd = "cd '" + dir.string() + "' && DISPLAY=:" + std::to_string(x.display) +
                          " XDG_CONFIG_HOME=" + (dir / "cfg").string() + " '" + DERG_EXE + "' gui --script '" +
                          script.string() + "' --size 1280x800 2>" + (dir / "stderr.txt").string();
  const int rc = std::system(cmd.c_str());
  std::ifstream es(dir / "stderr.txt");
  const std::string stderr_text((std::istreambuf_iterator<char>(es)), std::istreambuf_iterator<char>());
  ASSERT_EQ(rc, 0) << cmd << "\n" << stderr_text;
  ASSERT_TRUE(fs::exists(shot)) << stderr_text;
  // No gamepad under Xvfb: a notice, not an error.
  EXPECT_NE(stderr_text.find("no gamepad found"), std::string::npos) << stderr_text;
  // Settings and imgui.ini persisted under XDG_CONFIG_HOME/derg.
  EXPECT_TRUE(fs::exists(dir / "cfg/derg/gui.yaml"));
  EXPECT_TRUE(fs::exists(dir / "cfg/derg/imgui.ini"));
  // The video went through ffmpeg into an MP4 file.
  if (std::system("command -v ffmpeg >/dev/null 2>&1") == 0) {
    ASSERT_TRUE(fs::exists(dir / "derg-video.mp4")) << stderr_text;
    EXPECT_GT(fs::file_size(dir / "derg-video.mp4"), 2000u);
  }

  int w = 0, h = 0, c = 0;
  unsigned char* img = stbi_load(shot.string().c_str(), &w, &h, &c, 3);
  ASSERT_NE(img, nullptr);
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 800);
  // The room: many pixels in the middle of the view differ from the clear colour.
  long room = 0, bright = 0;
  for (int y = 150; y < 650; ++y)
    for (int xx = 330; xx < 880; ++xx) {
      const unsigned char* p = img + (static_cast<std::size_t>(y) * w + xx) * 3;
      if (std::abs(p[0] - 20) + std::abs(p[1] - 23) + std::abs(p[2] - 28) > 40) ++room;
    }
  // The Controls panel (top left): its text.
  for (int y = 30; y < 400; ++y)
    for (int xx = 10; xx < 300; ++xx) {
      const unsigned char* p = img + (static_cast<std::size_t>(y) * w + xx) * 3;
      if (p[0] > 180 && p[1] > 180 && p[2] > 180) ++bright;
    }
  stbi_image_free(img);
  EXPECT_GT(room, 5000) << "the room was not drawn";
  EXPECT_GT(bright, 300) << "the panels were not drawn";
  std::printf("screenshot: %s\n", shot.string().c_str());
}

TEST(GuiWindow, FrameTimesReportWallSwapAndProcessCpu) {
  const std::string xvfb = find_xvfb();
  if (xvfb.empty()) GTEST_SKIP() << "Xvfb is not installed (apt-get install xvfb)";
  Xvfb x;
  std::string err;
  ASSERT_TRUE(x.start(xvfb, err)) << err;
  const fs::path dir = fs::temp_directory_path() / ("derg_gui_frames_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string cmd = "DISPLAY=:" + std::to_string(x.display) + " '" + DERG_EXE +
                          "' gui --no-persist --frames 30 --frame-times --no-vsync --size 640x400 >" +
                          (dir / "stdout.txt").string() + " 2>" + (dir / "stderr.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream os(dir / "stdout.txt");
  const std::string out((std::istreambuf_iterator<char>(os)), std::istreambuf_iterator<char>());
  EXPECT_NE(out.find("4 drones, 640x400 px"), std::string::npos) << out;
  // Every row: 20 frames after the 10 skipped, and a positive median.
  for (const char* row : {"whole frame (incl. swap)", "of which the buffer swap", "process CPU (all threads)",
                          "GuiApp::frame (CPU)", "of which ImGui panels"}) {
    const auto at = out.find(row);
    ASSERT_NE(at, std::string::npos) << row << "\n" << out;
    const std::string line = out.substr(at, out.find('\n', at) - at);
    EXPECT_NE(line.find("frames 20 "), std::string::npos) << line;
    const auto m = line.find("median ");
    ASSERT_NE(m, std::string::npos) << line;
    EXPECT_GT(std::atof(line.c_str() + m + 7), 0.0) << line;
  }
  fs::remove_all(dir);
}
