// Scene builder: simulation state -> abstract draw list (see scene_builder.h).
//
// [SECTION] index
//   colours          palette, margin ramp
//   trails           ring buffers of recent positions
//   world            floor, grid, room edges, obstacles
//   agents           drones, shadows, r, v, links, safety sets, prediction
//   field and graph  navigation-field slice, communication lines
//   hud              time, mode, DSM bars
// GCC 12 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "core/scene/scene_builder.h"

#include "core/governor/governor.h"
#include "core/governor/governor_config.h"
#include "core/world/neighbour_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <span>
#include <type_traits>

namespace derg::scene {

// [SECTION] colours

Color agent_color(int i) {
  static constexpr std::array<Color, 10> kPalette{{
      {0.26f, 0.55f, 1.00f, 1.0f},  // blue
      {1.00f, 0.58f, 0.12f, 1.0f},  // orange
      {0.72f, 0.40f, 0.98f, 1.0f},  // violet
      {0.10f, 0.85f, 0.88f, 1.0f},  // cyan
      {0.98f, 0.42f, 0.78f, 1.0f},  // pink
      {0.95f, 0.90f, 0.85f, 1.0f},  // ivory
      {0.35f, 0.75f, 0.62f, 1.0f},  // teal
      {0.80f, 0.62f, 0.35f, 1.0f},  // tan
      {0.55f, 0.65f, 1.00f, 1.0f},  // periwinkle
      {0.88f, 0.74f, 0.98f, 1.0f},  // lilac
  }};
  return kPalette[static_cast<std::size_t>(i < 0 ? 0 : i) % kPalette.size()];
}

Color margin_color(double m) {
  const float t = static_cast<float>(std::clamp(std::isfinite(m) ? m : 0.0, 0.0, 1.0));
  // Red (0) -> yellow (0.5) -> green (1).
  if (t < 0.5f) return {0.95f, 0.15f + 0.70f * (2.0f * t), 0.12f, 1.0f};
  const float u = 2.0f * (t - 0.5f);
  return {0.95f - 0.75f * u, 0.85f, 0.12f + 0.13f * u, 1.0f};
}

std::string stall_reason(const sim::AgentRecord& a) {
  if (!a.stalled) return {};
  const governor::Diagnostics& g = a.gov;
  char buf[160];
  // Δ is the speed allowed to v: near 0, a margin holds the reference.
  if (g.delta < 0.02) {
    const char* term = g.active >= 0 && g.active < governor::kDsmCount
                           ? governor::kDsmNames[static_cast<std::size_t>(g.active)]
                           : "a margin";
    std::snprintf(buf, sizeof buf, "margin: %s holds Delta = %.3f m/s", term, g.delta);
    return buf;
  }
  // Otherwise the field: the largest term opposing the attraction, or the projection.
  const Vec3 att = g.nf[governor::kNfAttraction];
  int worst = -1;
  double worst_against = 0.0;
  for (int k = 1; k < governor::kNfCount; ++k) {
    const double against = -g.nf[static_cast<std::size_t>(k)].dot(att);
    if (against > worst_against) {
      worst_against = against;
      worst = k;
    }
  }
  if (g.projected && g.rho.norm() < 0.05) {
    std::snprintf(buf, sizeof buf, "field: projection onto %d delta layer(s) leaves |rho| = %.2f", g.n_projection,
                  g.rho.norm());
    return buf;
  }
  if (worst > 0) {
    std::snprintf(buf, sizeof buf, "field: %s cancels attraction (|rho| = %.2f)",
                  governor::kNfNames[static_cast<std::size_t>(worst)], g.rho.norm());
    return buf;
  }
  std::snprintf(buf, sizeof buf, "field: |rho| = %.2f, circling (Delta = %.2f m/s)", g.rho.norm(), g.delta);
  return buf;
}

double agent_margin(const sim::SimConfig& cfg, const sim::AgentRecord& a) {
  if (a.violation) return 0.0;
  if (!cfg.use_governor) {
    // Direct mode: no DSM; use the gap to the nearest agent over one agent radius.
    const double gap = a.nearest - 2.0 * cfg.agent_radius;
    return std::clamp(gap / std::max(cfg.agent_radius, 1e-6), 0.0, 1.0);
  }
  const double k = cfg.governor.kappa > 0 ? cfg.governor.kappa : 1.0;
  return std::clamp(a.gov.delta / k, 0.0, 1.0);
}

// [SECTION] trails

TrailHistory::TrailHistory(int capacity, double min_step)
    : capacity_(std::max(2, capacity)), min_step_(std::max(0.0, min_step)) {}

void TrailHistory::clear() { rings_.clear(); }

void TrailHistory::push(const sim::StepRecord& rec) {
  if (rings_.size() != rec.agents.size()) {
    rings_.assign(rec.agents.size(), Ring{});
    for (Ring& r : rings_) r.p.resize(static_cast<std::size_t>(capacity_));
  }
  for (std::size_t i = 0; i < rec.agents.size(); ++i) {
    Ring& r = rings_[i];
    const Vec3& p = rec.agents[i].p;
    if (!p.allFinite()) continue;
    if (r.count > 0) {
      const Vec3& last = r.p[static_cast<std::size_t>((r.head + capacity_ - 1) % capacity_)];
      if ((p - last).norm() < min_step_) continue;
    }
    r.p[static_cast<std::size_t>(r.head)] = p;
    r.head = (r.head + 1) % capacity_;
    r.count = std::min(r.count + 1, capacity_);
  }
}

void TrailHistory::points(int i, std::vector<Vec3>& out) const {
  out.clear();
  if (i < 0 || i >= agents()) return;
  const Ring& r = rings_[static_cast<std::size_t>(i)];
  for (int k = 0; k < r.count; ++k)
    out.push_back(r.p[static_cast<std::size_t>((r.head - r.count + k + 2 * capacity_) % capacity_)]);
}

// [SECTION] helpers

namespace {

Color with_alpha(Color c, float a) {
  c.a = a;
  return c;
}

Color mix(const Color& a, const Color& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t, a.a + (b.a - a.a) * t};
}

std::string agent_name(const sim::SimConfig& cfg, int i) {
  if (i < static_cast<int>(cfg.agents.size()) && !cfg.agents[static_cast<std::size_t>(i)].name.empty())
    return cfg.agents[static_cast<std::size_t>(i)].name;
  return "#" + std::to_string(i);
}

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

constexpr Color kText{0.92f, 0.93f, 0.95f, 1.0f};
constexpr Color kDim{0.62f, 0.65f, 0.70f, 1.0f};
constexpr Color kLostGrey{0.45f, 0.46f, 0.49f, 1.0f};  // an agent that is not current (SceneOptions::lost)

// [SECTION] world

void add_world(const sim::SimConfig& cfg, const Layers& L, DrawList& out) {
  const world::Room& room = cfg.world.room;
  const Vec3 lo = room.min, hi = room.max;
  if (L.floor_grid) {
    out.boxes.push_back(
        {Vec3(lo.x(), lo.y(), lo.z() - 0.02), Vec3(hi.x(), hi.y(), lo.z()), {0.15f, 0.16f, 0.18f, 1.0f}, false});
    const double step = 0.5, z = lo.z() + 0.002;
    const Color grid{0.30f, 0.32f, 0.36f, 1.0f};
    for (double x = std::ceil(lo.x() / step) * step; x <= hi.x() + 1e-9; x += step)
      out.lines.push_back({Vec3(x, lo.y(), z), Vec3(x, hi.y(), z), grid, 1.0f});
    for (double y = std::ceil(lo.y() / step) * step; y <= hi.y() + 1e-9; y += step)
      out.lines.push_back({Vec3(lo.x(), y, z), Vec3(hi.x(), y, z), grid, 1.0f});
  }
  if (L.room) {
    out.boxes.push_back({lo, hi, {0.55f, 0.62f, 0.74f, 1.0f}, true});
    // Axis triad at the min corner: x (muted red), y (muted green), z (muted blue), 0.3 m.
    const Vec3 o(lo.x(), lo.y(), lo.z() + 0.004);
    out.lines.push_back({o, o + Vec3(0.3, 0, 0), {0.85f, 0.35f, 0.35f, 1.0f}, 3.0f});
    out.lines.push_back({o, o + Vec3(0, 0.3, 0), {0.35f, 0.80f, 0.40f, 1.0f}, 3.0f});
    out.lines.push_back({o, o + Vec3(0, 0, 0.3), {0.40f, 0.55f, 0.95f, 1.0f}, 3.0f});
  }
  if (L.obstacles)
    for (const auto& c : cfg.world.cylinders)
      out.cylinders.push_back({Vec3(c.x, c.y, lo.z()), c.radius, hi.z() - lo.z(), {0.50f, 0.52f, 0.58f, 0.85f}});
}

// [SECTION] agents

void add_agents(const sim::SimConfig& cfg, const sim::StepRecord& rec, const TrailHistory& trails,
                const SceneOptions& o, DrawList& out) {
  const Layers& L = o.layers;
  const int n = static_cast<int>(rec.agents.size());
  const double floor_z = cfg.world.room.min.z();
  const bool tubes = cfg.use_governor && cfg.governor.protocol == governor::Protocol::Tubes;
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    const sim::AgentRecord& a = rec.agents[static_cast<std::size_t>(i)];
    const std::string* lost = i < static_cast<int>(o.lost.size()) && !o.lost[static_cast<std::size_t>(i)].empty()
                                  ? &o.lost[static_cast<std::size_t>(i)]
                                  : nullptr;
    const Color col = lost ? kLostGrey : agent_color(i);
    const bool sel = (i == o.selected);
    const model::VehicleParams prm = i < static_cast<int>(cfg.agents.size())
                                         ? cfg.agents[static_cast<std::size_t>(i)].params
                                         : model::VehicleParams{};
    const double s = std::clamp(o.drone_scale, 0.5, 10.0);
    const double arm = prm.arm_length * s;
    const double rotor = std::max(prm.body_radius - prm.arm_length, 0.4 * prm.arm_length) * s;

    if (L.drones) {
      out.drones.push_back(
          {a.p, a.q, arm, rotor, col, i, prm.motors(), prm.tilt, prm.type == model::VehicleType::F450});
      // Floor shadow: a dark disc that shrinks with height (depth cue).
      const double h = std::max(0.0, a.p.z() - floor_z);
      const double rs = (arm + rotor) * (1.0 + 0.15 * h);
      out.cylinders.push_back({Vec3(a.p.x(), a.p.y(), floor_z + 0.001),
                               rs,
                               0.002,
                               {0.0f, 0.0f, 0.0f, static_cast<float>(0.45 / (1.0 + 0.6 * h))}});
    }
    if (L.trails) {
      trails.points(i, pts);
      // Large swarms: every trail thinned evenly to its share of the segment budget (a
      // software rasteriser pays per segment), counting back from the newest point.
      const std::size_t share =
          std::max<std::size_t>(1, std::max<std::size_t>(1, o.max_trail_segments) / static_cast<std::size_t>(n));
      const std::size_t stride = pts.size() > share + 1 ? (pts.size() - 1 + share - 1) / share : 1;
      const std::size_t m = pts.size();
      for (std::size_t b = m > 0 ? (m - 1) % stride + stride : 1; b < m; b += stride) {
        const float age = static_cast<float>(b) / static_cast<float>(m);  // oldest first (fainter)
        out.lines.push_back({pts[b - stride], pts[b], with_alpha(col, 0.08f + 0.6f * age), 2.0f});
      }
    }
    if (L.targets) {
      out.spheres.push_back({a.r, 0.045, col, true});
      out.lines.push_back({a.r, Vec3(a.r.x(), a.r.y(), floor_z + 0.003), with_alpha(col, 0.35f), 1.0f});
      const double c = 0.05;  // floor cross under the target
      out.lines.push_back({Vec3(a.r.x() - c, a.r.y(), floor_z + 0.003), Vec3(a.r.x() + c, a.r.y(), floor_z + 0.003),
                           with_alpha(col, 0.6f), 1.5f});
      out.lines.push_back({Vec3(a.r.x(), a.r.y() - c, floor_z + 0.003), Vec3(a.r.x(), a.r.y() + c, floor_z + 0.003),
                           with_alpha(col, 0.6f), 1.5f});
    }
    if (L.references) {
      out.spheres.push_back({a.v, 0.022, mix(col, Color{1, 1, 1, 1}, 0.45f), false});
      out.lines.push_back({a.p, a.v, {0.9f, 0.9f, 0.92f, 0.7f}, sel ? 3.0f : 1.5f});
      out.lines.push_back({a.v, a.r, with_alpha(col, 0.55f), sel ? 2.5f : 1.0f});
    }
    if (L.safety) {
      const double m = agent_margin(cfg, a);
      // Motors off: no governor margin to show (it reads 0); a neutral grey, not an alarm red.
      const Color sc = a.violation            ? Color{1.0f, 0.08f, 0.06f, 1.0f}
                       : a.motors_off || lost ? Color{0.55f, 0.57f, 0.62f, 1.0f}
                                              : margin_color(m);
      const float alpha = a.violation ? 0.42f : 0.28f;
      if (!cfg.use_governor) {
        out.spheres.push_back({a.p, cfg.agent_radius, with_alpha(sc, alpha), false});
      } else if (tubes && a.gov.tube_radius > 0.0) {
        out.capsules.push_back({a.gov.tube_p0, a.gov.tube_p1, a.gov.tube_radius, with_alpha(sc, alpha), false});
      } else {
        const double S = a.gov.tube_radius > 0.0 ? a.gov.tube_radius : cfg.governor.sphere_radius;
        out.spheres.push_back({a.v, S, with_alpha(sc, alpha), false});
      }
    }
    if (L.prediction && a.gov.n_pred > 1) {
      const int np = std::min(a.gov.n_pred, governor::kPredDiagPoints);
      for (int k = 1; k < np; ++k)
        out.lines.push_back({a.gov.pred[static_cast<std::size_t>(k - 1)], a.gov.pred[static_cast<std::size_t>(k)],
                             with_alpha(mix(col, Color{1, 1, 1, 1}, 0.3f), 0.8f), 1.5f});
    }
    if (L.labels || sel)
      out.labels.push_back({a.p + Vec3(0, 0, arm + rotor + 0.04), agent_name(cfg, i), sel ? kText : kDim, 1.5f});
    // A lost drone says so, whatever the label layer; so does a stalled one (docs/theory.md §14).
    if (lost)
      out.labels.push_back({a.p + Vec3(0, 0, arm + rotor + (L.labels || sel ? 0.12 : 0.04)), *lost,
                            Color{1.0f, 0.45f, 0.35f, 1.0f}, 1.5f});
    else if (a.stalled)
      out.labels.push_back({a.p + Vec3(0, 0, arm + rotor + (L.labels || sel ? 0.12 : 0.04)), "stalled",
                            Color{1.0f, 0.65f, 0.2f, 1.0f}, 1.5f});
  }
}

