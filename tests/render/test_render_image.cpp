// Headless image tests of the GL renderer (EGL surfaceless + Mesa). Assertions are on pixel
// neighbourhoods found through Camera::project, so they hold for any conforming rasteriser.
// If EGL cannot initialise every test FAILS with the reason.
#include "core/scene/scene_builder.h"
#include "ui/render/egl_context.h"
#include "ui/render/frame_output.h"
#include "ui/render/gl_renderer.h"
#include "ui/render/png_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

using namespace derg;
namespace fs = std::filesystem;

namespace {

struct Rgb {
  float r, g, b;
};

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> px;
  Rgb at(int x, int y) const {
    const unsigned char* p = &px[(std::size_t(y) * w + x) * 3];
    return {p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f};
  }
};

// One EGL context and renderer for the whole suite.
class RenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ctx_ = ui::EglContext::create(error_).release();
    if (!ctx_) return;
    renderer_ = new ui::GlRenderer;
    if ((error_ = renderer_->init())) {
      delete renderer_;
      renderer_ = nullptr;
    }
  }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
    delete ctx_;
    ctx_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(ctx_, nullptr) << "EGL headless context unavailable: " << error_.message;
    ASSERT_NE(renderer_, nullptr) << "GL renderer failed to initialise: " << error_.message;
  }
  Image render(const scene::DrawList& list, const scene::Camera& cam, int w, int h, int samples = 0) {
    ui::OffscreenTarget t;
    EXPECT_EQ(t.create(w, h, samples).message, "");
    t.bind();
    renderer_->render(list, cam, w, h);
    Image img;
    img.w = w;
    img.h = h;
    img.px.resize(std::size_t(w) * h * 3);
    t.read_rgb(img.px.data());
    return img;
  }
  static ui::EglContext* ctx_;
  static ui::GlRenderer* renderer_;
  static Error error_;
};
ui::EglContext* RenderTest::ctx_ = nullptr;
ui::GlRenderer* RenderTest::renderer_ = nullptr;
Error RenderTest::error_;

bool close_to(const Rgb& a, const scene::Color& b, float tol) {
  return std::abs(a.r - b.r) < tol && std::abs(a.g - b.g) < tol && std::abs(a.b - b.b) < tol;
}

// Pixels of img differing from the background by more than tol in some channel.
int count_non_background(const Image& img, const scene::Color& bg, int x0 = 0, int y0 = 0, int x1 = -1, int y1 = -1,
                         float tol = 0.06f) {
  if (x1 < 0) x1 = img.w;
  if (y1 < 0) y1 = img.h;
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(img.h, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.w, x1); ++x) n += !close_to(img.at(x, y), bg, tol);
  return n;
}

// Best match in a (2r+1)^2 neighbourhood of the projected pixel: predicate over pixels.
template <class Pred>
bool any_near(const Image& img, const scene::Vec2& c, int r, Pred pred) {
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int x = int(c.x()) + dx, y = int(c.y()) + dy;
      if (x >= 0 && y >= 0 && x < img.w && y < img.h && pred(img.at(x, y))) return true;
    }
  return false;
}

// Hue test robust to lighting: the colour's dominant channel is the same and clearly dominant.
bool same_hue(const Rgb& p, const scene::Color& c) {
  const float pm = std::max({p.r, p.g, p.b}), cm = std::max({c.r, c.g, c.b});
  if (pm < 0.15f) return false;
  const float dr = p.r / pm - c.r / cm, dg = p.g / pm - c.g / cm, db = p.b / pm - c.b / cm;
  return dr * dr + dg * dg + db * db < 0.08f;
}

scene::Layers only(bool scene::Layers::*field) {
  scene::Layers l;
  l.room = l.floor_grid = l.obstacles = l.drones = l.targets = l.references = l.trails = false;
  l.safety = l.prediction = l.nav_field = l.comm_graph = l.labels = l.hud = false;
  l.*field = true;
  return l;
}

