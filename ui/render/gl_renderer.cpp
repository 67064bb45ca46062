// OpenGL 3.3 core renderer of scene::DrawList (see gl_renderer.h).
//
// [SECTION] index
//   shaders          mesh (instanced, lit), line (geometry-shader quads), overlay (2-D)
//   meshes           unit sphere, capsule, cylinder, box, cone with outward winding
//   frame assembly   draw list -> instance arrays, line vertices, overlay triangles
//   render           passes: opaque, lines, translucent (sorted), overlay
#include "ui/render/gl_renderer.h"

#include "ui/render/gl_common.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

namespace derg::ui {

namespace {

using scene::Color;
using Vec3f = Eigen::Vector3f;
using Mat4f = Eigen::Matrix4f;

// [SECTION] shaders

constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in float a_end;     // 1 for vertices of a capsule's far end
layout(location = 3) in vec4 i_m0;
layout(location = 4) in vec4 i_m1;
layout(location = 5) in vec4 i_m2;
layout(location = 6) in vec4 i_m3;
layout(location = 7) in vec4 i_color;
layout(location = 8) in float i_stretch; // capsule: length / radius
layout(location = 9) in vec3 i_n0;       // normal matrix (inverse transpose of M's 3x3), columns
layout(location = 10) in vec3 i_n1;
layout(location = 11) in vec3 i_n2;
uniform mat4 u_vp;
out vec3 v_nrm;
out vec3 v_wpos;
out vec4 v_color;
void main() {
  mat4 M = mat4(i_m0, i_m1, i_m2, i_m3);
  vec4 w = M * vec4(a_pos + vec3(0.0, 0.0, a_end * i_stretch), 1.0);
  v_wpos = w.xyz;
  v_nrm = mat3(i_n0, i_n1, i_n2) * a_nrm;
  v_color = i_color;
  gl_Position = u_vp * w;
}
)";

constexpr const char* kMeshFs = R"(#version 330 core
in vec3 v_nrm;
in vec3 v_wpos;
in vec4 v_color;
uniform vec3 u_eye;
uniform vec3 u_light;     // unit direction towards the key light
uniform float u_rim;      // translucent pass: alpha grows towards silhouettes
uniform float u_spec;     // specular strength
out vec4 o_color;
void main() {
  vec3 n = normalize(v_nrm);
  vec3 V = normalize(u_eye - v_wpos);
  if (!gl_FrontFacing) n = -n;
  float key = max(dot(n, u_light), 0.0);
  float fill = 0.5 + 0.5 * n.z;                  // sky/ground hemisphere light
  float head = max(dot(n, V), 0.0);              // headlight keeps faces towards the eye lit
  vec3 h = normalize(u_light + V);
  float s1 = max(dot(n, h), 0.0), s2 = s1 * s1, s4 = s2 * s2, s8 = s4 * s4, s32 = s8 * s8 * s8 * s8;
  float spec = s32 * s8;                         // (n.h)^40 by squaring (pow is slow in software GL)
  vec3 c = v_color.rgb * (0.22 + 0.50 * key + 0.18 * fill + 0.22 * head) + vec3(u_spec * spec);
  float a = v_color.a;
  if (u_rim > 0.0) a = clamp(a * (1.0 + u_rim * (1.0 - head) * (1.0 - head)), 0.0, 1.0);
  o_color = vec4(c, a);
}
)";

// One instance per segment, drawn as a 4-vertex strip expanded in screen space to `width`
// pixels (core profiles do not guarantee wide GL lines; no geometry shader, which is slow on
// software rasterisers). The segment is clipped to the near plane first.
constexpr const char* kLineVs = R"(#version 330 core
layout(location = 0) in vec3 i_a;
layout(location = 1) in vec4 i_ca;
layout(location = 2) in vec3 i_b;
layout(location = 3) in vec4 i_cb;
layout(location = 4) in float i_width;
uniform mat4 u_vp;
uniform vec2 u_viewport;
out vec4 f_color;
out float f_edge;       // signed distance across the line, pixels
flat out float f_half;  // half width, pixels
void main() {
  int corner = gl_VertexID;               // 0, 1 at a; 2, 3 at b
  vec4 p0 = u_vp * vec4(i_a, 1.0), p1 = u_vp * vec4(i_b, 1.0);
  const float eps = 1e-4;
  if (p0.w < eps && p1.w < eps) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); f_color = vec4(0.0); f_edge = 0.0; f_half = 0.0; return; }
  if (p0.w < eps) p0 = mix(p0, p1, (eps - p0.w) / (p1.w - p0.w));
  if (p1.w < eps) p1 = mix(p1, p0, (eps - p1.w) / (p0.w - p1.w));
  vec2 s0 = p0.xy / p0.w * u_viewport, s1 = p1.xy / p1.w * u_viewport;
  vec2 d = s1 - s0;
  float len = length(d);
  d = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  float hw = 0.5 * i_width + 0.5;          // half width in pixels plus the half-pixel feather
  vec2 n = vec2(-d.y, d.x) * 2.0 * hw / u_viewport;
  vec4 p = corner < 2 ? p0 : p1;
  float side = (corner == 0 || corner == 2) ? 1.0 : -1.0;
  gl_Position = vec4(p.xy + side * n * p.w, p.zw);
  f_color = corner < 2 ? i_ca : i_cb;
  f_edge = side * hw;
  f_half = 0.5 * i_width;
}
)";