// [SECTION] field and graph

// Grid step of the field slice, m: options.field_spacing, widened so that the room's slice has
// at most options.field_max_points points.
double field_step(const sim::SimConfig& cfg, const SceneOptions& o) {
  const Vec3 size = cfg.world.room.size();
  const double h0 = std::clamp(o.field_spacing, 0.05, 2.0);
  const double cap = static_cast<double>(std::clamp(o.field_max_points, 4, 10000));
  double h = std::max(h0, std::sqrt(size.x() * size.y() / cap));
  // Points per axis are about size / h; widen until the product fits.
  while (std::ceil(size.x() / h - 0.5) * std::ceil(size.y() / h - 0.5) > cap) h *= 1.02;
  return std::min(h, 2.0 * std::max(size.x(), size.y()));
}

// Grid of the field slice: points (x, y, z) at spacing h inside the room.
std::vector<Vec3> field_grid(const sim::SimConfig& cfg, const sim::StepRecord& rec, const SceneOptions& o) {
  std::vector<Vec3> g;
  const sim::AgentRecord& a = rec.agents[static_cast<std::size_t>(o.field_agent)];
  const world::Room& room = cfg.world.room;
  const double z = std::isfinite(o.field_z) ? o.field_z : a.v.z();
  const double h = field_step(cfg, o);
  for (double x = room.min.x() + 0.5 * h; x < room.max.x(); x += h)
    for (double y = room.min.y() + 0.5 * h; y < room.max.y(); y += h) g.emplace_back(x, y, z);
  return g;
}

