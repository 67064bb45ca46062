// A headless OpenGL 3.3 core context through EGL, with no display and no surface: the Mesa
// surfaceless platform first, then an EGL device. Rendering goes into an OffscreenTarget (FBO).
#pragma once

#include "core/common/error.h"

#include <memory>
#include <string>

namespace derg::ui {

class EglContext {
 public:
  // Creates the context and makes it current on this thread; null and a message naming the
  // failing EGL step (and what to install) in `err` when EGL or GL 3.3 is unavailable.
  static std::unique_ptr<EglContext> create(Error& err);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  // Makes the context current on the calling thread again; false if EGL refuses (nothing more to
  // say: docs/errors.md, rule 5).
  bool make_current();
  // "surfaceless" or "device", and the GL renderer string (e.g. "llvmpipe ...").
  const std::string& platform() const { return platform_; }
  const std::string& renderer() const { return renderer_; }

 private:
  EglContext() = default;
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string platform_, renderer_;
};

// An offscreen colour + depth framebuffer, optionally multisampled (resolved by a blit before
// reading). Needs a current GL context for its whole life.
class OffscreenTarget {
 public:
  OffscreenTarget() = default;
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  // (Re)creates buffers of width × height pixels with `samples` (0 or 1: no MSAA; clamped to the
  // implementation's maximum). An error if the size is out of range or the framebuffer is
  // incomplete.
  Error create(int width, int height, int samples);
  // Binds the framebuffer to draw into and sets the viewport.
  void bind();
  // Resolves (if multisampled) and reads the image as tightly packed RGB8, top row first.
  void read_rgb(unsigned char* out);
  int width() const { return w_; }
  int height() const { return h_; }
  int samples() const { return samples_; }

 private:
  void destroy();
  int w_ = 0, h_ = 0, samples_ = 0;
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;      // draw framebuffer (maybe multisampled)
  unsigned resolve_fbo_ = 0, resolve_color_ = 0;  // single-sample resolve target
};

// Reads the currently bound read framebuffer's w × h colour as RGB8, top row first (flipping
// GL's bottom-up rows). Used by OffscreenTarget and read_drawn_framebuffer_rgb.
void read_framebuffer_rgb(int w, int h, unsigned char* out);
// Reads what the last draw went to (the bound draw framebuffer: a window's back buffer or an
// FBO) the same way. Used by the GUI's screenshots and video.
void read_drawn_framebuffer_rgb(int w, int h, unsigned char* out);
// glFinish(): waits until all submitted GL work is done (for timing).
void gl_finish();

}  // namespace derg::ui
