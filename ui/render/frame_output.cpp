// Headless frame output: EGL context + offscreen target + GL renderer, PNG files, ffmpeg pipe.
// GCC 12 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "ui/render/frame_output.h"

#include "ui/render/egl_context.h"
#include "ui/render/gl_renderer.h"
#include "ui/render/png_writer.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace derg::ui {

namespace fs = std::filesystem;

struct FrameOutput::Gl {
  std::unique_ptr<EglContext> ctx;
  OffscreenTarget target;
  GlRenderer renderer;
  void finish() { gl_finish(); }
};

namespace {

// Single-quotes a string for /bin/sh.
std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string read_head(const std::string& path, std::size_t max_chars = 600) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  if (s.size() > max_chars) s = s.substr(0, max_chars) + "...";
  return s;
}

// Output of a short shell command (first 64 KB).
std::string run_capture(const std::string& cmd) {
  std::string out;
  if (std::FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0 && out.size() < 65536) out.append(buf, n);
    pclose(p);
  }
  return out;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

bool find_in_path(const std::string& name, std::string& found) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string p = dir + "/" + name;
    if (::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p)) {
      found = p;
      return true;
    }
  }
  return false;
}

FrameOutput::FrameOutput() : gl_(std::make_unique<Gl>()) {}

FrameOutput::~FrameOutput() {
  std::string ignored;
  close(ignored);
  if (gl_ && gl_->ctx) gl_->ctx->make_current();
  gl_.reset();  // GL objects go before the context
}

const std::string& FrameOutput::gl_renderer() const { return gl_->ctx->renderer(); }

std::unique_ptr<FrameOutput> FrameOutput::open(const FrameOptions& opt, const sim::SimConfig& cfg,
                                               std::string& error) {
  error.clear();
  // Options.
  if (opt.width < 16 || opt.width > 8192 || opt.height < 16 || opt.height > 8192) {
    error = "frame size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
            " is outside 16..8192 pixels";
    return nullptr;
  }
  if (!(opt.fps > 0.0 && opt.fps <= 240.0)) {
    error = "fps = " + std::to_string(opt.fps) + " is outside (0, 240]";
    return nullptr;
  }
  if (opt.frames_dir.empty() && opt.video_path.empty()) {
    error = "frame output needs a frames directory or a video path";
    return nullptr;
  }
  if (!opt.video_path.empty() && (opt.width % 2 || opt.height % 2)) {
    error = "video frames must have an even width and height (yuv420p), got " +
            std::to_string(opt.width) + "x" + std::to_string(opt.height);
    return nullptr;
  }
  std::string ffmpeg;
  if (!opt.video_path.empty() && !find_in_path("ffmpeg", ffmpeg)) {
    error = "video output " + opt.video_path +
            " needs the ffmpeg program, which is not on PATH (install ffmpeg, or write PNG frames only)";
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
      error = "cannot create the frames directory " + opt.frames_dir + (ec ? ": " + ec.message() : "");
      return nullptr;
    }
  }
  if (!opt.video_path.empty()) {
    const fs::path parent = fs::path(opt.video_path).parent_path();
    if (!parent.empty()) {
      fs::create_directories(parent, ec);
      if (ec || !fs::is_directory(parent)) {
        error = "cannot create the directory of the video " + opt.video_path + (ec ? ": " + ec.message() : "");
        return nullptr;
      }
    }
  }

  // GL: headless context, offscreen target, renderer.
  fo->gl_->ctx = EglContext::create(error);
  if (!fo->gl_->ctx) return nullptr;
  if (!fo->gl_->target.create(opt.width, opt.height, opt.samples, error)) return nullptr;
  if (!fo->gl_->renderer.init(error)) return nullptr;
  fo->rgb_.resize(std::size_t(opt.width) * opt.height * 3);

  // Video: an ffmpeg child reading raw RGB frames on stdin.
  if (!opt.video_path.empty()) {
    fo->codec_ = opt.codec;
    if (fo->codec_.empty()) {
      const std::string enc = run_capture(sh_quote(ffmpeg) + " -hide_banner -encoders 2>/dev/null");
      fo->codec_ = enc.find(" libx264 ") != std::string::npos ? "libx264" : "mpeg4";
    }
    char tmpl[] = "/tmp/derg-ffmpeg-XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd < 0) {
      error = std::string("cannot create a temporary file for ffmpeg's messages: ") + std::strerror(errno);
      return nullptr;
    }
    ::close(fd);
    fo->ffmpeg_log_ = tmpl;
    char fps[32];
    std::snprintf(fps, sizeof fps, "%.6g", opt.fps);
    std::string cmd = sh_quote(ffmpeg) + " -nostdin -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " +
                      std::to_string(opt.width) + "x" + std::to_string(opt.height) + " -r " + fps +
                      " -i - -an -pix_fmt yuv420p -c:v " + sh_quote(fo->codec_);
    if (fo->codec_ == "mpeg4") cmd += " -q:v 3";
    cmd += " " + sh_quote(opt.video_path) + " 2>" + sh_quote(fo->ffmpeg_log_);
    // A dead ffmpeg must give a write error, not kill us with SIGPIPE.
    struct sigaction ign {}, old {};
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    if (sigaction(SIGPIPE, &ign, &old) == 0) {
      fo->old_sigpipe_ = new struct sigaction(old);
      fo->sigpipe_saved_ = true;
    }
    fo->ffmpeg_ = popen(cmd.c_str(), "w");
    if (!fo->ffmpeg_) {
      error = std::string("cannot start ffmpeg: ") + std::strerror(errno);
      return nullptr;
    }
  }
  return fo;
}

