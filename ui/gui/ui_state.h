// The GUI's UI state, kept apart from the simulation (the session) and from GuiApp's machinery
// (renderer, capture, window input): what the panels read and edit. Two parts:
//   UiState     persists across frames (settings, selection, edit fields, notices, plot history);
//   FrameState  is this frame's view of the window (framebuffer size, gamepad, wheel) and the
//               requests the panels make of the app (single steps, a screenshot, quit), which the
//               app carries out at its next point in the frame loop and then clears.
#pragma once

#include "core/governor/governor_config.h"
#include "teleop/input_events.h"
#include "ui/gui/gui_settings.h"

#include <array>
#include <deque>
#include <string>
#include <vector>

namespace derg::gui {

// Plot history: one sample per `dt` of simulated time, the last Settings::plot_seconds kept.
struct PlotHistory {
  struct Sample {
    double t = 0;          // s
    double min_sep = 0;    // smallest pair distance minus 2R, m
    double min_clear = 0;  // smallest wall clearance, m
  };
  double dt = 0.02;     // s between samples
  double next_t = 0.0;  // time of the next sample, s
  std::deque<Sample> samples;
  std::vector<std::deque<std::array<float, governor::kDsmCount + 1>>> dsm;  // per agent: terms + Δ
  std::deque<std::array<float, 2>> phase_trail;                             // recent (e, ė) of the selected drone
  int phase_trail_agent = -1;                                               // whose trail it is
  double min_sep_sampled = 1e9;  // closest pair of the samples (all pairs of a small swarm), m
};

struct UiState {
  Settings settings;                  // saved between runs (gui_settings.h)
  std::vector<int> selection;         // selected drones, first = the one the panels detail
  governor::GovernorConfig gov_edit;  // governor settings being edited in the Controls panel
  char path_buf[512] = {};            // Controls: scenario file
  char inputs_buf[512] = {};          // Controls: input file
  char shot_buf[512] = {};            // Controls: screenshot file
  char video_buf[512] = {};           // Controls: video file
  std::string notice;                 // one-line status shown at the bottom
  double notice_time = 0.0;           // s left to show it
  std::string lesson_text;            // text of the open lesson
  PlotHistory plots;
  // The span of each governor slider that make_model accepts with the other settings as they are
  // (governor::accepted_span, docs/robustness.md §2), per kSettings index, and the setting values
  // it was found for (recomputed when one changes).
  std::vector<std::array<double, 2>> slider_spans;
  std::vector<double> slider_spans_for;
};

struct FrameState {
  int fb_w = 0, fb_h = 0;    // framebuffer size, px
  teleop::GamepadState pad;  // gamepad seen this frame (status bar)
  bool wheel_used = false;   // the wheel moved a target this frame (no zoom)
  // Requests of the panels, carried out and cleared by the app.
  int step_requests = 0;           // single steps asked while paused
  std::string screenshot_request;  // write a screenshot of this frame here
  bool quit = false;               // quit after this frame
};

}  // namespace derg::gui