void add_field(const sim::SimConfig& cfg, const sim::StepRecord& rec, const SceneOptions& o,
               const std::vector<Vec3>* sampled_at, const std::vector<Vec3>* sampled_rho, DrawList& out) {
  const int n = static_cast<int>(rec.agents.size());
  if (o.field_agent < 0 || o.field_agent >= n) return;
  const sim::AgentRecord& a = rec.agents[static_cast<std::size_t>(o.field_agent)];
  const double len1 = std::clamp(o.field_arrow, 1e-3, 1.0);
  const Color base{0.55f, 0.85f, 1.0f, 1.0f};
  if (!o.field && !sampled_at) {
    // Only the recorded field at the agent's own reference.
    if (a.gov.rho.norm() > 1e-6) out.arrows.push_back({a.v, a.v + len1 * a.gov.rho, base, 0.008});
    return;
  }
  const double h = field_step(cfg, o);
  const double cap = 0.9 * h;  // longest arrow, so neighbours never overlap
  const std::vector<Vec3> grid = sampled_at ? std::vector<Vec3>{} : field_grid(cfg, rec, o);
  const std::vector<Vec3>& pts = sampled_at ? *sampled_at : grid;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const Vec3& v = pts[k];
    Vec3 rho;
    if (sampled_rho) {
      rho = (*sampled_rho)[k];
    } else if (!o.field(o.field_agent, v, rho)) {
      continue;
    }
    if (!rho.allFinite()) continue;
    const double mag = rho.norm();
    if (mag < 1e-6) continue;
    const double len = std::min(len1 * mag, cap);
    // Brighter and warmer where the field is stronger than the unit attraction.
    const float t = static_cast<float>(std::clamp(mag - 1.0, 0.0, 1.0));
    out.arrows.push_back(
        {v - 0.5 * len * rho / mag, v + 0.5 * len * rho / mag, mix(base, Color{1.0f, 0.85f, 0.45f, 1.0f}, t), 0.006});
  }
}

