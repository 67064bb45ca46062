// Headless EGL context (surfaceless Mesa platform or EGL device) and offscreen framebuffer.
#include "ui/render/egl_context.h"

#include "ui/render/gl_common.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <vector>

namespace derg::ui {

namespace {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return "EGL error 0x" + [e] {
        char b[16];
        std::snprintf(b, sizeof b, "%x", e);
        return std::string(b);
      }();
  }
}

bool has_ext(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)); p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

constexpr const char* kHint =
    " (headless rendering needs EGL with Mesa: install libegl1 and libgl1-mesa-dri; set "
    "LIBGL_ALWAYS_SOFTWARE=1 to force llvmpipe)";

// Opens an initialised display on the surfaceless platform, else on the first EGL device.
EGLDisplay open_display(std::string& platform, std::string& error) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client) {
    error = "EGL: no client extensions (EGL_EXT_client_extensions missing)";
    return EGL_NO_DISPLAY;
  }
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) {
    error = "EGL: eglGetPlatformDisplayEXT is not available";
    return EGL_NO_DISPLAY;
  }
  std::string tried;
  if (has_ext(client, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) {
      platform = "surfaceless";
      return d;
    }
    tried += "surfaceless platform: " + egl_error_name(eglGetError()) + "; ";
  } else {
    tried += "no EGL_MESA_platform_surfaceless; ";
  }
  if (has_ext(client, "EGL_EXT_platform_device")) {
    auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    EGLDeviceEXT devs[8];
    EGLint n = 0;
    if (query_devices && query_devices(8, devs, &n)) {
      for (EGLint i = 0; i < n; ++i) {
        EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devs[i], nullptr);
        EGLint major = 0, minor = 0;
        if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) {
          platform = "device";
          return d;
        }
      }
    }
    tried += "device platform: no usable device; ";
  } else {
    tried += "no EGL_EXT_platform_device; ";
  }
  error = "EGL: cannot open a display without a window system (" + tried.substr(0, tried.size() - 2) + ")";
  return EGL_NO_DISPLAY;
}

}  // namespace

std::unique_ptr<EglContext> EglContext::create(Error& err) {
  err.clear();
  std::string error;  // open_display()'s message
  std::unique_ptr<EglContext> c(new EglContext);
  EGLDisplay dpy = open_display(c->platform_, error);
  if (dpy == EGL_NO_DISPLAY) {
    err = Error{error + kHint};
    return nullptr;
  }
  c->display_ = dpy;
  const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
  if (!has_ext(ext, "EGL_KHR_surfaceless_context")) {
    err = Error{std::string("EGL: the display lacks EGL_KHR_surfaceless_context") + kHint};
    return nullptr;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    err = Error{"EGL: eglBindAPI(EGL_OPENGL_API) failed: " + egl_error_name(eglGetError()) + kHint};
    return nullptr;
  }
  // A config is needed unless EGL_KHR_no_config_context; ask for any desktop-GL capable one.
  EGLConfig cfg = nullptr;
  if (!has_ext(ext, "EGL_KHR_no_config_context")) {
    const EGLint attrs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(dpy, attrs, &cfg, 1, &n) || n < 1) {
      err = Error{"EGL: no config supports desktop OpenGL: " + egl_error_name(eglGetError()) + kHint};
      return nullptr;
    }
  }
  const EGLint ctx_attrs[] = {
      EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attrs);
  if (ctx == EGL_NO_CONTEXT) {
    err = Error{"EGL: cannot create an OpenGL 3.3 core context: " + egl_error_name(eglGetError()) + kHint};
    return nullptr;
  }
  c->context_ = ctx;
  if (!c->make_current()) {
    err = Error{"EGL: eglMakeCurrent without a surface failed: " + egl_error_name(eglGetError()) + kHint};
    return nullptr;
  }
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  c->renderer_ = r ? r : "unknown";
  return c;
}

EglContext::~EglContext() {
  if (display_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_) eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
}

bool EglContext::make_current() {
  return eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_TRUE;
}

// [SECTION] offscreen framebuffer

OffscreenTarget::~OffscreenTarget() { destroy(); }

void OffscreenTarget::destroy() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (resolve_fbo_) glDeleteFramebuffers(1, &resolve_fbo_);
  if (color_) glDeleteRenderbuffers(1, &color_);
  if (depth_) glDeleteRenderbuffers(1, &depth_);
  if (resolve_color_) glDeleteRenderbuffers(1, &resolve_color_);
  fbo_ = resolve_fbo_ = color_ = depth_ = resolve_color_ = 0;
}

Error OffscreenTarget::create(int width, int height, int samples) {
  destroy();
  GLint max_size = 0, max_samples = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (width < 1 || height < 1 || width > max_size || height > max_size) {
    return Error{"offscreen framebuffer: size " + std::to_string(width) + "x" + std::to_string(height) +
                 " is outside 1.." + std::to_string(max_size)};
  }
  w_ = width;
  h_ = height;
  samples_ = samples <= 1 ? 0 : std::min(samples, int(max_samples));
  auto make_rb = [&](GLenum fmt, int s) {
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    if (s > 0) glRenderbufferStorageMultisample(GL_RENDERBUFFER, s, fmt, w_, h_);
    else glRenderbufferStorage(GL_RENDERBUFFER, fmt, w_, h_);
    return rb;
  };
  color_ = make_rb(GL_RGBA8, samples_);
  depth_ = make_rb(GL_DEPTH24_STENCIL8, samples_);
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth_);
  GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (st == GL_FRAMEBUFFER_COMPLETE && samples_ > 0) {
    resolve_color_ = make_rb(GL_RGBA8, 0);
    glGenFramebuffers(1, &resolve_fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color_);
    st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (st != GL_FRAMEBUFFER_COMPLETE) {
    char b[64];
    std::snprintf(b, sizeof b, "offscreen framebuffer incomplete (status 0x%x)", unsigned(st));
    destroy();
    return Error{b};
  }
  return {};
}

void OffscreenTarget::bind() {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, w_, h_);
}

void OffscreenTarget::read_rgb(unsigned char* out) {
  if (samples_ > 0) {
    // Resolve the multisampled image into the single-sample buffer, then read that.
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
    glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  } else {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  }
  read_framebuffer_rgb(w_, h_, out);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
}

void gl_finish() { glFinish(); }

void read_framebuffer_rgb(int w, int h, unsigned char* out) {
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, out);
  // GL rows run bottom-up: swap them in place so the first row is the top of the image.
  const size_t row = size_t(w) * 3;
  std::vector<unsigned char> tmp(row);
  for (int y = 0; y < h / 2; ++y) {
    unsigned char* a = out + size_t(y) * row;
    unsigned char* b = out + size_t(h - 1 - y) * row;
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
}

void read_drawn_framebuffer_rgb(int w, int h, unsigned char* out) {
  GLint draw_fbo = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_fbo);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(draw_fbo));
  if (draw_fbo == 0) glReadBuffer(GL_BACK);
  read_framebuffer_rgb(w, h, out);
}

}  // namespace derg::ui
