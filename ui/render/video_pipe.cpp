// VideoPipe: see video_pipe.h.
// GCC 12 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "ui/render/video_pipe.h"

#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace derg::ui {

namespace fs = std::filesystem;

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

Error VideoPipe::find_ffmpeg(const std::string& video_path, std::string& ffmpeg) {
  if (find_in_path("ffmpeg", ffmpeg)) return {};
  return Error{"video output " + video_path + " needs the ffmpeg program, which is not on PATH"};
}

std::unique_ptr<VideoPipe> VideoPipe::open(const VideoOptions& opt, Error& err) {
  err.clear();
  if (opt.width < 2 || opt.height < 2) {
    err = Error{"video: frame size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) + " is too small"};
    return nullptr;
  }
  if (!opt.crop_to_even && (opt.width % 2 || opt.height % 2)) {
    err = Error{"video frames must have an even width and height (yuv420p), got " + std::to_string(opt.width) + "x" +
                std::to_string(opt.height)};
    return nullptr;
  }
  std::string ffmpeg;
  if ((err = find_ffmpeg(opt.path, ffmpeg))) {
    err.message += " (install ffmpeg)";
    return nullptr;
  }
  std::unique_ptr<VideoPipe> v(new VideoPipe);
  v->opt_ = opt;
  v->codec_ = opt.codec;
  if (v->codec_.empty()) {
    const std::string enc = run_capture(sh_quote(ffmpeg) + " -hide_banner -encoders 2>/dev/null");
    v->codec_ = enc.find(" libx264 ") != std::string::npos ? "libx264" : "mpeg4";
  }
  char tmpl[] = "/tmp/derg-ffmpeg-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) {
    err = Error{std::string("cannot create a temporary file for ffmpeg's messages: ") + std::strerror(errno)};
    return nullptr;
  }
  ::close(fd);
  v->log_ = tmpl;
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.6g", opt.fps);
  std::string cmd = sh_quote(ffmpeg) + " -nostdin -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " +
                    std::to_string(opt.width) + "x" + std::to_string(opt.height) + " -r " + fps + " -i - -an";
  if (opt.width % 2 || opt.height % 2)
    cmd += " -vf crop=" + std::to_string(opt.width & ~1) + ":" + std::to_string(opt.height & ~1) + ":0:0";
  cmd += " -pix_fmt yuv420p -c:v " + sh_quote(v->codec_);
  if (v->codec_ == "mpeg4") cmd += " -q:v 3";
  if (v->codec_ == "libx264" && !opt.preset.empty()) cmd += " -preset " + sh_quote(opt.preset);
  cmd += " " + sh_quote(opt.path) + " 2>" + sh_quote(v->log_);
  // A dead ffmpeg must give a write error, not kill us with SIGPIPE.
  struct sigaction ign {
  }, old{};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  if (sigaction(SIGPIPE, &ign, &old) == 0) {
    v->old_sigpipe_ = new struct sigaction(old);
    v->sigpipe_saved_ = true;
  }
  v->ffmpeg_ = popen(cmd.c_str(), "w");
  if (!v->ffmpeg_) {
    err = Error{std::string("cannot start ffmpeg: ") + std::strerror(errno)};
    return nullptr;
  }
  return v;
}

VideoPipe::~VideoPipe() { (void)close(); }

Error VideoPipe::write(const unsigned char* rgb) {
  if (!ffmpeg_) return Error{"video " + opt_.path + " is closed"};
  const std::size_t size = static_cast<std::size_t>(opt_.width) * opt_.height * 3;
  if (std::fwrite(rgb, 1, size, ffmpeg_) != size || std::fflush(ffmpeg_) != 0) {
    const std::string why = std::strerror(errno);
    pclose(ffmpeg_);
    ffmpeg_ = nullptr;
    const std::string log = read_head(log_);
    Error e{"ffmpeg stopped accepting frames for " + opt_.path + " (" + why + ")" +
            (log.empty() ? std::string() : ": " + log)};
    (void)close();  // removes the log, restores SIGPIPE (ffmpeg is reaped already: no error of its own)
    return e;
  }
  return {};
}

Error VideoPipe::close() {
  Error err;
  if (ffmpeg_) {
    const int st = pclose(ffmpeg_);
    ffmpeg_ = nullptr;
    if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      const std::string log = read_head(log_);
      err =
          Error{"ffmpeg failed to write " + opt_.path +
                (st != -1 && WIFEXITED(st) ? " (exit status " + std::to_string(WEXITSTATUS(st)) + ")" : std::string()) +
                (log.empty() ? std::string() : ": " + log)};
    }
  }
  if (!log_.empty()) {
    std::error_code ec;
    fs::remove(log_, ec);
    log_.clear();
  }
  restore_sigpipe();
  return err;
}

void VideoPipe::restore_sigpipe() {
  if (!sigpipe_saved_) return;
  auto* old = static_cast<struct sigaction*>(old_sigpipe_);
  sigaction(SIGPIPE, old, nullptr);
  delete old;
  old_sigpipe_ = nullptr;
  sigpipe_saved_ = false;
}

}  // namespace derg::ui