// Lines between agents that hear each other: from the live inboxes (fresh messages only) when
// a simulation is given, else every pair within channel range.
void add_graph(const sim::SimConfig& cfg, const sim::StepRecord& rec, const sim::Simulation* live,
               const SceneOptions& o, DrawList& out) {
  const int n = static_cast<int>(rec.agents.size());
  const double range = cfg.channel.range;
  struct Edge {
    int a, b;
    double d;
  };
  std::vector<Edge> edges;
  std::vector<Vec3> pts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) pts[static_cast<std::size_t>(i)] = rec.agents[static_cast<std::size_t>(i)].p;
  const double diag = cfg.world.room.size().norm();
  if (live && live->num_agents() == n) {
    const double timeout = cfg.channel.timeout;
    for (int i = 0; i < n; ++i)
      for (const governor::Message& m : live->inbox(i)) {
        const int j = m.sender;
        if (j < 0 || j >= n || j == i || m.stamp < 0 || rec.t - m.stamp > timeout) continue;
        // One line per pair: keep (i, j) with i < j, or j's own direction if it does not hear i.
        if (j < i) {
          bool both = false;
          for (const governor::Message& back : live->inbox(j))
            both |= (back.sender == i && back.stamp >= 0 && rec.t - back.stamp <= timeout);
          if (both) continue;
        }
        edges.push_back({std::min(i, j), std::max(i, j),
                         (pts[static_cast<std::size_t>(j)] - pts[static_cast<std::size_t>(i)]).norm()});
      }
  } else if (n > 400 && range < 0.5 * diag) {
    // Sparse: neighbour grid, O(N).
    world::NeighbourGrid grid;
    grid.build(pts, range);
    for (int i = 0; i < n; ++i)
      grid.for_each_within(i, range, [&](int j) {
        if (j > i)
          edges.push_back({i, j, (pts[static_cast<std::size_t>(j)] - pts[static_cast<std::size_t>(i)]).norm()});
      });
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double d = (pts[static_cast<std::size_t>(j)] - pts[static_cast<std::size_t>(i)]).norm();
        if (d <= range) edges.push_back({i, j, d});
      }
  }
  if (edges.size() > o.max_graph_edges) {
    std::nth_element(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(o.max_graph_edges), edges.end(),
                     [](const Edge& x, const Edge& y) { return x.d < y.d; });
    edges.resize(o.max_graph_edges);
  }
  const Color c{0.45f, 0.80f, 0.95f, 0.30f};
  for (const Edge& e : edges)
    out.lines.push_back({pts[static_cast<std::size_t>(e.a)], pts[static_cast<std::size_t>(e.b)], c, 1.0f});
}