// Coverage of the pixel by the line from the distance to its axis (antialiasing without MSAA).
constexpr const char* kSegFs = R"(#version 330 core
in vec4 f_color;
in float f_edge;
flat in float f_half;
out vec4 o_color;
void main() {
  float cover = clamp(f_half + 0.5 - abs(f_edge), 0.0, 1.0);
  if (cover <= 0.0) discard;
  o_color = vec4(f_color.rgb, f_color.a * cover);
}
)";

constexpr const char* kLineFs = R"(#version 330 core
in vec4 f_color;
out vec4 o_color;
void main() { o_color = f_color; }
)";

constexpr const char* kOverlayVs = R"(#version 330 core
layout(location = 0) in vec2 a_pos;    // pixels from the top-left corner
layout(location = 1) in vec4 a_color;
uniform vec2 u_viewport;
out vec4 f_color;
void main() {
  f_color = a_color;
  gl_Position = vec4(a_pos.x / u_viewport.x * 2.0 - 1.0, 1.0 - a_pos.y / u_viewport.y * 2.0, 0.0, 1.0);
}
)";

GLuint compile(GLenum type, const char* src, std::string& error) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    error = std::string("GL shader compilation failed: ") + log;
    glDeleteShader(s);
    return 0;
  }
  return s;
}

GLuint link(std::initializer_list<std::pair<GLenum, const char*>> stages, std::string& error) {
  GLuint p = glCreateProgram();
  std::vector<GLuint> shaders;
  for (const auto& [type, src] : stages) {
    GLuint s = compile(type, src, error);
    if (!s) {
      for (GLuint x : shaders) glDeleteShader(x);
      glDeleteProgram(p);
      return 0;
    }
    glAttachShader(p, s);
    shaders.push_back(s);
  }
  glLinkProgram(p);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    error = std::string("GL program link failed: ") + log;
    glDeleteProgram(p);
    return 0;
  }
  return p;
}

// [SECTION] meshes

struct MeshVertex {
  float p[3];  // position, unit mesh
  float n[3];  // outward normal
  float end;   // capsule far-end flag
};

struct MeshData {
  std::vector<MeshVertex> v;
  std::vector<unsigned> idx;
  unsigned add(const Vec3f& p, const Vec3f& n, float end = 0.0f) {
    v.push_back({{p.x(), p.y(), p.z()}, {n.x(), n.y(), n.z()}, end});
    return unsigned(v.size() - 1);
  }
  // Adds a triangle wound counter-clockwise seen from the side its vertex normals point to.
  void tri(unsigned a, unsigned b, unsigned c) {
    auto P = [&](unsigned i) { return Vec3f(v[i].p[0], v[i].p[1], v[i].p[2] + v[i].end * 2.0f); };
    auto N = [&](unsigned i) { return Vec3f(v[i].n[0], v[i].n[1], v[i].n[2]); };
    const Vec3f face = (P(b) - P(a)).cross(P(c) - P(a));
    if (face.squaredNorm() < 1e-14f) return;  // degenerate (pole)
    if (face.dot(N(a) + N(b) + N(c)) < 0) std::swap(b, c);
    idx.insert(idx.end(), {a, b, c});
  }
  void quad(unsigned a, unsigned b, unsigned c, unsigned d) {
    tri(a, b, c);
    tri(a, c, d);
  }
};

constexpr float kTau = 2.0f * std::numbers::pi_v<float>;

// Latitude band from polar angle th0 to th1 (0 = +z pole) of a unit sphere; `end` flags a capsule end.
void sphere_band(MeshData& m, int slices, int stacks, float th0, float th1, float end) {
  std::vector<unsigned> prev, cur;
  for (int i = 0; i <= stacks; ++i) {
    const float th = th0 + (th1 - th0) * float(i) / float(stacks);
    cur.clear();
    for (int j = 0; j <= slices; ++j) {
      const float ph = kTau * float(j) / float(slices);
      const Vec3f n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      cur.push_back(m.add(n, n, end));
    }
    if (i > 0)
      for (int j = 0; j < slices; ++j) m.quad(prev[j], prev[j + 1], cur[j + 1], cur[j]);
    std::swap(prev, cur);
  }
}

MeshData make_sphere(int slices, int stacks) {
  MeshData m;
  sphere_band(m, slices, stacks, 0.0f, std::numbers::pi_v<float>, 0.0f);
  return m;
}

// Unit-radius capsule along +z from 0 to `stretch` (set per instance through a_end).
MeshData make_capsule(int slices, int cap_stacks) {
  MeshData m;
  sphere_band(m, slices, cap_stacks, 0.0f, 0.5f * std::numbers::pi_v<float>, 1.0f);  // top cap
  sphere_band(m, slices, cap_stacks, 0.5f * std::numbers::pi_v<float>, std::numbers::pi_v<float>, 0.0f);
  for (int j = 0; j < slices; ++j) {
    const float a0 = kTau * j / slices, a1 = kTau * (j + 1) / slices;
    const Vec3f n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
    m.quad(m.add(n0, n0, 0), m.add(n1, n1, 0), m.add(n1, n1, 1), m.add(n0, n0, 1));
  }
  return m;
}

// Unit cylinder: radius 1, z from 0 to 1, closed by flat caps.
MeshData make_cylinder(int slices) {
  MeshData m;
  const Vec3f up(0, 0, 1), down(0, 0, -1);
  const unsigned ct = m.add(Vec3f(0, 0, 1), up), cb = m.add(Vec3f(0, 0, 0), down);
  for (int j = 0; j < slices; ++j) {
    const float a0 = kTau * j / slices, a1 = kTau * (j + 1) / slices;
    const Vec3f n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
    m.quad(m.add(n0, n0), m.add(n1, n1), m.add(n1 + up, n1), m.add(n0 + up, n0));
    m.tri(ct, m.add(n0 + up, up), m.add(n1 + up, up));
    m.tri(cb, m.add(n0, down), m.add(n1, down));
  }
  return m;
}

