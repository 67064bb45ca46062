// An abstract list of primitives to draw, built from a step record; no graphics library.
// ui/ has the OpenGL 3.3 renderer that draws it into any framebuffer (window or offscreen).
// Coordinates are world metres; colours are RGBA in [0, 1], written to the framebuffer as given
// (no sRGB conversion). A solid primitive with alpha < 1 is drawn translucent (after all opaque
// ones, back to front, without writing depth); `wire` draws outlines as lines instead.
#pragma once

#include "core/common/types.h"

#include <string>
#include <vector>

namespace derg::scene {

struct Color {
  float r = 1, g = 1, b = 1, a = 1;
};

struct Sphere {
  Vec3 c;
  double radius;
  Color color;
  bool wire = false;
};
struct Capsule {
  Vec3 a, b;
  double radius;
  Color color;
  bool wire = false;
};  // segment a-b, swept sphere
struct Ellipsoid {
  Vec3 c;
  Mat3 axes;
  Color color;
  bool wire = false;
};  // columns = semi-axes, m
struct Cylinder {
  Vec3 base;
  double radius, height;
  Color color;
};  // vertical
struct Box {
  Vec3 min, max;
  Color color;
  bool wire = true;
};
struct Line {
  Vec3 a, b;
  Color color;
  float width = 1.0f;
};  // width in pixels, [0.5, 16]
// Solid shaft and cone head; radius is the shaft radius, m (0: 5 % of the length).
struct Arrow {
  Vec3 from, to;
  Color color;
  double radius = 0.0;
};
// World-anchored text drawn in screen space at the projection of `at`; scale as Text2D.
struct Label {
  Vec3 at;
  std::string text;
  Color color;
  float scale = 2.0f;
};
// A drone: body at p with attitude q (w, x, y, z), arm length and rotor radius, m.
struct Drone {
  Vec3 p;
  Quat q;
  double arm;
  double rotor_radius;
  Color color;
  int id;
  // The airframe drawn (docs/theory.md §16): the four-rotor X with no legs (the Crazyflie), with
  // landing legs (the F450), or six rotors tilted by ±tilt about their arms (the hexrotor).
  int rotors = 4;
  double tilt = 0.0;  // rad
  bool legs = false;
};
// Screen-space 2-D overlay (HUD): rectangles and text in pixels from the top-left corner.
struct Rect2D {
  float x, y, w, h;
  Color color;
};
// Text in the built-in bitmap font: (x, y) is the top-left corner of the first glyph; `scale` is
// pixels per font unit (glyphs are 7 units tall, about 6 wide, lines 12 apart), [0.5, 8].
struct Text2D {
  float x, y;
  std::string text;
  Color color;
  float scale = 2.0f;
};

struct DrawList {
  std::vector<Sphere> spheres;
  std::vector<Capsule> capsules;
  std::vector<Ellipsoid> ellipsoids;
  std::vector<Cylinder> cylinders;
  std::vector<Box> boxes;
  std::vector<Line> lines;
  std::vector<Arrow> arrows;
  std::vector<Label> labels;
  std::vector<Drone> drones;
  std::vector<Rect2D> rects;
  std::vector<Text2D> texts;
  Color background{0.08f, 0.09f, 0.11f, 1.0f};
  void clear() { *this = DrawList{}; }
};

}  // namespace derg::scene