// [SECTION] hud

void add_hud(const sim::SimConfig& cfg, const sim::StepRecord& rec, const SceneOptions& o, int width, int height,
             std::uint64_t violations_total, DrawList& out) {
  // Whole pixels per font unit by default, so the bitmap glyphs stay crisp.
  const float u =
      o.hud_scale > 0 ? o.hud_scale : std::max(1.0f, std::floor(static_cast<float>(height) / 330.0f + 0.25f));
  const float line = 11.0f * u, pad = 6.0f * u, cw = 5.6f * u;  // row height, padding, char width
  const int n = static_cast<int>(rec.agents.size());
  // Rows: one per agent when few, else the lowest margins.
  std::vector<int> rows(static_cast<std::size_t>(n));
  std::iota(rows.begin(), rows.end(), 0);
  const int max_rows = std::max(1, o.hud_max_rows);
  std::vector<double> margin(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    margin[static_cast<std::size_t>(i)] = agent_margin(cfg, rec.agents[static_cast<std::size_t>(i)]);
  if (n > max_rows) {
    std::stable_sort(rows.begin(), rows.end(), [&](int a, int b) {
      return margin[static_cast<std::size_t>(a)] < margin[static_cast<std::size_t>(b)];
    });
    rows.resize(static_cast<std::size_t>(max_rows));
  }
  std::size_t name_chars = 4;
  for (int i : rows) name_chars = std::max(name_chars, std::min<std::size_t>(12, agent_name(cfg, i).size()));

  const float bar_w = 22.0f * cw;
  const float name_w = static_cast<float>(name_chars + 1) * cw;
  const float panel_w =
      std::min(static_cast<float>(width) - 2 * pad, std::max(44.0f * cw, pad + 4 * u + name_w + bar_w + 18.0f * cw));
  const int extra = n > max_rows ? 1 : 0;
  const float panel_h = pad * 2 + line * (3.3f + static_cast<float>(rows.size() + extra));
  out.rects.push_back({pad, pad, panel_w, panel_h, {0.02f, 0.03f, 0.05f, 0.72f}});

  float x = 2 * pad, y = 2 * pad;
  // Line 1: title, time, agent count.
  std::string head = (o.title.empty() ? std::string("derg") : o.title) + "   t = " + fmt("%.2f s", rec.t) +
                     "   N = " + std::to_string(n);
  out.texts.push_back({x, y, head, kText, u});
  y += line;
  // Line 2: mode.
  std::string mode;
  if (!cfg.use_governor) {
    mode = "direct mode (no governor)";
  } else {
    mode = std::string("D-ERG ") + governor::kProtocolNames[static_cast<std::size_t>(cfg.governor.protocol)] + ", " +
           governor::kDsmTypeNames[static_cast<std::size_t>(cfg.governor.dsm)] + " DSM, kappa " +
           fmt("%.2f", cfg.governor.kappa);
  }
  out.texts.push_back({x, y, mode, kDim, u});
  y += line;
  // Line 3: safety summary (red when anything was violated).
  const bool bad = violations_total > 0 || !rec.violations.empty();
  double min_sep = rec.min_separation;
  for (const auto& a : rec.agents) min_sep = std::min(min_sep, a.nearest);
  if (min_sep >= 1e8 && n <= 2000)  // not recorded (no pair within search range): brute force
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        min_sep = std::min(
            min_sep, (rec.agents[static_cast<std::size_t>(i)].p - rec.agents[static_cast<std::size_t>(j)].p).norm());
  std::string sum = "min sep " + (min_sep < 1e8 ? fmt("%.3f m", min_sep) : std::string("-")) + "   violations " +
                    std::to_string(violations_total);
  out.texts.push_back({x, y, sum, bad ? Color{1.0f, 0.35f, 0.3f, 1.0f} : kDim, u});
  y += line * 1.3f;

  // Per-agent rows: swatch, name, bar of Δ/κ, value, active term.
  for (int i : rows) {
    const sim::AgentRecord& a = rec.agents[static_cast<std::size_t>(i)];
    const double m = margin[static_cast<std::size_t>(i)];
    const bool lost = i < static_cast<int>(o.lost.size()) && !o.lost[static_cast<std::size_t>(i)].empty();
    out.rects.push_back({x, y + 1.0f * u, 5.0f * u, 7.0f * u, lost ? kLostGrey : agent_color(i)});
    std::string nm = agent_name(cfg, i);
    if (nm.size() > 12) nm = nm.substr(0, 12);
    out.texts.push_back({x + 7.0f * u, y + 1.0f * u, nm, kText, u});
    const float bx = x + 7.0f * u + name_w;
    out.rects.push_back({bx, y + 1.0f * u, bar_w, 7.0f * u, {0.18f, 0.19f, 0.22f, 1.0f}});
    const Color bc = a.violation            ? Color{1.0f, 0.1f, 0.08f, 1.0f}
                     : a.motors_off || lost ? Color{0.55f, 0.57f, 0.62f, 1.0f}
                                            : margin_color(m);
    out.rects.push_back({bx, y + 1.0f * u, bar_w * static_cast<float>(a.violation ? 1.0 : m), 7.0f * u, bc});
    std::string info = cfg.use_governor ? fmt("%.2f", m) : fmt("%.2f", m);
    if (lost) {
      info = o.lost[static_cast<std::size_t>(i)];
    } else if (a.violation) {
      info += " VIOLATION";
    } else if (a.motors_off) {
      info += " motors off";
    } else if (cfg.use_governor && a.gov.active >= 0 && a.gov.active < governor::kDsmCount && m < 0.999) {
      info += std::string(" ") + governor::kDsmNames[static_cast<std::size_t>(a.gov.active)];
    }
    out.texts.push_back(
        {bx + bar_w + 4.0f * u, y + 1.0f * u, info, a.violation ? Color{1.0f, 0.4f, 0.35f, 1.0f} : kDim, u});
    y += line;
  }
  if (extra)
    out.texts.push_back(
        {x, y + 1.0f * u, "+ " + std::to_string(n - max_rows) + " more (lowest margins shown)", kDim, u});
}

}  // namespace