sim::SimConfig two_agents() {
  sim::SimConfig cfg;
  for (int i = 0; i < 2; ++i) {
    sim::AgentSetup a;
    a.p0 = Vec3(i == 0 ? -1.0 : 1.0, 0.3, 1.2);
    a.name = "cf" + std::to_string(i + 1);
    cfg.agents.push_back(a);
  }
  cfg.governor.protocol = governor::Protocol::Spheres;
  return cfg;
}

sim::StepRecord record_of(const sim::SimConfig& cfg) {
  sim::StepRecord rec;
  rec.t = 3.5;
  for (const auto& a : cfg.agents) {
    sim::AgentRecord r;
    r.p = r.v = r.r = a.p0;
    r.gov.delta = cfg.governor.kappa;
    rec.agents.push_back(r);
  }
  return rec;
}

}  // namespace

TEST_F(RenderTest, EmptyListIsBackgroundOnly) {
  scene::DrawList list;
  const Image img = render(list, scene::Camera{}, 160, 120);
  EXPECT_EQ(count_non_background(img, list.background), 0);
  EXPECT_TRUE(close_to(img.at(80, 60), list.background, 0.01f));
}

TEST_F(RenderTest, RoomFrameIsNotBlank) {
  const auto cfg = two_agents();
  scene::SceneBuilder b;
  b.options.layers = only(&scene::Layers::room);
  b.options.layers.floor_grid = true;
  scene::DrawList list;
  const int w = 320, h = 180;
  b.build(cfg, record_of(cfg), w, h, list);
  const Image img = render(list, scene::SceneBuilder::default_camera(cfg, double(w) / h), w, h);
  // The floor plate alone covers a large part of the default view.
  EXPECT_GT(count_non_background(img, list.background), w * h / 8);
  // Every room corner projects inside the image and is drawn (a room edge passes there).
  const auto cam = scene::SceneBuilder::default_camera(cfg, double(w) / h);
  const world::Room& room = cfg.world.room;
  for (int k = 0; k < 8; ++k) {
    const Vec3 x((k & 1) ? room.max.x() : room.min.x(), (k & 2) ? room.max.y() : room.min.y(),
                 (k & 4) ? room.max.z() : room.min.z());
    scene::Vec2 px;
    ASSERT_TRUE(cam.project(x, w, h, px));
    EXPECT_TRUE(any_near(img, px, 2, [&](const Rgb& p) { return !close_to(p, list.background, 0.06f); }))
        << "corner " << k << " at " << px.transpose();
  }
}

TEST_F(RenderTest, AgentShowsItsColourAtItsProjectedPixel) {
  const auto cfg = two_agents();
  scene::SceneBuilder b;
  b.options.layers = only(&scene::Layers::drones);
  b.options.drone_scale = 3.0;
  scene::DrawList list;
  const int w = 480, h = 270;
  const auto rec = record_of(cfg);
  b.build(cfg, rec, w, h, list);
  const auto cam = scene::SceneBuilder::default_camera(cfg, double(w) / h);
  for (int samples : {0, 4}) {
    const Image img = render(list, cam, w, h, samples);
    for (int i = 0; i < 2; ++i) {
      scene::Vec2 px;
      ASSERT_TRUE(cam.project(rec.agents[i].p, w, h, px));
      const scene::Color c = scene::agent_color(i);
      EXPECT_TRUE(any_near(img, px, 2, [&](const Rgb& p) { return same_hue(p, c); }))
          << "agent " << i << " at pixel " << px.transpose() << " with " << samples << " samples";
      // And not the other agent's colour.
      EXPECT_FALSE(any_near(img, px, 2, [&](const Rgb& p) { return same_hue(p, scene::agent_color(1 - i)); }));
    }
    // Half-way between the agents there is nothing.
    scene::Vec2 mid;
    ASSERT_TRUE(cam.project(0.5 * (rec.agents[0].p + rec.agents[1].p), w, h, mid));
    EXPECT_TRUE(close_to(img.at(int(mid.x()), int(mid.y())), list.background, 0.02f));
  }
}

