// The "DSM types compared" lesson: four copies of one scenario run side by side in a 2 × 2 grid,
// each with its own DSM type (traditional Lyapunov §3.2, optimally aligned Lyapunov §3.3,
// trajectory prediction §3.5, invariant polygons §3.4 of docs/theory.md), stepped together and
// sent the same operator commands, so the same target drag reaches all four at once. Each copy is
// a scenario::Session (script, gate and commands applied as GuiApp's own session applies them);
// GuiApp's session is one copy, this class owns the other three and measures each copy's arrival
// time after a target change.
#pragma once

#include "core/governor/governor_config.h"
#include "core/scenario/inputs.h"
#include "core/scenario/scenario.h"
#include "core/scenario/session.h"
#include "core/scene/scene_builder.h"
#include "core/sim/simulation.h"

#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <string>

namespace derg::gui {

class DsmCompare {
 public:
  static constexpr int kViews = 4;  // one view per DSM type, in DsmType order
  static constexpr int kCols = 2;   // views in a kCols × (kViews / kCols) grid, row by row
  static constexpr int kRows = kViews / kCols;
  // Size and top-left corner (px, y down) of view k in a w × h window.
  static int view_w(int w) { return std::max(1, w / kCols); }
  static int view_h(int h) { return std::max(1, h / kRows); }
  static int view_x(int k, int w) { return (k % kCols) * view_w(w); }
  static int view_y(int k, int h) { return (k / kCols) * view_h(h); }

  // Copies of `sc` (with main's present configuration and script gate) with the DSM types
  // other than main's (main is owned by the caller). Null and `err` if a copy cannot be built.
  static std::unique_ptr<DsmCompare> create(const scenario::Scenario& sc, scenario::Session& main, Error& err);

  // The simulation of view k (0 = the caller's). Views are ordered by DSM type.
  sim::Simulation& sim(int k);
  const sim::Simulation& sim(int k) const;
  governor::DsmType dsm(int k) const { return dsm_[static_cast<std::size_t>(k)]; }
  scene::SceneBuilder& builder(int k) { return builders_[static_cast<std::size_t>(k)]; }

  // Mirrors an operator command given to the main simulation onto the copies (a change of the
  // DSM type itself is not mirrored: each copy keeps its own).
  void command(const scenario::TargetCommand& c);
  // Mirrors the script gate of the main session onto the copies.
  void set_script(bool on);
  // Steps the copies' sessions once (after the main one stepped).
  void step_copies();
  // Watches arrival of every copy (call after each step, main included).
  void observe();
  void reset();  // the copies back to time 0 (the caller resets the main one)

  // Arrival after the latest target change of view k: the time from the change until every
  // drone is within `tolerance` of its target; none while still on the way.
  std::optional<double> arrival(int k) const { return track_[static_cast<std::size_t>(k)].arrival; }
  double since_change(int k) const;  // s since the latest target change of view k
  double tolerance = 0.05;           // m

 private:
  explicit DsmCompare(scenario::Session& main) : main_(&main) {}
  struct Track {
    std::vector<Vec3> r;            // targets at the latest change
    double t_change = 0.0;          // s
    std::optional<double> arrival;  // s after t_change
    bool changed = false;           // a change was seen
  };
  scenario::Session* main_;
  std::array<governor::DsmType, kViews> dsm_{};
  int main_view_ = 0;                                              // the view the caller's sim shows
  std::array<std::unique_ptr<scenario::Session>, kViews> copies_;  // null at main_view_
  std::array<scene::SceneBuilder, kViews> builders_;
  std::array<Track, kViews> track_;
};

}  // namespace derg::gui