// [SECTION] movers

// People and hand-flown drones (docs/theory.md §15): a person's body as a solid capsule, every
// mover's reachable set (body grown by its reach) as a translucent ring on the floor and at
// the height of the body; red while it exceeds its stated bound.
static void add_movers(const sim::SimConfig& cfg, const sim::StepRecord& rec, DrawList& out) {
  const double floor_z = cfg.world.room.min.z();
  for (std::size_t k = 0; k < rec.movers.size(); ++k) {
    const sim::MoverRecord& m = rec.movers[k];
    const Color ring = m.exceeded ? Color{0.95f, 0.20f, 0.15f, 0.28f} : Color{1.0f, 0.62f, 0.15f, 0.20f};
    const double R = m.radius + m.reach;
    if (m.agent < 0) {
      const Vec3 a(m.p.x(), m.p.y(), floor_z + m.radius), b(m.p.x(), m.p.y(), floor_z + m.height - m.radius);
      out.capsules.push_back({a, b, m.radius, {0.86f, 0.68f, 0.52f, 1.0f}, false});
      out.cylinders.push_back({Vec3(m.p.x(), m.p.y(), floor_z + 0.002), R, 0.01, ring});
      out.cylinders.push_back({Vec3(m.p.x(), m.p.y(), floor_z + 0.9), R, 0.02, ring});
      const std::string name = k < cfg.movers.size() ? cfg.movers[k].name : std::string("person");
      out.labels.push_back({Vec3(m.p.x(), m.p.y(), floor_z + m.height + 0.08),
                            name + (m.exceeded ? "  FASTER THAN ITS BOUND" : ""),
                            m.exceeded ? Color{1.0f, 0.35f, 0.3f, 1.0f} : Color{0.95f, 0.85f, 0.7f, 1.0f}, 1.5f});
    } else {
      out.spheres.push_back({m.p, R, ring, false});  // translucent, as the agents' own sets
      out.cylinders.push_back({Vec3(m.p.x(), m.p.y(), floor_z + 0.002), R, 0.01, ring});
      out.labels.push_back({m.p + Vec3(0, 0, R + 0.06), m.exceeded ? "hand-flown: FASTER THAN ITS BOUND" : "hand-flown",
                            m.exceeded ? Color{1.0f, 0.35f, 0.3f, 1.0f} : Color{1.0f, 0.75f, 0.4f, 1.0f}, 1.5f});
    }
  }
}