TEST_F(RenderTest, ImageRowsAreTopFirst) {
  // A large sphere high in the view must appear in the top half of the image.
  scene::DrawList list;
  list.spheres.push_back({Vec3(0, 0, 2.0), 0.3, {0.9f, 0.9f, 0.2f, 1.0f}, false});
  scene::Camera cam = scene::Camera::front(Vec3(0, 0, 1.0), 3.0);
  const int w = 200, h = 200;
  scene::Vec2 px;
  ASSERT_TRUE(cam.project(Vec3(0, 0, 2.0), w, h, px));
  ASSERT_LT(px.y(), h / 2.0);
  for (int samples : {0, 4}) {
    const Image img = render(list, cam, w, h, samples);
    EXPECT_GT(count_non_background(img, list.background, 0, 0, w, h / 2), 200);
    EXPECT_EQ(count_non_background(img, list.background, 0, h / 2 + 20, w, h), 0);
    const Rgb c = img.at(int(px.x()), int(px.y()));
    EXPECT_GT(c.r, 0.4f);
    EXPECT_GT(c.g, 0.4f);
    EXPECT_LT(c.b, 0.5f * c.r);
  }
}

TEST_F(RenderTest, ViolatingAgentsSphereIsRedAndSafeOneGreen) {
  const auto cfg = two_agents();
  auto rec = record_of(cfg);
  rec.agents[0].violation = true;                // agent 0 violated
  rec.agents[1].gov.delta = cfg.governor.kappa;  // agent 1 unconstrained
  scene::SceneBuilder b;
  b.options.layers = only(&scene::Layers::safety);
  scene::DrawList list;
  const int w = 480, h = 270;
  b.build(cfg, rec, w, h, list);
  const auto cam = scene::SceneBuilder::default_camera(cfg, double(w) / h);
  const Image img = render(list, cam, w, h);
  for (int i = 0; i < 2; ++i) {
    scene::Vec2 px;
    ASSERT_TRUE(cam.project(rec.agents[i].v, w, h, px));
    const Rgb p = img.at(int(px.x()), int(px.y()));
    if (i == 0) {
      EXPECT_GT(p.r, 1.8f * p.g) << "violating sphere not red: " << p.r << " " << p.g << " " << p.b;
      EXPECT_GT(p.r, 1.8f * p.b);
    } else {
      EXPECT_GT(p.g, 1.5f * p.r) << "safe sphere not green: " << p.r << " " << p.g << " " << p.b;
      EXPECT_GT(p.g, 1.5f * p.b);
    }
  }
}

TEST_F(RenderTest, HudDrawsPanelAndText) {
  const auto cfg = two_agents();
  scene::SceneBuilder b;
  b.options.layers = only(&scene::Layers::hud);
  scene::DrawList list;
  const int w = 640, h = 360;
  b.build(cfg, record_of(cfg), w, h, list);
  ASSERT_FALSE(list.rects.empty());
  const scene::Rect2D panel = list.rects.front();
  const Image img = render(list, scene::Camera{}, w, h);
  const int x0 = int(panel.x), y0 = int(panel.y), x1 = int(panel.x + panel.w), y1 = int(panel.y + panel.h);
  const int area = (x1 - x0) * (y1 - y0);
  // The panel darkens the background (by about 0.04), and bright glyph pixels are inside it.
  EXPECT_GT(count_non_background(img, list.background, x0, y0, x1, y1, 0.025f), area * 3 / 4);
  int bright = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const Rgb p = img.at(x, y);
      bright += (p.r + p.g + p.b) / 3 > 0.6f;
    }
  EXPECT_GT(bright, 200);
  // Outside the panel nothing is drawn.
  EXPECT_EQ(count_non_background(img, list.background, x1 + 2, y1 + 2, w, h), 0);
}

TEST_F(RenderTest, LineWidthIsInPixels) {
  scene::DrawList list;
  const scene::Camera cam = scene::Camera::front(Vec3(0, 0, 1), 3.0);
  list.lines.push_back({Vec3(-1, 0, 1), Vec3(1, 0, 1), {1, 1, 1, 1}, 6.0f});
  const int w = 200, h = 200;
  const Image img = render(list, cam, w, h);
  // Count covered rows in the middle column.
  int rows = 0;
  for (int y = 0; y < h; ++y) rows += img.at(w / 2, y).r > 0.5f;
  EXPECT_GE(rows, 5);
  EXPECT_LE(rows, 7);
}

