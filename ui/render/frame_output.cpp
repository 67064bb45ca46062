// Headless frame output: EGL context + offscreen target + GL renderer, PNG files, ffmpeg pipe
// (video_pipe.h).
// GCC 12 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "ui/render/frame_output.h"

#include "ui/render/egl_context.h"
#include "ui/render/gl_renderer.h"
#include "ui/render/png_writer.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace derg::ui {

namespace fs = std::filesystem;

struct FrameOutput::Gl {
  std::unique_ptr<EglContext> ctx;
  OffscreenTarget target;
  GlRenderer renderer;
  void finish() { gl_finish(); }
};

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

FrameOutput::FrameOutput() : gl_(std::make_unique<Gl>()) {}

FrameOutput::~FrameOutput() {
  (void)close();
  if (gl_ && gl_->ctx) gl_->ctx->make_current();
  gl_.reset();  // GL objects go before the context
}

const std::string& FrameOutput::gl_renderer() const { return gl_->ctx->renderer(); }

std::unique_ptr<FrameOutput> FrameOutput::open(const FrameOptions& opt, const sim::SimConfig& cfg, Error& err) {
  err.clear();
  // Options.
  if (opt.width < 16 || opt.width > 8192 || opt.height < 16 || opt.height > 8192) {
    err = Error{"frame size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
                " is outside 16..8192 pixels"};
    return nullptr;
  }
  if (!(opt.fps > 0.0 && opt.fps <= 240.0)) {
    err = Error{"fps = " + std::to_string(opt.fps) + " is outside (0, 240]"};
    return nullptr;
  }
  if (opt.frames_dir.empty() && opt.video_path.empty()) {
    err = Error{"frame output needs a frames directory or a video path"};
    return nullptr;
  }
  if (!opt.video_path.empty() && (opt.width % 2 || opt.height % 2)) {
    err = Error{"video frames must have an even width and height (yuv420p), got " + std::to_string(opt.width) + "x" +
                std::to_string(opt.height)};
    return nullptr;
  }
  std::string ffmpeg;
  if (!opt.video_path.empty() && (err = VideoPipe::find_ffmpeg(opt.video_path, ffmpeg))) {
    err.message += " (install ffmpeg, or write PNG frames only)";
    return nullptr;
  }

  std::unique_ptr<FrameOutput> fo(new FrameOutput);
  fo->opt_ = opt;
  fo->builder_.options = opt.scene;
  fo->camera_ = opt.auto_camera ? scene::SceneBuilder::default_camera(cfg, double(opt.width) / opt.height) : opt.camera;

  // Directories.
  std::error_code ec;
  if (!opt.frames_dir.empty()) {
    fs::create_directories(opt.frames_dir, ec);
    if (ec || !fs::is_directory(opt.frames_dir)) {
      err = Error{"cannot create the frames directory " + opt.frames_dir + (ec ? ": " + ec.message() : "")};
      return nullptr;
    }
  }
  if (!opt.video_path.empty()) {
    const fs::path parent = fs::path(opt.video_path).parent_path();
    if (!parent.empty()) {
      fs::create_directories(parent, ec);
      if (ec || !fs::is_directory(parent)) {
        err = Error{"cannot create the directory of the video " + opt.video_path + (ec ? ": " + ec.message() : "")};
        return nullptr;
      }
    }
  }

  // GL: headless context, offscreen target, renderer.
  fo->gl_->ctx = EglContext::create(err);
  if (!fo->gl_->ctx) return nullptr;
  if ((err = fo->gl_->target.create(opt.width, opt.height, opt.samples))) return nullptr;
  if ((err = fo->gl_->renderer.init())) return nullptr;
  fo->rgb_.resize(std::size_t(opt.width) * opt.height * 3);

  // Video: an ffmpeg child reading raw RGB frames on stdin.
  if (!opt.video_path.empty()) {
    VideoOptions vo;
    vo.path = opt.video_path;
    vo.width = opt.width;
    vo.height = opt.height;
    vo.fps = opt.fps;
    vo.codec = opt.codec;
    fo->video_ = VideoPipe::open(vo, err);
    if (!fo->video_) return nullptr;
    fo->codec_ = fo->video_->codec();
  }
  return fo;
}

Error FrameOutput::write(const sim::Simulation& sim) {
  if (closed_) return Error{"frame output is closed"};
  auto t = std::chrono::steady_clock::now();
  gl_->ctx->make_current();
  builder_.observe(scene::current_record(sim));
  builder_.build(sim, opt_.width, opt_.height, list_);  // live: inbox graph, sampled field
  timing_.build = ms_since(t);
  t = std::chrono::steady_clock::now();
  gl_->target.bind();
  gl_->renderer.render(list_, camera_, opt_.width, opt_.height);
  gl_->finish();
  timing_.draw = ms_since(t);
  t = std::chrono::steady_clock::now();
  gl_->target.read_rgb(rgb_.data());
  timing_.read = ms_since(t);

  const auto t1 = std::chrono::steady_clock::now();
  if (!opt_.frames_dir.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", frames_);
    if (Error e = write_png((fs::path(opt_.frames_dir) / name).string(), opt_.width, opt_.height, rgb_.data()))
      return e;
  }
  if (video_) {
    if (Error e = video_->write(rgb_.data())) {
      video_.reset();
      return e;
    }
  }
  timing_.output = ms_since(t1);
  ++frames_;
  return {};
}

Error FrameOutput::close() {
  if (closed_) return {};
  closed_ = true;
  Error err;
  if (video_) {
    err = video_->close();
    video_.reset();
  }
  return err;
}

}  // namespace derg::ui
