// Orbit camera maths (see camera.h). Conventions as OpenGL: camera looks along −z in its own
// frame, clip space x, y, z in [−w, w].
#include "core/scene/camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace derg::scene {

namespace {

// Unit viewing direction for (yaw, pitch): pitch > 0 looks down onto the target.
Vec3 forward_of(double yaw, double pitch) {
  return {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch)};
}

// Screen-right direction: horizontal, well defined even when looking straight down.
Vec3 right_of(double yaw) { return {std::sin(yaw), -std::cos(yaw), 0.0}; }

}  // namespace

Vec3 Camera::eye() const { return target - distance * forward_of(yaw, pitch); }

Mat4 Camera::view() const {
  const Vec3 f = forward_of(yaw, pitch);
  const Vec3 s = right_of(yaw);
  const Vec3 u = s.cross(f);  // screen up
  const Vec3 e = eye();
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(e);
  m(1, 3) = -u.dot(e);
  m(2, 3) = f.dot(e);
  return m;
}

Mat4 Camera::proj(double aspect) const {
  const double t = 1.0 / std::tan(0.5 * fov_y);
  Mat4 m = Mat4::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = -(z_far + z_near) / (z_far - z_near);
  m(2, 3) = -2.0 * z_far * z_near / (z_far - z_near);
  m(3, 2) = -1.0;
  return m;
}

bool Camera::project(const Vec3& x, int w, int h, Vec2& px) const {
  const Eigen::Vector4d c = proj(double(w) / double(h)) * view() * x.homogeneous();
  if (c.w() <= 1e-12) return false;
  const double nx = c.x() / c.w(), ny = c.y() / c.w();
  px = Vec2((nx + 1.0) * 0.5 * w, (1.0 - ny) * 0.5 * h);
  return true;
}

void Camera::ray(double px, double py, int w, int h, Vec3& origin, Vec3& dir) const {
  const double aspect = double(w) / double(h);
  const double t = std::tan(0.5 * fov_y);
  // Pixel -> normalised device coordinates -> camera-frame direction.
  const double nx = 2.0 * px / w - 1.0, ny = 1.0 - 2.0 * py / h;
  const Vec3 f = forward_of(yaw, pitch), s = right_of(yaw), u = s.cross(f);
  origin = eye();
  dir = (f + nx * t * aspect * s + ny * t * u).normalized();
}

namespace {

// Distance at which a sphere of radius `extent`/2 around the centre fills the view.
double fit_distance(double extent, double fov_y) { return 0.5 * extent / std::tan(0.5 * fov_y) * 1.15 + 0.5 * extent; }

}  // namespace

Camera Camera::top(const Vec3& centre, double extent) {
  Camera c;
  c.target = centre;
  c.yaw = 0.5 * std::numbers::pi;  // screen right = +x, screen up = +y
  c.pitch = 0.5 * std::numbers::pi - 1e-6;
  c.distance = fit_distance(extent, c.fov_y);
  return c;
}

Camera Camera::front(const Vec3& centre, double extent) {
  Camera c;
  c.target = centre;
  c.yaw = 0.5 * std::numbers::pi;  // looking along +y, screen right = +x
  c.pitch = 0.0;
  c.distance = fit_distance(extent, c.fov_y);
  return c;
}

Camera Camera::side(const Vec3& centre, double extent) {
  Camera c;
  c.target = centre;
  c.yaw = std::numbers::pi;  // looking along −x, screen right = +y
  c.pitch = 0.0;
  c.distance = fit_distance(extent, c.fov_y);
  return c;
}

Camera Camera::framing(const Vec3& lo, const Vec3& hi, double aspect, double yaw, double pitch, double margin) {
  Camera c;
  c.yaw = yaw;
  c.pitch = pitch;
  c.target = 0.5 * (lo + hi);
  const std::array<Vec3, 8> corners{Vec3(lo.x(), lo.y(), lo.z()), Vec3(hi.x(), lo.y(), lo.z()),
                                    Vec3(lo.x(), hi.y(), lo.z()), Vec3(hi.x(), hi.y(), lo.z()),
                                    Vec3(lo.x(), lo.y(), hi.z()), Vec3(hi.x(), lo.y(), hi.z()),
                                    Vec3(lo.x(), hi.y(), hi.z()), Vec3(hi.x(), hi.y(), hi.z())};
  // Largest extent in normalised device coordinates of the corners at distance d.
  const int w = 1000, h = std::max(1, int(std::lround(1000.0 / aspect)));
  auto spread = [&](double d) {
    c.distance = d;
    double worst = 0.0;
    for (const Vec3& x : corners) {
      Vec2 px;
      if (!c.project(x, w, h, px)) return 1e9;
      worst = std::max({worst, std::abs(2.0 * px.x() / w - 1.0), std::abs(2.0 * px.y() / h - 1.0)});
    }
    return worst;
  };
  // Bisection on the distance: spread decreases monotonically with distance.
  const double diag = (hi - lo).norm();
  double a = 0.5 * diag + c.z_near, b = 50.0 * diag + 1.0;
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (a + b);
    (spread(m) > 1.0 - margin ? a : b) = m;
  }
  c.distance = b;
  return c;
}

}  // namespace derg::scene