// The unit cylinder's two caps only (rim vertices shared), for cylinders under a pixel tall
// (rotor discs, floor shadows): their side band would cover no pixel.
MeshData make_flat_disc(int slices) {
  MeshData m;
  for (int side = 0; side < 2; ++side) {
    const Vec3f n(0, 0, side ? 1.0f : -1.0f);
    const float z = float(side);
    const unsigned c = m.add(Vec3f(0, 0, z), n);
    std::vector<unsigned> rim;
    for (int j = 0; j < slices; ++j) {
      const float a = kTau * j / slices;
      rim.push_back(m.add(Vec3f(std::cos(a), std::sin(a), z), n));
    }
    for (int j = 0; j < slices; ++j) m.tri(c, rim[j], rim[(j + 1) % slices]);
  }
  return m;
}

// Cone: base radius 1 at z = 0, apex at z = 1.
MeshData make_cone(int slices) {
  MeshData m;
  const unsigned cb = m.add(Vec3f(0, 0, 0), Vec3f(0, 0, -1));
  const float k = 1.0f / std::sqrt(2.0f);
  for (int j = 0; j < slices; ++j) {
    const float a0 = kTau * j / slices, a1 = kTau * (j + 1) / slices, am = 0.5f * (a0 + a1);
    const Vec3f r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Vec3f n0 = (r0 + Vec3f(0, 0, 1)) * k, n1 = (r1 + Vec3f(0, 0, 1)) * k;
    const Vec3f nm = (Vec3f(std::cos(am), std::sin(am), 0) + Vec3f(0, 0, 1)) * k;
    m.tri(m.add(r0, n0), m.add(r1, n1), m.add(Vec3f(0, 0, 1), nm));
    m.tri(cb, m.add(r0, Vec3f(0, 0, -1)), m.add(r1, Vec3f(0, 0, -1)));
  }
  return m;
}

// Unit cube [0, 1]^3 with flat faces.
MeshData make_box() {
  MeshData m;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Vec3f n = Vec3f::Zero();
      n[axis] = side ? 1.0f : -1.0f;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      unsigned q[4];
      for (int k = 0; k < 4; ++k) {
        Vec3f p = Vec3f::Zero();
        p[axis] = float(side);
        p[u] = float(k == 1 || k == 2);
        p[w] = float(k >= 2);
        q[k] = m.add(p, n);
      }
      m.quad(q[0], q[1], q[2], q[3]);
    }
  return m;
}

// Level of detail: each round mesh has coarser variants for instances a few pixels wide (drone
// parts, markers, navigation-field arrows), chosen per instance by its size on screen (lod()).
// Software rasterisers pay per vertex and per triangle, so this keeps large swarms cheap.
enum MeshId : int {
  kSphere = 0,    // 32 x 20
  kSmallSphere,   // 14 x 9
  kTinySphere,    // 8 x 5
  kCapsule,       // 32 slices, 8 stacks per end
  kCapsuleLow,    // 14 slices, 4 stacks per end
  kCylinder,      // 24 slices
  kCylinderLow,   // 8 slices
  kCylinderTiny,  // 4 slices
  kCone,          // 24 slices
  kConeLow,       // 6 slices
  kBox,
  kDisc,         // 16 slices (rotors)
  kDiscLow,      // 8 slices
  kFlatDisc,     // caps only, 16 slices (under a pixel tall)
  kFlatDiscLow,  // caps only, 8 slices
  kMeshCount
};

bool is_cylinder(int mesh) {
  return mesh == kCylinder || mesh == kCylinderLow || mesh == kCylinderTiny || mesh == kDisc || mesh == kDiscLow ||
         mesh == kFlatDisc || mesh == kFlatDiscLow;
}
bool is_cone(int mesh) { return mesh == kCone || mesh == kConeLow; }

struct Instance {
  float m[16];     // model matrix, column-major
  float color[4];  // RGBA
  float stretch;   // capsule length / radius
  float n[9];      // normal matrix, column-major
};

struct LineSegment {
  float a[3];
  float ca[4];
  float b[3];
  float cb[4];
  float width;
};

struct OverlayVertex {
  float p[2];
  float color[4];
};

struct Translucent {
  int mesh;
  int pass;     // 0: flat decals (floor shadows) drawn first, 1: volumes
  float depth;  // squared distance of the centre to the eye
  Instance inst;
};

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
};

Instance make_instance(const Mat4f& M, const Color& c, float stretch = 0.0f) {
  Instance in;
  std::memcpy(in.m, M.data(), sizeof in.m);
  in.color[0] = c.r;
  in.color[1] = c.g;
  in.color[2] = c.b;
  in.color[3] = c.a;
  in.stretch = stretch;
  // Inverse transpose of the linear part (flat primitives have a zero scale: use the cofactor
  // matrix, which is the inverse transpose up to a positive factor and never singular for them).
  const Eigen::Matrix3f L = M.block<3, 3>(0, 0);
  Eigen::Matrix3f C;
  C.col(0) = L.col(1).cross(L.col(2));
  C.col(1) = L.col(2).cross(L.col(0));
  C.col(2) = L.col(0).cross(L.col(1));
  if (L.determinant() < 0) C = -C;
  std::memcpy(in.n, C.data(), sizeof in.n);
  return in;
}