TEST_F(RenderTest, ManyDronesRenderQuickly) {
  // 1000 drones with their safety spheres: instancing keeps this to a few draw calls.
  scene::DrawList list;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(-1.8 + 0.12 * (i % 30), -1.8 + 0.12 * ((i / 30) % 30), 0.5 + 0.5 * (i / 900));
    list.drones.push_back({p, Quat::Identity(), 0.046, 0.024, scene::agent_color(i), i});
    list.spheres.push_back({p, 0.05, {0.2f, 0.9f, 0.3f, 0.2f}, false});
  }
  const int w = 640, h = 360;
  const Image img = render(list, scene::Camera::framing(Vec3(-2, -2, 0), Vec3(2, 2, 2.5), double(w) / h), w, h);
  EXPECT_LE(renderer_->stats().draw_calls, 10);
  // Body, two arms, four rotors each (the motors are left out: arms of ~3 px) and the spheres.
  EXPECT_EQ(renderer_->stats().instances, 1000 * 7 + 1000);
  EXPECT_GT(count_non_background(img, list.background), w * h / 20);
}

TEST_F(RenderTest, SmallSpheresKeepTheirAreaAtLowDetail) {
  // Spheres from 2 to 40 px in radius pick coarser meshes as they shrink; each still covers
  // about the area of its disc on screen.
  const int w = 400, h = 400;
  scene::Camera cam = scene::Camera::top(Vec3(0, 0, 0), 2.0);
  const double px_per_m = h / (2.0 * std::tan(0.5 * cam.fov_y)) / cam.distance;
  for (double rpx : {2.5, 5.0, 12.0, 40.0}) {
    scene::DrawList list;
    list.spheres.push_back({Vec3(0, 0, 0), rpx / px_per_m, {1, 1, 1, 1}, false});
    const Image img = render(list, cam, w, h);
    const double area = 3.14159265 * rpx * rpx;
    const int n = count_non_background(img, list.background);
    EXPECT_GT(n, 0.75 * area) << "radius " << rpx << " px";
    EXPECT_LT(n, 1.25 * area + 2.0 * 3.14159265 * rpx) << "radius " << rpx << " px";
  }
}

TEST_F(RenderTest, FlatDiscsShowTheirCapFromAboveAndBelow) {
  // A cylinder under a pixel tall is drawn as its two caps: seen from above and from below it
  // still covers about the area of its disc.
  const int w = 400, h = 400;
  for (bool below : {false, true}) {
    scene::Camera cam = scene::Camera::top(Vec3(0, 0, 0), 2.0);
    if (below) cam.pitch = -cam.pitch;
    const double px_per_m = h / (2.0 * std::tan(0.5 * cam.fov_y)) / cam.distance;
    const double rpx = 12.0;
    scene::DrawList list;
    list.cylinders.push_back({Vec3(0, 0, 0), rpx / px_per_m, 0.001, {1, 1, 1, 1}});
    const Image img = render(list, cam, w, h);
    const double area = 3.14159265 * rpx * rpx;
    const int n = count_non_background(img, list.background);
    EXPECT_GT(n, 0.8 * area) << (below ? "below" : "above");
    EXPECT_LT(n, 1.2 * area + 2.0 * 3.14159265 * rpx) << (below ? "below" : "above");
  }
}

