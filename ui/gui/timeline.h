// The GUI's timeline (docs/history.md): the session's history ring, which instant is shown, and a
// view simulation holding that instant's restored state, so the scene builder and the panels
// draw every layer (DSM bars, field, tubes, communication graph, phase plane) as it was.
// Resuming restores the session itself to the instant shown and drops the newer entries.
// No ImGui here: panel_timeline.cpp draws the slider and maps the keys.
#pragma once

#include "core/scenario/history.h"
#include "core/scenario/session.h"
#include "core/scene/scene_builder.h"
#include "core/sim/simulation.h"

#include <cstddef>
#include <memory>
#include <string>

namespace derg::gui {

class Timeline {
 public:
  // A new, empty history for the session's scenario (its control and log rates), holding the
  // session's present instant (time 0 after a load or reset). An error naming the field when cfg
  // is invalid (history.h), the timeline then without history.
  Error reset(const scenario::Session& s, const scenario::HistoryConfig& cfg, double log_rate);
  // After each live step: a snapshot every history period (nothing while scrubbing).
  void observe(const scenario::Session& s);

  // Scrubbing: an instant of the past is shown instead of the live simulation.
  bool scrubbing() const { return shown_ >= 0; }
  // Starts scrubbing at the present instant (captured now, so the newest entry is the present).
  void open(const scenario::Session& s);
  // Shows entry k (clamped to the entries kept); `trails` is rebuilt as it was at that instant.
  void show(std::size_t k, scene::TrailHistory& trails);
  // One entry forward or back (d = ±1, ...), clamped.
  void step(int d, scene::TrailHistory& trails);
  std::size_t shown() const { return shown_ < 0 ? (hist_ ? hist_->size() - 1 : 0) : static_cast<std::size_t>(shown_); }
  // Restores the session to the instant shown and drops the newer entries (session.h: the
  // commands recorded after it are discarded); scrubbing ends. An error if refused; `warning`
  // as Session::restore's.
  Error resume(scenario::Session& s, std::string& warning);

  // The simulation to draw: the restored view while scrubbing, else `live`.
  const sim::Simulation& view(const sim::Simulation& live) const { return scrubbing() && view_ ? *view_ : live; }
  const scenario::History* history() const { return hist_.get(); }

 private:
  std::unique_ptr<scenario::History> hist_;
  std::unique_ptr<sim::Simulation> view_;  // a simulation of the same configuration, restored to the instant shown
  long shown_ = -1;                        // entry shown, −1: live
  std::string error_;
};

}  // namespace derg::gui