// Rotation taking +z to the unit vector d.
Eigen::Matrix3f frame_z(const Vec3f& d) {
  const Vec3f a = std::abs(d.z()) < 0.9f ? Vec3f(0, 0, 1) : Vec3f(1, 0, 0);
  const Vec3f x = a.cross(d).normalized();
  const Vec3f y = d.cross(x);
  Eigen::Matrix3f R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = d;
  return R;
}

Mat4f affine(const Eigen::Matrix3f& L, const Vec3f& t) {
  Mat4f M = Mat4f::Identity();
  M.block<3, 3>(0, 0) = L;
  M.block<3, 1>(0, 3) = t;
  return M;
}

Vec3f f3(const Vec3& v) { return v.cast<float>(); }

}  // namespace

// [SECTION] frame assembly and render

struct GlRenderer::Impl {
  GLuint mesh_prog = 0, line_prog = 0, overlay_prog = 0;
  GLint u_mesh_vp = -1, u_mesh_eye = -1, u_mesh_light = -1, u_mesh_rim = -1, u_mesh_spec = -1;
  GLint u_line_vp = -1, u_line_viewport = -1, u_overlay_viewport = -1;
  std::array<GpuMesh, kMeshCount> meshes;
  GLuint inst_buf = 0;
  GLuint line_vao = 0, line_buf = 0;
  GLuint overlay_vao = 0, overlay_buf = 0;
  bool ready = false;
  RenderStats stats;

  // Per-frame scratch, kept to avoid reallocation.
  std::array<std::vector<Instance>, kMeshCount> opaque;
  std::vector<Translucent> translucent;
  std::vector<Instance> sorted;
  std::vector<LineSegment> lines;
  std::vector<OverlayVertex> overlay;
  std::vector<char> glyph_buf;
  Vec3f eye;
  float px_per_m = 800.0f;  // pixels per metre at 1 m from the eye (this frame's projection)

  ~Impl() {
    if (!ready) return;
    for (auto& m : meshes) {
      glDeleteVertexArrays(1, &m.vao);
      glDeleteBuffers(1, &m.vbo);
      glDeleteBuffers(1, &m.ibo);
    }
    glDeleteBuffers(1, &inst_buf);
    glDeleteVertexArrays(1, &line_vao);
    glDeleteBuffers(1, &line_buf);
    glDeleteVertexArrays(1, &overlay_vao);
    glDeleteBuffers(1, &overlay_buf);
    glDeleteProgram(mesh_prog);
    glDeleteProgram(line_prog);
    glDeleteProgram(overlay_prog);
  }

