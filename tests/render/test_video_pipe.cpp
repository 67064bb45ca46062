// VideoPipe (ui/render/video_pipe.h), the ffmpeg pipe of the headless frame output and the GUI:
// an odd size is cropped to even, a path with spaces and quotes is passed intact, SIGPIPE is
// ignored only while the pipe is open.
#include "ui/render/video_pipe.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <vector>

namespace derg {
namespace {

namespace fs = std::filesystem;

TEST(VideoPipe, OddSizeQuotedPathAndSigpipeRestored) {
  std::string ffmpeg;
  Error err;
  ASSERT_TRUE(ui::find_in_path("ffmpeg", ffmpeg)) << "ffmpeg must be installed for the video test";
  struct sigaction before {
  }, during{}, after{};
  ASSERT_EQ(sigaction(SIGPIPE, nullptr, &before), 0);
  const fs::path dir = fs::temp_directory_path() / ("derg video 'pipe' " + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  ui::VideoOptions vo;
  vo.path = (dir / "it's odd.mp4").string();
  vo.width = 33;
  vo.height = 21;
  vo.fps = 10;
  vo.preset = "veryfast";
  vo.crop_to_even = false;
  EXPECT_FALSE(ui::VideoPipe::open(vo, err));
  EXPECT_NE(err.message.find("even"), std::string::npos) << err.message;
  vo.crop_to_even = true;
  auto v = ui::VideoPipe::open(vo, err);
  ASSERT_TRUE(v) << err.message;
  ASSERT_EQ(sigaction(SIGPIPE, nullptr, &during), 0);
  EXPECT_EQ(during.sa_handler, SIG_IGN);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(vo.width) * vo.height * 3, 128);
  for (int k = 0; k < 5; ++k) ASSERT_EQ(v->write(rgb.data()).message, "");
  ASSERT_EQ(v->close().message, "");
  EXPECT_GT(fs::file_size(vo.path), 100u);
  ASSERT_EQ(sigaction(SIGPIPE, nullptr, &after), 0);
  EXPECT_EQ(after.sa_handler, before.sa_handler);
  err = v->write(rgb.data());
  EXPECT_FALSE(err.ok());  // closed
  fs::remove_all(dir);
}

}  // namespace
}  // namespace derg
