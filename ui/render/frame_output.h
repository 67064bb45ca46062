// Headless frame output: renders the simulation's current state offscreen (EGL, no display)
// and writes PNG frames and/or an MP4 through an `ffmpeg` child (raw RGB frames on its stdin,
// never buffered in memory).
//
//   FrameOptions fo; fo.frames_dir = "out/frames"; fo.video_path = "out/run.mp4";
//   auto out = FrameOutput::open(fo, cfg, err);   // null + err if EGL or ffmpeg is missing
//   every 1/fps s of simulated time: Error e = out->write(sim);
//   e = out->close();                              // waits for ffmpeg, reports its failure
#pragma once

#include "core/scene/camera.h"
#include "core/scene/scene_builder.h"
#include "core/sim/simulation.h"
#include "ui/render/video_pipe.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace derg::ui {

struct FrameOptions {
  std::string frames_dir;          // PNGs frame_000000.png, frame_000001.png, ... here (created); empty: no PNGs
  std::string video_path;          // video file written by ffmpeg (e.g. .mp4); empty: no video
  double fps = 30;                 // video frame rate, frames/s, (0, 240]
  int width = 1280, height = 720;  // image size, pixels, [16, 8192]; even for video (yuv420p)
  // Optional settings (defaults give the standard view).
  int samples = 4;            // MSAA samples, 0 or 1 = none, clamped to the implementation's max
  scene::SceneOptions scene;  // layers and HUD options of the scene builder
  bool auto_camera = true;    // true: SceneBuilder::default_camera of the room; false: `camera`
  scene::Camera camera;       // used when auto_camera is false
  std::string codec;          // ffmpeg video encoder; empty: libx264 if available, else mpeg4
};

class FrameOutput {
 public:
  // Creates the EGL context, the renderer and the outputs. Null and `err` when EGL cannot
  // initialise, ffmpeg is not on PATH (only if video_path is set), a directory cannot be created
  // or an option is out of range.
  static std::unique_ptr<FrameOutput> open(const FrameOptions& opt, const sim::SimConfig& cfg, Error& err);
  ~FrameOutput();  // closes (ignoring errors) if close() was not called
  FrameOutput(const FrameOutput&) = delete;
  FrameOutput& operator=(const FrameOutput&) = delete;

  // Renders the simulation's current state (and adds it to the trails); writes the PNG and/or
  // sends the frame to ffmpeg. An error on a write error or when ffmpeg has exited.
  Error write(const sim::Simulation& sim);
  // Finishes the video (waits for ffmpeg and checks its exit status). Idempotent.
  Error close();

  int frames_written() const { return frames_; }
  // The last rendered image, RGB8, rows top first (width × height × 3 bytes).
  const std::vector<unsigned char>& last_frame() const { return rgb_; }
  int width() const { return opt_.width; }
  int height() const { return opt_.height; }
  // Wall time of the parts of the last write(), ms.
  struct Timing {
    double build = 0;   // scene builder
    double draw = 0;    // GL draw until finished (glFinish)
    double read = 0;    // MSAA resolve and glReadPixels
    double output = 0;  // PNG encode and/or pipe to ffmpeg
    double render() const { return build + draw + read; }
  };
  const Timing& last_timing() const { return timing_; }
  double last_render_ms() const { return timing_.render(); }
  double last_output_ms() const { return timing_.output; }
  // The camera used for the frames.
  const scene::Camera& camera() const { return camera_; }
  scene::SceneBuilder& builder() { return builder_; }
  // The GL renderer string of the EGL context (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
  const std::string& gl_renderer() const;
  // The ffmpeg encoder in use ("" when no video).
  const std::string& codec() const { return codec_; }

 private:
  FrameOutput();
  struct Gl;
  std::unique_ptr<Gl> gl_;
  FrameOptions opt_;
  scene::SceneBuilder builder_;
  scene::Camera camera_;
  scene::DrawList list_;
  std::vector<unsigned char> rgb_;
  std::unique_ptr<VideoPipe> video_;  // null: no video
  std::string codec_;
  int frames_ = 0;
  bool closed_ = false;
  Timing timing_;
};

}  // namespace derg::ui