  void upload_mesh(MeshId id, const MeshData& d) {
    GpuMesh& m = meshes[id];
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(d.v.size() * sizeof(MeshVertex)), d.v.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &m.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(d.idx.size() * sizeof(unsigned)), d.idx.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(MeshVertex),
                          reinterpret_cast<void*>(offsetof(MeshVertex, p)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(MeshVertex),
                          reinterpret_cast<void*>(offsetof(MeshVertex, n)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, sizeof(MeshVertex),
                          reinterpret_cast<void*>(offsetof(MeshVertex, end)));
    for (int k = 3; k <= 11; ++k) {
      glEnableVertexAttribArray(k);
      glVertexAttribDivisor(k, 1);
    }
    m.count = GLsizei(d.idx.size());
    glBindVertexArray(0);
  }

  bool init(std::string& error) {
    const char* ver = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    if (!ver) {
      error = "GL renderer: no current OpenGL context";
      return false;
    }
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 33) {
      error = std::string("GL renderer: OpenGL 3.3 core is required, the context has ") + ver;
      return false;
    }
    mesh_prog = link({{GL_VERTEX_SHADER, kMeshVs}, {GL_FRAGMENT_SHADER, kMeshFs}}, error);
    if (!mesh_prog) return false;
    line_prog = link({{GL_VERTEX_SHADER, kLineVs}, {GL_FRAGMENT_SHADER, kSegFs}}, error);
    if (!line_prog) return false;
    overlay_prog = link({{GL_VERTEX_SHADER, kOverlayVs}, {GL_FRAGMENT_SHADER, kLineFs}}, error);
    if (!overlay_prog) return false;
    u_mesh_vp = glGetUniformLocation(mesh_prog, "u_vp");
    u_mesh_eye = glGetUniformLocation(mesh_prog, "u_eye");
    u_mesh_light = glGetUniformLocation(mesh_prog, "u_light");
    u_mesh_rim = glGetUniformLocation(mesh_prog, "u_rim");
    u_mesh_spec = glGetUniformLocation(mesh_prog, "u_spec");
    u_line_vp = glGetUniformLocation(line_prog, "u_vp");
    u_line_viewport = glGetUniformLocation(line_prog, "u_viewport");
    u_overlay_viewport = glGetUniformLocation(overlay_prog, "u_viewport");

    glGenBuffers(1, &inst_buf);
    upload_mesh(kSphere, make_sphere(32, 20));
    upload_mesh(kSmallSphere, make_sphere(14, 9));
    upload_mesh(kTinySphere, make_sphere(8, 5));
    upload_mesh(kCapsule, make_capsule(32, 8));
    upload_mesh(kCapsuleLow, make_capsule(14, 4));
    upload_mesh(kCylinder, make_cylinder(24));
    upload_mesh(kCylinderLow, make_cylinder(8));
    upload_mesh(kCylinderTiny, make_cylinder(4));
    upload_mesh(kCone, make_cone(24));
    upload_mesh(kConeLow, make_cone(6));
    upload_mesh(kBox, make_box());
    upload_mesh(kDisc, make_cylinder(16));
    upload_mesh(kDiscLow, make_cylinder(8));
    upload_mesh(kFlatDisc, make_flat_disc(16));
    upload_mesh(kFlatDiscLow, make_flat_disc(8));

    glGenVertexArrays(1, &line_vao);
    glBindVertexArray(line_vao);
    glGenBuffers(1, &line_buf);
    glBindBuffer(GL_ARRAY_BUFFER, line_buf);
    const struct {
      GLuint loc;
      GLint n;
      size_t off;
    } line_attrs[] = {{0, 3, offsetof(LineSegment, a)},
                      {1, 4, offsetof(LineSegment, ca)},
                      {2, 3, offsetof(LineSegment, b)},
                      {3, 4, offsetof(LineSegment, cb)},
                      {4, 1, offsetof(LineSegment, width)}};
    for (const auto& at : line_attrs) {
      glEnableVertexAttribArray(at.loc);
      glVertexAttribPointer(at.loc, at.n, GL_FLOAT, GL_FALSE, sizeof(LineSegment), reinterpret_cast<void*>(at.off));
      glVertexAttribDivisor(at.loc, 1);
    }

    glGenVertexArrays(1, &overlay_vao);
    glBindVertexArray(overlay_vao);
    glGenBuffers(1, &overlay_buf);
    glBindBuffer(GL_ARRAY_BUFFER, overlay_buf);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(OverlayVertex),
                          reinterpret_cast<void*>(offsetof(OverlayVertex, p)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(OverlayVertex),
                          reinterpret_cast<void*>(offsetof(OverlayVertex, color)));
    glBindVertexArray(0);

    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
      error = "GL renderer: GL error 0x" + std::to_string(e) + " while creating buffers";
      return false;
    }
    ready = true;
    return true;
  }

  // The mesh variant for an instance of `mesh` with model matrix M: by the radius of its round
  // cross-section in pixels at its distance from the eye (about 3 px per edge at most).
  int lod(int mesh, const Mat4f& M, float stretch) const {
    const bool sphere = mesh == kSphere || mesh == kSmallSphere;
    if (!sphere && mesh != kCylinder && mesh != kCone && mesh != kDisc && mesh != kCapsule) return mesh;
    const float r = sphere
                        ? std::max({M.block<3, 1>(0, 0).norm(), M.block<3, 1>(0, 1).norm(), M.block<3, 1>(0, 2).norm()})
                        : std::max(M.block<3, 1>(0, 0).norm(), M.block<3, 1>(0, 1).norm());
    Vec3f centre = M.block<3, 1>(0, 3);
    if (!sphere) centre += 0.5f * (mesh == kCapsule ? stretch : 1.0f) * M.block<3, 1>(0, 2);
    const float dist = std::max((centre - eye).norm() - r, 0.05f);
    const float px = r * px_per_m / dist;  // radius on screen, pixels
    // Cylinders under a pixel tall: caps only, as many slices as the round mesh would have.
    if ((mesh == kCylinder || mesh == kDisc) && M.block<3, 1>(0, 2).norm() * px_per_m / dist < 1.0f)
      return px >= 4.0f ? kFlatDisc : kFlatDiscLow;
    switch (mesh) {
      case kSphere:
        return px >= 24.0f ? kSphere : px >= 6.0f ? kSmallSphere : kTinySphere;
      case kSmallSphere:
        return px >= 6.0f ? kSmallSphere : kTinySphere;
      // kDisc is the same unit cylinder with 16 slices.
      case kCylinder:
        return px >= 24.0f ? kCylinder : px >= 8.0f ? kDisc : px >= 2.5f ? kCylinderLow : kCylinderTiny;
      case kCone:
        return px >= 10.0f ? kCone : kConeLow;
      case kDisc:
        return px >= 4.0f ? kDisc : kDiscLow;
      case kCapsule:
        return px >= 16.0f ? kCapsule : kCapsuleLow;
      default:
        return mesh;
    }
  }

  // Adds a solid to the opaque batch or, if translucent, to the sorted list.
  void solid(int mesh, const Mat4f& M, const Color& c, float stretch = 0.0f) {
    if (c.a <= 0.0f) return;
    mesh = lod(mesh, M, stretch);
    Instance in = make_instance(M, c, stretch);
    if (c.a >= 0.999f) {
      opaque[mesh].push_back(in);
    } else {
      // Centre of the unit mesh mapped to world, for the back-to-front sort.
      Vec3f centre = M.block<3, 1>(0, 3);
      if (mesh == kCapsule || mesh == kCapsuleLow) centre += 0.5f * stretch * M.block<3, 1>(0, 2);
      if (is_cylinder(mesh) || is_cone(mesh)) centre += 0.5f * M.block<3, 1>(0, 2);
      if (mesh == kBox) centre += 0.5f * (M.block<3, 1>(0, 0) + M.block<3, 1>(0, 1) + M.block<3, 1>(0, 2));
      const bool flat = M.block<3, 1>(0, 2).norm() < 0.01f && is_cylinder(mesh);
      translucent.push_back({mesh, flat ? 0 : 1, (centre - eye).squaredNorm(), in});
    }
  }

  void line(const Vec3f& a, const Vec3f& b, const Color& c, float width) {
    const float w = std::clamp(width, 0.5f, 16.0f);
    lines.push_back({{a.x(), a.y(), a.z()}, {c.r, c.g, c.b, c.a}, {b.x(), b.y(), b.z()}, {c.r, c.g, c.b, c.a}, w});
  }

  // Closed polyline approximating the ellipse c + cos(t) u + sin(t) v.
  void ellipse(const Vec3f& c, const Vec3f& u, const Vec3f& v, const Color& col, float width, int n = 48) {
    Vec3f prev = c + u;
    for (int i = 1; i <= n; ++i) {
      const float t = kTau * float(i) / float(n);
      const Vec3f p = c + std::cos(t) * u + std::sin(t) * v;
      line(prev, p, col, width);
      prev = p;
    }
  }

  void wire_ellipsoid(const Vec3f& c, const Eigen::Matrix3f& A, const Color& col) {
    // Segments by size on screen: about one per 3 px of circumference, at least 12 so that small
    // markers stay round.
    const float r = A.colwise().norm().maxCoeff();
    const float px = r * px_per_m / std::max((c - eye).norm() - r, 0.05f);
    const int n = std::clamp(int(kTau * px / 3.0f), 12, 64);
    ellipse(c, A.col(0), A.col(1), col, 1.5f, n);
    ellipse(c, A.col(1), A.col(2), col, 1.5f, n);
    ellipse(c, A.col(2), A.col(0), col, 1.5f, n);
  }

  void wire_box(const Vec3f& lo, const Vec3f& hi, const Color& col, float width) {
    for (int axis = 0; axis < 3; ++axis)
      for (int k = 0; k < 4; ++k) {
        Vec3f a = lo, b = lo;
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        a[u] = b[u] = (k & 1) ? hi[u] : lo[u];
        a[w] = b[w] = (k & 2) ? hi[w] : lo[w];
        b[axis] = hi[axis];
        line(a, b, col, width);
      }
  }

  void drone(const scene::Drone& d) {
    const Eigen::Matrix3f R = d.q.normalized().toRotationMatrix().cast<float>();
    const Vec3f p = f3(d.p);
    const float a = float(d.arm), rr = float(d.rotor_radius);
    const Mat4f T = affine(R, p);
    // Motors are about a pixel wide when the arm is shorter than ~6 px on screen: left out then.
    const bool motors = a * px_per_m / std::max((p - eye).norm(), 0.05f) >= 6.0f;
    // Body: flattened ellipsoid in the agent's colour.
    solid(kSmallSphere, T * affine(Eigen::Vector3f(0.62f * a, 0.48f * a, 0.24f * a).asDiagonal(), Vec3f::Zero()),
          d.color);
    const Color arm_c{0.35f * d.color.r + 0.1f, 0.35f * d.color.g + 0.1f, 0.35f * d.color.b + 0.1f, d.color.a};
    // Arms through the centre: two along the X diagonals (quadrotors), three at 60° (the
    // hexrotor), a darker shade of the agent's colour.
    const bool hex = d.rotors == 6;
    for (int k = 0; k < (hex ? 3 : 2); ++k) {
      const float ang = std::numbers::pi_v<float> * (hex ? k / 3.0f : 0.25f + 0.5f * k);
      Eigen::Matrix3f L = Eigen::AngleAxisf(ang, Vec3f::UnitZ()).toRotationMatrix() *
                          Eigen::Vector3f(2.0f * a, 0.14f * a, 0.10f * a).asDiagonal();
      solid(kBox, T * affine(L, Eigen::AngleAxisf(ang, Vec3f::UnitZ()) * Vec3f(-a, -0.07f * a, -0.05f * a)), arm_c);
    }
    // Landing legs (the F450): two skids under the body, each on two struts.
    if (d.legs) {
      for (int side = -1; side <= 1; side += 2) {
        solid(kBox,
              T * affine(Eigen::Vector3f(1.1f * a, 0.05f * a, 0.05f * a).asDiagonal(),
                         Vec3f(-0.55f * a, side * 0.45f * a - 0.025f * a, -0.62f * a)),
              arm_c);
        for (int end = -1; end <= 1; end += 2)
          solid(kBox,
                T * affine(Eigen::Vector3f(0.05f * a, 0.05f * a, 0.55f * a).asDiagonal(),
                           Vec3f(end * 0.35f * a - 0.025f * a, side * 0.45f * a - 0.025f * a, -0.62f * a)),
                arm_c);
      }
    }
    // Rotors: grey discs tinted by the agent's colour, the front ones lighter so the heading reads
    // at a glance. Quadrotor motor 1 front-right, 2 back-right, 3 back-left, 4 front-left; the
    // hexrotor's rotor i at i·60° from the nose, its disc tilted by ±tilt about the arm.
    for (int k = 0; k < d.rotors; ++k) {
      const float ang = hex ? std::numbers::pi_v<float> * k / 3.0f : std::numbers::pi_v<float> * (-0.25f - 0.5f * k);
      const Vec3f c(a * std::cos(ang), a * std::sin(ang), 0.12f * a);
      const bool front = c.x() > 1e-3f * a;
      const float g = front ? 0.80f : 0.50f, t = 0.45f;
      const Color rc{g * (1 - t) + t * d.color.r, g * (1 - t) + t * d.color.g, g * (1 - t) + t * d.color.b, d.color.a};
      const float tilt = hex ? float((k % 2 == 0 ? 1.0 : -1.0) * d.tilt) : 0.0f;
      const Eigen::Matrix3f Rt = Eigen::AngleAxisf(tilt, Vec3f(std::cos(ang), std::sin(ang), 0.0f)).toRotationMatrix();
      solid(kDisc, T * affine(Rt * Eigen::Vector3f(rr, rr, 0.05f * a).asDiagonal(), c), rc);
      if (motors)
        solid(
            kCylinder,
            T * affine(Rt * Eigen::Vector3f(0.12f * a, 0.12f * a, 0.22f * a).asDiagonal(), c - Vec3f(0, 0, 0.16f * a)),
            arm_c);
    }
  }

  void text(float x, float y, const std::string& s, const Color& c, float scale) {
    if (s.empty()) return;
    scale = std::clamp(scale, 0.5f, 8.0f);
    std::vector<char> str(s.begin(), s.end());
    str.push_back('\0');
    glyph_buf.resize(s.size() * 800 + 1024);
    const int quads = stb_easy_font_print(0.0f, 0.0f, str.data(), nullptr, glyph_buf.data(), int(glyph_buf.size()));
    for (int q = 0; q < quads; ++q) {
      OverlayVertex v[4];
      for (int k = 0; k < 4; ++k) {
        float xy[2];
        std::memcpy(xy, glyph_buf.data() + (q * 4 + k) * 16, sizeof xy);
        v[k] = {{x + xy[0] * scale, y + xy[1] * scale}, {c.r, c.g, c.b, c.a}};
      }
      overlay.insert(overlay.end(), {v[0], v[1], v[2], v[0], v[2], v[3]});
    }
  }

  void rect(float x, float y, float w, float h, const Color& c) {
    const OverlayVertex a{{x, y}, {c.r, c.g, c.b, c.a}}, b{{x + w, y}, {c.r, c.g, c.b, c.a}},
        d{{x + w, y + h}, {c.r, c.g, c.b, c.a}}, e{{x, y + h}, {c.r, c.g, c.b, c.a}};
    overlay.insert(overlay.end(), {a, b, d, a, d, e});
  }

  void assemble(const scene::DrawList& L, const scene::Camera& cam, int width, int height) {
    for (auto& v : opaque) v.clear();
    translucent.clear();
    lines.clear();
    overlay.clear();
    eye = f3(cam.eye());
    px_per_m = float(height) / (2.0f * std::tan(0.5f * float(cam.fov_y)));

    for (const auto& s : L.spheres) {
      const Vec3f c = f3(s.c);
      const float r = float(s.radius);
      if (s.wire) wire_ellipsoid(c, Eigen::Matrix3f::Identity() * r, s.color);
      else solid(kSphere, affine(Eigen::Matrix3f::Identity() * r, c), s.color);
    }
    for (const auto& e : L.ellipsoids) {
      const Eigen::Matrix3f A = e.axes.cast<float>();
      if (e.wire) wire_ellipsoid(f3(e.c), A, e.color);
      else solid(kSphere, affine(A, f3(e.c)), e.color);
    }
    for (const auto& c : L.capsules) {
      const Vec3f a = f3(c.a), b = f3(c.b);
      const float r = std::max(float(c.radius), 1e-6f), len = (b - a).norm();
      const Eigen::Matrix3f R = len > 1e-7f ? frame_z((b - a) / len) : Eigen::Matrix3f::Identity();
      if (c.wire) {
        ellipse(a, R.col(0) * r, R.col(1) * r, c.color, 1.5f);
        ellipse(b, R.col(0) * r, R.col(1) * r, c.color, 1.5f);
        for (int k = 0; k < 4; ++k) {
          const Vec3f o = (k & 1 ? 1.0f : -1.0f) * r * R.col(k >> 1);
          line(a + o, b + o, c.color, 1.5f);
        }
      } else {
        solid(kCapsule, affine(R * r, a), c.color, len / r);
      }
    }
    for (const auto& c : L.cylinders) {
      const float r = float(c.radius);
      solid(kCylinder, affine(Eigen::Vector3f(r, r, float(c.height)).asDiagonal(), f3(c.base)), c.color);
    }
    for (const auto& b : L.boxes) {
      const Vec3f lo = f3(b.min), hi = f3(b.max);
      if (b.wire) wire_box(lo, hi, b.color, 1.5f);
      else solid(kBox, affine((hi - lo).asDiagonal(), lo), b.color);
    }
    for (const auto& a : L.arrows) {
      const Vec3f p0 = f3(a.from), p1 = f3(a.to);
      const float len = (p1 - p0).norm();
      if (len < 1e-6f) continue;
      const Vec3f d = (p1 - p0) / len;
      const float r = a.radius > 0 ? float(a.radius) : 0.05f * len;
      const float head = std::min(0.4f * len, 6.0f * r);
      const Eigen::Matrix3f R = frame_z(d);
      solid(kCylinder, affine(R * Eigen::Vector3f(r, r, len - head).asDiagonal(), p0), a.color);
      solid(kCone, affine(R * Eigen::Vector3f(2.5f * r, 2.5f * r, head).asDiagonal(), p1 - head * d), a.color);
    }
    for (const auto& d : L.drones) drone(d);
    for (const auto& l : L.lines) line(f3(l.a), f3(l.b), l.color, l.width);

    // Overlay: rects, then texts, then world labels (projected here).
    for (const auto& r : L.rects) rect(r.x, r.y, r.w, r.h, r.color);
    for (const auto& t : L.texts) text(t.x, t.y, t.text, t.color, t.scale);
    for (const auto& l : L.labels) {
      scene::Vec2 px;
      if (cam.project(l.at, width, height, px)) text(float(px.x()), float(px.y()), l.text, l.color, l.scale);
    }
  }

  void draw_batch(int mesh, const Instance* data, size_t n) {
    if (n == 0) return;
    GpuMesh& m = meshes[mesh];
    glBindVertexArray(m.vao);
    glBindBuffer(GL_ARRAY_BUFFER, inst_buf);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(n * sizeof(Instance)), data, GL_STREAM_DRAW);
    for (int k = 0; k < 4; ++k)
      glVertexAttribPointer(3 + k, 4, GL_FLOAT, GL_FALSE, sizeof(Instance),
                            reinterpret_cast<void*>(offsetof(Instance, m) + k * 4 * sizeof(float)));
    glVertexAttribPointer(7, 4, GL_FLOAT, GL_FALSE, sizeof(Instance),
                          reinterpret_cast<void*>(offsetof(Instance, color)));
    glVertexAttribPointer(8, 1, GL_FLOAT, GL_FALSE, sizeof(Instance),
                          reinterpret_cast<void*>(offsetof(Instance, stretch)));
    for (int k = 0; k < 3; ++k)
      glVertexAttribPointer(9 + k, 3, GL_FLOAT, GL_FALSE, sizeof(Instance),
                            reinterpret_cast<void*>(offsetof(Instance, n) + k * 3 * sizeof(float)));
    glDrawElementsInstanced(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr, GLsizei(n));
    ++stats.draw_calls;
    stats.instances += int(n);
  }

  void render(const scene::DrawList& L, const scene::Camera& cam, int width, int height) {
    if (!ready || width < 1 || height < 1) return;
    stats = RenderStats{};
    assemble(L, cam, width, height);

    const Eigen::Matrix4f vp = (cam.proj(double(width) / height) * cam.view()).cast<float>();
    const Vec3f light = Vec3f(0.35f, -0.55f, 0.85f).normalized();

    glViewport(0, 0, width, height);
    glClearColor(L.background.r, L.background.g, L.background.b, L.background.a);
    glClearDepth(1.0);
    glDepthMask(GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_STENCIL_TEST);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glDisable(GL_BLEND);

    // Opaque solids, one instanced draw per mesh.
    glUseProgram(mesh_prog);
    glUniformMatrix4fv(u_mesh_vp, 1, GL_FALSE, vp.data());
    glUniform3f(u_mesh_eye, eye.x(), eye.y(), eye.z());
    glUniform3f(u_mesh_light, light.x(), light.y(), light.z());
    glUniform1f(u_mesh_rim, 0.0f);
    glUniform1f(u_mesh_spec, 0.18f);
    for (int m = 0; m < kMeshCount; ++m) draw_batch(m, opaque[m].data(), opaque[m].size());

    // Lines (blended, depth-tested, not written so that translucent shells still draw behind).
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_CULL_FACE);
    if (!lines.empty()) {
      glDepthMask(GL_FALSE);
      glUseProgram(line_prog);
      glUniformMatrix4fv(u_line_vp, 1, GL_FALSE, vp.data());
      glUniform2f(u_line_viewport, float(width), float(height));
      glBindVertexArray(line_vao);
      glBindBuffer(GL_ARRAY_BUFFER, line_buf);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(lines.size() * sizeof(LineSegment)), lines.data(), GL_STREAM_DRAW);
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(lines.size()));
      ++stats.draw_calls;
      stats.line_segments = int(lines.size());
      glDepthMask(GL_TRUE);
    }

    // Translucent solids, back to front, in runs of one mesh.
    if (!translucent.empty()) {
      std::stable_sort(translucent.begin(), translucent.end(), [](const Translucent& a, const Translucent& b) {
        return a.pass != b.pass ? a.pass < b.pass : a.depth > b.depth;
      });
      glEnable(GL_CULL_FACE);
      glDepthMask(GL_FALSE);
      glUseProgram(mesh_prog);
      glUniform1f(u_mesh_rim, 1.6f);
      glUniform1f(u_mesh_spec, 0.05f);
      size_t i = 0;
      while (i < translucent.size()) {
        size_t j = i;
        sorted.clear();
        while (j < translucent.size() && translucent[j].mesh == translucent[i].mesh)
          sorted.push_back(translucent[j++].inst);
        draw_batch(translucent[i].mesh, sorted.data(), sorted.size());
        i = j;
      }
      glDepthMask(GL_TRUE);
    }

    // 2-D overlay.
    if (!overlay.empty()) {
      glDisable(GL_DEPTH_TEST);
      glDisable(GL_CULL_FACE);
      glUseProgram(overlay_prog);
      glUniform2f(u_overlay_viewport, float(width), float(height));
      glBindVertexArray(overlay_vao);
      glBindBuffer(GL_ARRAY_BUFFER, overlay_buf);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(overlay.size() * sizeof(OverlayVertex)), overlay.data(), GL_STREAM_DRAW);
      glDrawArrays(GL_TRIANGLES, 0, GLsizei(overlay.size()));
      ++stats.draw_calls;
      stats.overlay_triangles = int(overlay.size() / 3);
      glEnable(GL_DEPTH_TEST);
    }
    glBindVertexArray(0);
    glUseProgram(0);
  }
};

GlRenderer::GlRenderer() : impl_(std::make_unique<Impl>()) {}
GlRenderer::~GlRenderer() = default;

Error GlRenderer::init() {
  std::string error;
  if (!impl_->init(error)) return Error{error};
  return {};
}

void GlRenderer::render(const scene::DrawList& list, const scene::Camera& cam, int width, int height) {
  impl_->render(list, cam, width, height);
}

const RenderStats& GlRenderer::stats() const { return impl_->stats; }

void GlRenderer::text_size(const std::string& text, float scale, float& w, float& h) {
  std::vector<char> s(text.begin(), text.end());
  s.push_back('\0');
  w = float(stb_easy_font_width(s.data())) * scale;
  h = float(stb_easy_font_height(s.data())) * scale;
}

}  // namespace derg::ui