// [SECTION] builder

void SceneBuilder::build(const sim::SimConfig& cfg, const sim::StepRecord& rec, int width, int height, DrawList& out,
                         std::uint64_t violations_total) const {
  build_impl(cfg, rec, nullptr, width, height, out, violations_total);
}

void SceneBuilder::build_impl(const sim::SimConfig& cfg, const sim::StepRecord& rec, const sim::Simulation* live,
                              int width, int height, DrawList& out, std::uint64_t violations_total) const {
  out.clear();
  const Layers& L = options.layers;
  add_world(cfg, L, out);
  if (L.comm_graph && rec.agents.size() > 1) add_graph(cfg, rec, live, options, out);
  add_agents(cfg, rec, trails, options, out);
  if (L.obstacles && !rec.movers.empty()) add_movers(cfg, rec, out);
  if (L.nav_field && cfg.use_governor && options.field_agent >= 0 &&
      options.field_agent < static_cast<int>(rec.agents.size())) {
    if (!options.field && live) {
      std::vector<Vec3> at, rho;
      sample_governor_field(*live, rec, at, rho);
      add_field(cfg, rec, options, at.empty() ? nullptr : &at, at.empty() ? nullptr : &rho, out);
    } else {
      add_field(cfg, rec, options, nullptr, nullptr, out);
    }
  }
  if (L.hud) add_hud(cfg, rec, options, width, height, violations_total, out);
}

void SceneBuilder::build(const sim::Simulation& sim, int width, int height, DrawList& out) const {
  if (sim.step_count() > 0) {
    build_impl(sim.config(), sim.record(), &sim, width, height, out, sim.violation_count());
  } else {
    build_impl(sim.config(), current_record(sim), &sim, width, height, out, sim.violation_count());
  }
}

struct SceneBuilder::FieldCache {
  governor::GovernorConfig gcfg;  // configuration the model was built for (bytewise compare)
  world::World world;             // room and obstacles it was built for
  double agent_radius = 0;        // R_a, m
  control::LeeGains gains;        // controller gains
  int agent = -1;                 // whose vehicle parameters
  const sim::Simulation* sim = nullptr;
  governor::ModelPtr model;
};

