// Orbit camera: projection, rays, canonical views and room framing.
#include "core/scene/camera.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

using namespace derg;
using scene::Camera;
using scene::Vec2;

TEST(Camera, TargetProjectsToImageCentre) {
  Camera c;
  c.target = Vec3(0.3, -0.2, 1.1);
  Vec2 px;
  ASSERT_TRUE(c.project(c.target, 640, 480, px));
  EXPECT_NEAR(px.x(), 320.0, 1e-9);
  EXPECT_NEAR(px.y(), 240.0, 1e-9);
  EXPECT_NEAR((c.eye() - c.target).norm(), c.distance, 1e-12);
}

TEST(Camera, RayThroughProjectedPixelHitsThePoint) {
  Camera c;
  c.yaw = 0.7;
  c.pitch = 0.4;
  c.distance = 5.0;
  const std::array<Vec3, 3> pts{Vec3(1.0, 0.5, 0.3), Vec3(-1.2, 1.7, 2.0), Vec3(0.0, -1.0, 0.0)};
  for (const Vec3& x : pts) {
    Vec2 px;
    ASSERT_TRUE(c.project(x, 800, 600, px));
    Vec3 o, d;
    c.ray(px.x(), px.y(), 800, 600, o, d);
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    // Distance from x to the ray line.
    const Vec3 ox = x - o;
    EXPECT_LT((ox - ox.dot(d) * d).norm(), 1e-9);
    EXPECT_GT(ox.dot(d), 0.0);
  }
}

TEST(Camera, PointBehindIsNotProjected) {
  Camera c;
  const Vec3 behind = c.eye() + (c.eye() - c.target);
  Vec2 px;
  EXPECT_FALSE(c.project(behind, 100, 100, px));
}

TEST(Camera, TopViewHasXRightAndYUp) {
  const Camera c = Camera::top(Vec3(0, 0, 0), 4.0);
  Vec2 o, x, y;
  ASSERT_TRUE(c.project(Vec3(0, 0, 0), 400, 400, o));
  ASSERT_TRUE(c.project(Vec3(1, 0, 0), 400, 400, x));
  ASSERT_TRUE(c.project(Vec3(0, 1, 0), 400, 400, y));
  EXPECT_GT(x.x() - o.x(), 10.0);
  EXPECT_NEAR(x.y(), o.y(), 1e-3);
  EXPECT_LT(y.y() - o.y(), -10.0);  // image y grows downwards
  EXPECT_NEAR(y.x(), o.x(), 1e-3);
}

TEST(Camera, FrontAndSideViews) {
  const Camera f = Camera::front(Vec3(0, 0, 1), 4.0);
  const Camera s = Camera::side(Vec3(0, 0, 1), 4.0);
  Vec2 a, b;
  ASSERT_TRUE(f.project(Vec3(0, 0, 1), 400, 400, a));
  ASSERT_TRUE(f.project(Vec3(1, 0, 1), 400, 400, b));
  EXPECT_GT(b.x(), a.x() + 10.0);  // +x to the right in the front view
  ASSERT_TRUE(s.project(Vec3(0, 1, 1), 400, 400, b));
  EXPECT_GT(b.x(), a.x() + 10.0);  // +y to the right in the side view
  ASSERT_TRUE(f.project(Vec3(0, 0, 2), 400, 400, b));
  EXPECT_LT(b.y(), a.y() - 10.0);  // +z up
}

TEST(Camera, FramingKeepsEveryCornerInside) {
  const Vec3 lo(-2, -2, 0), hi(2, 2, 2.5);
  for (double aspect : {16.0 / 9.0, 1.0, 0.75}) {
    const Camera c = Camera::framing(lo, hi, aspect);
    const int w = 1000, h = int(1000 / aspect);
    double max_ndc = 0;
    for (int k = 0; k < 8; ++k) {
      const Vec3 x((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
      Vec2 px;
      ASSERT_TRUE(c.project(x, w, h, px));
      EXPECT_GT(px.x(), 0.0);
      EXPECT_LT(px.x(), w);
      EXPECT_GT(px.y(), 0.0);
      EXPECT_LT(px.y(), h);
      max_ndc = std::max({max_ndc, std::abs(2 * px.x() / w - 1), std::abs(2 * px.y() / h - 1)});
    }
    // As close as possible: some corner is near the margin.
    EXPECT_GT(max_ndc, 0.85) << "aspect " << aspect;
  }
}