bool FrameOutput::write(const sim::Simulation& sim, std::string& error) {
  error.clear();
  if (closed_) {
    error = "frame output is closed";
    return false;
  }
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
    if (!write_png((fs::path(opt_.frames_dir) / name).string(), opt_.width, opt_.height, rgb_.data(), error))
      return false;
  }
  if (ffmpeg_) {
    const std::size_t n = std::fwrite(rgb_.data(), 1, rgb_.size(), ffmpeg_);
    if (n != rgb_.size() || std::fflush(ffmpeg_) != 0) {
      const std::string why = std::strerror(errno);
      pclose(ffmpeg_);
      ffmpeg_ = nullptr;
      const std::string log = read_head(ffmpeg_log_);
      error = "ffmpeg stopped accepting frames for " + opt_.video_path + " (" + why + ")" +
              (log.empty() ? std::string() : ": " + log);
      return false;
    }
  }
  timing_.output = ms_since(t1);
  ++frames_;
  return true;
}

bool FrameOutput::close(std::string& error) {
  error.clear();
  if (closed_) return true;
  closed_ = true;
  bool ok = true;
  if (ffmpeg_) {
    const int st = pclose(ffmpeg_);
    ffmpeg_ = nullptr;
    if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      const std::string log = read_head(ffmpeg_log_);
      error = "ffmpeg failed to write " + opt_.video_path +
              (st != -1 && WIFEXITED(st) ? " (exit status " + std::to_string(WEXITSTATUS(st)) + ")" : std::string()) +
              (log.empty() ? std::string() : ": " + log);
      ok = false;
    }
  }
  if (!ffmpeg_log_.empty()) {
    std::error_code ec;
    fs::remove(ffmpeg_log_, ec);
    ffmpeg_log_.clear();
  }
  if (sigpipe_saved_) {
    auto* old = static_cast<struct sigaction*>(old_sigpipe_);
    sigaction(SIGPIPE, old, nullptr);
    delete old;
    old_sigpipe_ = nullptr;
    sigpipe_saved_ = false;
  }
  return ok;
}

}  // namespace derg::ui
