// An MP4 (or other) video written by an `ffmpeg` child reading raw RGB8 frames on its stdin;
// frames are never buffered here. Shared by the headless frame output (frame_output.h) and the
// GUI's video recording. While a pipe is open SIGPIPE is ignored (a dead ffmpeg gives a write
// error, not a killed process); close() restores the previous handler.
//
//   VideoOptions vo; vo.path = "run.mp4"; vo.width = 1280; vo.height = 720;
//   auto v = VideoPipe::open(vo, err);   // null + err if ffmpeg is missing or cannot start
//   Error e = v->write(rgb);             // width × height × 3 bytes, rows top first
//   e = v->close();                      // waits for ffmpeg, reports its failure with its messages
#pragma once

#include "core/common/error.h"

#include <cstdio>
#include <memory>
#include <string>

namespace derg::ui {

struct VideoOptions {
  std::string path;           // video file to write (created or replaced)
  int width = 0, height = 0;  // size of the frames given to write(), px
  double fps = 30;            // frames/s
  std::string codec;          // ffmpeg video encoder; empty: libx264 if available, else mpeg4
  std::string preset;         // libx264 preset (e.g. "veryfast" for live recording); empty: ffmpeg's
  // Odd sizes: false refuses them (yuv420p needs even ones); true crops the last row/column.
  bool crop_to_even = false;
};

class VideoPipe {
 public:
  // Starts ffmpeg. Null and `err` when ffmpeg is not on PATH, the size is not usable or the
  // child cannot be started.
  static std::unique_ptr<VideoPipe> open(const VideoOptions& opt, Error& err);
  // The ffmpeg program on PATH (`ffmpeg` = its path), else the error "video output <path> needs
  // the ffmpeg program, which is not on PATH".
  static Error find_ffmpeg(const std::string& video_path, std::string& ffmpeg);
  ~VideoPipe();  // closes, ignoring errors, if close() was not called
  VideoPipe(const VideoPipe&) = delete;
  VideoPipe& operator=(const VideoPipe&) = delete;

  // Sends one frame (width × height × 3 bytes). An error when ffmpeg stopped reading (the pipe
  // is then closed).
  Error write(const unsigned char* rgb);
  // Waits for ffmpeg and checks its exit status. Idempotent.
  Error close();

  const std::string& path() const { return opt_.path; }
  const std::string& codec() const { return codec_; }  // the encoder in use
  int width() const { return opt_.width; }
  int height() const { return opt_.height; }

 private:
  VideoPipe() = default;
  void restore_sigpipe();
  VideoOptions opt_;
  std::string codec_;
  std::FILE* ffmpeg_ = nullptr;
  std::string log_;  // file that receives ffmpeg's stderr
  bool sigpipe_saved_ = false;
  void* old_sigpipe_ = nullptr;  // struct sigaction
};

// True when an executable `name` is found in a directory of $PATH (its full path in `found`); a
// lookup with nothing to report but "not found" (docs/errors.md, rule 5).
bool find_in_path(const std::string& name, std::string& found);

}  // namespace derg::ui