TEST_F(RenderTest, FrameOutputWritesPngFrames) {
  const fs::path dir = fs::temp_directory_path() / ("derg_render_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto cfg = two_agents();
  sim::Simulation s(cfg);
  ui::FrameOptions fo;
  fo.frames_dir = (dir / "frames").string();
  fo.width = 320;
  fo.height = 180;
  Error err;
  auto out = ui::FrameOutput::open(fo, cfg, err);
  ASSERT_TRUE(out) << err.message;
  for (int k = 0; k < 2; ++k) {
    s.step();
    ASSERT_EQ(out->write(s).message, "");
  }
  EXPECT_EQ(out->close().message, "");
  for (const char* name : {"frame_000000.png", "frame_000001.png"}) {
    const fs::path p = dir / "frames" / name;
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream f(p, std::ios::binary);
    char magic[8] = {};
    f.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  }
  EXPECT_EQ(out->frames_written(), 2);
  ASSERT_EQ(out->last_frame().size(), std::size_t(320) * 180 * 3);
  fs::remove_all(dir);
}

TEST_F(RenderTest, FrameOutputVideoThroughFfmpeg) {
  std::string ffmpeg;
  ASSERT_TRUE(ui::find_in_path("ffmpeg", ffmpeg)) << "ffmpeg must be installed for the video test";
  const fs::path dir = fs::temp_directory_path() / ("derg_video_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto cfg = two_agents();
  sim::Simulation s(cfg);
  ui::FrameOptions fo;
  fo.video_path = (dir / "run.mp4").string();
  fo.width = 160;
  fo.height = 96;
  fo.fps = 10;
  Error err;
  auto out = ui::FrameOutput::open(fo, cfg, err);
  ASSERT_TRUE(out) << err.message;
  for (int k = 0; k < 5; ++k) {
    s.step();
    ASSERT_EQ(out->write(s).message, "");
  }
  ASSERT_EQ(out->close().message, "");
  EXPECT_GT(fs::file_size(dir / "run.mp4"), 500u);
  fs::remove_all(dir);
}

TEST_F(RenderTest, FfmpegDyingIsAnErrorNotACrash) {
  const fs::path dir = fs::temp_directory_path() / ("derg_video_bad_" + std::to_string(::getpid()));
  auto cfg = two_agents();
  sim::Simulation s(cfg);
  ui::FrameOptions fo;
  fo.video_path = (dir / "bad.mp4").string();
  fo.width = 160;
  fo.height = 96;
  fo.codec = "no_such_encoder";  // ffmpeg exits at once: the pipe breaks
  Error err;
  auto out = ui::FrameOutput::open(fo, cfg, err);
  ASSERT_TRUE(out) << err.message;
  bool failed = false;
  for (int k = 0; k < 50 && !failed; ++k) failed = static_cast<bool>(err = out->write(s));
  if (!failed) failed = static_cast<bool>(err = out->close());
  EXPECT_TRUE(failed);
  EXPECT_NE(err.message.find("ffmpeg"), std::string::npos) << err.message;
  fs::remove_all(dir);
}

TEST_F(RenderTest, MissingFfmpegIsAClearError) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent", 1);
  ui::FrameOptions fo;
  fo.video_path = "/tmp/never.mp4";
  Error err;
  auto out = ui::FrameOutput::open(fo, two_agents(), err);
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(out);
  EXPECT_NE(err.message.find("ffmpeg"), std::string::npos) << err.message;
  EXPECT_NE(err.message.find("PATH"), std::string::npos) << err.message;
}

TEST_F(RenderTest, BadOptionsAreNamed) {
  ui::FrameOptions fo;
  fo.frames_dir = "/tmp/x";
  fo.width = 4;
  Error err;
  EXPECT_FALSE(ui::FrameOutput::open(fo, two_agents(), err));
  EXPECT_NE(err.message.find("frame size"), std::string::npos) << err.message;
  fo.width = 321;
  fo.frames_dir.clear();
  fo.video_path = "/tmp/x.mp4";
  EXPECT_FALSE(ui::FrameOutput::open(fo, two_agents(), err));
  EXPECT_NE(err.message.find("even"), std::string::npos) << err.message;
}

TEST(PngWriter, UnwritablePathIsNamed) {
  std::vector<unsigned char> rgb(4 * 4 * 3, 128);
  Error err;
  err = ui::write_png("/nonexistent/dir/x.png", 4, 4, rgb.data());
  EXPECT_FALSE(err.ok());
  EXPECT_NE(err.message.find("/nonexistent/dir/x.png"), std::string::npos) << err.message;
}