namespace {

static_assert(std::is_trivially_copyable_v<governor::GovernorConfig>);

bool same_world(const world::World& a, const world::World& b) {
  if (a.room.min != b.room.min || a.room.max != b.room.max || a.cylinders.size() != b.cylinders.size()) return false;
  for (std::size_t k = 0; k < a.cylinders.size(); ++k)
    if (a.cylinders[k].x != b.cylinders[k].x || a.cylinders[k].y != b.cylinders[k].y ||
        a.cylinders[k].radius != b.cylinders[k].radius)
      return false;
  return true;
}

bool same_gains(const control::LeeGains& a, const control::LeeGains& b) {
  return a.kp_xy == b.kp_xy && a.kp_z == b.kp_z && a.kd_xy == b.kd_xy && a.kd_z == b.kd_z && a.kR == b.kR &&
         a.kw == b.kw && a.yaw == b.yaw;
}

}  // namespace

void SceneBuilder::sample_governor_field(const sim::Simulation& sim, const sim::StepRecord& rec, std::vector<Vec3>& at,
                                         std::vector<Vec3>& rho) const {
  const sim::SimConfig& cfg = sim.config();
  const int i = options.field_agent;
  at.clear();
  rho.clear();
  // (Re)build the governor model when the configuration, the agent or the simulation changed.
  // A bytewise-equal configuration is certainly the same; a difference only costs a rebuild.
  if (!field_cache_) field_cache_ = std::make_shared<FieldCache>();
  FieldCache& fc = *field_cache_;
  if (!fc.model || fc.agent != i || fc.sim != &sim ||
      std::memcmp(&fc.gcfg, &cfg.governor, sizeof(governor::GovernorConfig)) != 0 || !same_world(fc.world, cfg.world) ||
      fc.agent_radius != cfg.agent_radius || !same_gains(fc.gains, cfg.gains)) {
    std::memcpy(static_cast<void*>(&fc.gcfg), &cfg.governor, sizeof(governor::GovernorConfig));
    fc.world = cfg.world;
    fc.agent_radius = cfg.agent_radius;
    fc.gains = cfg.gains;
    fc.agent = i;
    fc.sim = &sim;
    Error err;
    fc.model = governor::make_model(cfg.governor, cfg.world, cfg.agents[static_cast<std::size_t>(i)].params, cfg.gains,
                                    cfg.agent_radius, err);
    field_error_ = err.message;
  }
  if (!fc.model) return;
  at = field_grid(cfg, rec, options);
  rho.assign(at.size(), Vec3::Zero());
  const auto k = static_cast<std::size_t>(i);
  governor::Input in;
  in.id = i;
  in.t = sim.time();
  in.Ts = 1.0 / cfg.control_rate;
  in.x = &sim.states()[k];
  in.r = sim.targets()[k];
  in.inbox = std::span<const governor::Message>(sim.inbox(i));
  const governor::State base = sim.governor_states()[k];
  const governor::Model& model = *fc.model;
  const int n = static_cast<int>(at.size());
  // Independent evaluations on scratch copies: safe in parallel (the model is read-only).
#pragma omp parallel for schedule(dynamic, 8)
  for (int g = 0; g < n; ++g) {
    governor::State st = base;
    st.v = at[static_cast<std::size_t>(g)];
    st.started = true;
    governor::Diagnostics d;
    governor::update(model, st, in, &d);
    rho[static_cast<std::size_t>(g)] = d.rho;
  }
}

Camera SceneBuilder::default_camera(const sim::SimConfig& cfg, double aspect) {
  return Camera::framing(cfg.world.room.min, cfg.world.room.max, aspect);
}

sim::StepRecord current_record(const sim::Simulation& sim) {
  if (sim.step_count() > 0 && sim.record().agents.size() == static_cast<std::size_t>(sim.num_agents()))
    return sim.record();
  sim::StepRecord rec;
  rec.t = sim.time();
  rec.step = sim.step_count();
  const int n = sim.num_agents();
  rec.agents.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    sim::AgentRecord& a = rec.agents[k];
    const model::QuadState& s = sim.states()[k];
    a.p = s.p;
    a.vel = s.v;
    a.q = s.q;
    a.w = s.w;
    a.landed = s.landed;
    a.r = k < sim.targets().size() ? sim.targets()[k] : s.p;
    a.v = k < sim.governor_states().size() && sim.governor_states()[k].started ? sim.governor_states()[k].v : s.p;
    a.gov.v = a.v;
    a.gov.r = a.r;
    a.gov.tube_p0 = a.gov.tube_p1 = a.v;
    a.gov.delta = sim.config().governor.kappa;  // nothing evaluated yet: draw as unconstrained
  }
  rec.movers = sim.record().movers;  // set at reset (docs/theory.md §15)
  rec.min_mover_clearance = sim.record().min_mover_clearance;
  return rec;
}

}  // namespace derg::scene
