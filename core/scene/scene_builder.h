// Builds a scene::DrawList (no graphics library) from the simulation's state: the room, the
// drones, what the governor does (targets r, applied references v, safety spheres or tubes
// coloured by margin, navigation field, communication graph), trails and a HUD.
// The same list feeds the GUI window and the headless renderer.
//
//   scene::SceneBuilder b;                       // holds options, trails, a cached field model
//   b.options.layers.nav_field = true;
//   each step (or each frame): b.observe(sim.record());
//   b.build(sim, width, height, list);           // then GlRenderer::render(list, cam, w, h)
#pragma once

#include "core/common/types.h"
#include "core/scene/camera.h"
#include "core/scene/draw_list.h"
#include "core/sim/simulation.h"
#include "core/sim/step_record.h"

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace derg::scene {

// Which parts of the scene are drawn; each toggles independently.
struct Layers {
  bool room = true;        // room box edges and a small x/y/z axis triad at the room's min corner
  bool floor_grid = true;  // floor plate and a 0.5 m grid
  bool obstacles = true;   // vertical cylinders, floor to ceiling
  bool drones = true;      // body (agent colour), arms, rotors (front pair tinted), floor shadow
  bool targets = true;     // operator targets r: wire ball, drop line to the floor
  bool references = true;  // applied references v (small solid ball) and links p–v, v–r
  bool trails = true;      // recent positions (needs observe())
  bool safety = true;      // sphere S around v, or tube capsule [p0, p1] radius S⊥, coloured by margin
  bool prediction = true;  // predicted positions of the trajectory DSM (when recorded)
  bool nav_field = false;  // navigation-field arrows on a horizontal slice for options.field_agent
  bool comm_graph = true;  // who hears whom: fresh inbox messages (live simulation), else pairs in channel range
  bool labels = false;     // agent names next to the drones
  bool hud = true;         // time, mode, violations, per-agent DSM bars (Δ/κ)
};

// Evaluates the navigation field ρ (unitless, docs/theory.md §2.5) that agent `agent` would
// follow with its applied reference at `v`; false when unavailable.
using FieldFn = std::function<bool(int agent, const Vec3& v, Vec3& rho)>;

struct SceneOptions {
  Layers layers;
  int field_agent = 0;                                        // agent whose navigation field is drawn, [0, N)
  double field_spacing = 0.25;                                // grid step of the field slice, m, [0.05, 2]
  double field_z = std::numeric_limits<double>::quiet_NaN();  // slice height, m (NaN: that agent's v.z)
  double field_arrow = 0.18;                                  // arrow length drawn for ‖ρ‖ = 1, m, (0, 1]
  FieldFn field;                                              // ρ at grid points; empty: the governor is sampled (live
      // simulation, see field_error()), else only the recorded ρ at v
  int selected = -1;                      // highlighted agent (thicker links, label), -1 none
  double drone_scale = 2.0;               // drawing scale of the drones (1 = true size: a 9 cm Crazyflie is a
                                          // few pixels in a room view), [0.5, 10]
  float hud_scale = 0.0f;                 // pixels per font unit of the HUD; 0: whole number ≈ height / 330, ≥ 1
  int hud_max_rows = 12;                  // per-agent bars shown (the lowest margins when N is larger)
  std::size_t max_graph_edges = 2000;     // communication lines drawn at most (shortest kept)
  std::size_t max_trail_segments = 3000;  // trail segments of all agents together, at most (each trail
                                          // evenly thinned to its share; the newest point kept), ≥ 1
  int field_max_points = 400;             // navigation-field arrows at most: the spacing grows for large
                                          // rooms to keep the slice at this many grid points, [4, 10000]
  std::string title;                      // first HUD line (e.g. scenario name); empty: "derg"
  // Agents whose state is not current (a DDS viewer's lost agents, docs/dds.md "The GUI as a
  // viewer"): a non-empty entry i draws agent i grey, shown where it was last heard, with this
  // label over it and in its HUD row. Empty: every agent is current.
  std::vector<std::string> lost;
};

// Recent positions of each agent, oldest first, for the trails layer.
class TrailHistory {
 public:
  // Keeps up to `capacity` points per agent (≥ 2), adding one when the agent moved ≥ min_step m.
  explicit TrailHistory(int capacity = 300, double min_step = 0.01);
  void push(const sim::StepRecord& rec);
  void clear();
  int agents() const { return static_cast<int>(rings_.size()); }
  // Points of agent i, oldest first (copies into out).
  void points(int i, std::vector<Vec3>& out) const;

 private:
  struct Ring {
    std::vector<Vec3> p;
    int head = 0;   // next slot to write
    int count = 0;  // valid points
  };
  std::vector<Ring> rings_;
  int capacity_;
  double min_step_;
};

// Colour of agent i (a fixed palette of distinguishable hues, none of them pure red/green).
Color agent_color(int i);
// Margin colour: 0 red, 0.5 yellow, 1 green (clamped).
Color margin_color(double m);
// Normalised margin of one agent in [0, 1]: Δ/κ of its governor (1 when far from constraints).
double agent_margin(const sim::SimConfig& cfg, const sim::AgentRecord& a);
// Why a stalled agent waits (docs/theory.md §14), in a few words: the margin that holds Δ near 0
// (with its DSM term), or the field terms that cancel (attraction against agent or wall repulsion,
// or the δ-boundary projection). Empty when the agent is not stalled.
std::string stall_reason(const sim::AgentRecord& a);

class SceneBuilder {
 public:
  SceneOptions options;
  TrailHistory trails;

  // Appends the record's positions to the trails.
  void observe(const sim::StepRecord& rec) { trails.push(rec); }
  // Clears trails (e.g. after a reset or a jump in time).
  void reset() { trails.clear(); }
  // Builds the scene of one record for an image of width × height pixels (HUD layout).
  // `violations_total` is shown in the HUD (e.g. Simulation::violation_count()).
  void build(const sim::SimConfig& cfg, const sim::StepRecord& rec, int width, int height, DrawList& out,
             std::uint64_t violations_total = 0) const;
  // Same, from a live simulation (before its first step the initial states are shown).
  void build(const sim::Simulation& sim, int width, int height, DrawList& out) const;
  // The default camera for the room of cfg, for an image of aspect width / height.
  static Camera default_camera(const sim::SimConfig& cfg, double aspect);

  // With a live simulation and no options.field, the navigation-field layer samples the
  // governor itself: for each grid point v it runs one governor::update of the chosen agent on
  // a scratch copy of its state with the reference moved to v (same measured state, target and
  // inbox) and draws Diagnostics::rho, the total field after projection and cap (§2.5).
  // The governor model is built once per governor configuration. Empty if that worked.
  const std::string& field_error() const { return field_error_; }

 private:
  struct FieldCache;
  void sample_governor_field(const sim::Simulation& sim, const sim::StepRecord& rec, std::vector<Vec3>& at,
                             std::vector<Vec3>& rho) const;
  mutable std::shared_ptr<FieldCache> field_cache_;
  mutable std::string field_error_;
  void build_impl(const sim::SimConfig& cfg, const sim::StepRecord& rec, const sim::Simulation* live, int width,
                  int height, DrawList& out, std::uint64_t violations_total) const;
};

// A record of the simulation's current state: sim.record() after the first step, else (time 0)
// built from the initial states, targets and governor states.
sim::StepRecord current_record(const sim::Simulation& sim);

}  // namespace derg::scene
