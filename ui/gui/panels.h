// The GUI's ImGui panels, one function and one file each (ui/gui/panel_*.cpp). A panel is a
// function of the app's state: it reads the app through its public operations, edits the
// persistent UI state it is given (UiState) and leaves requests for the app in the frame state
// (FrameState). GuiApp::draw_panels() calls them in this order.
#pragma once

#include "ui/gui/gui_app.h"
#include "ui/gui/ui_state.h"

namespace derg::gui::panels {

void menu(GuiApp& a, UiState& ui, FrameState& f);                    // menu bar: File, Lessons, View, Help
void controls(GuiApp& a, UiState& ui, FrameState& f);                // simulation, governor (live), teleop, files
void safety(GuiApp& a, UiState& ui, FrameState& f);                  // per-drone DSM bars naming the active constraint
void plots(GuiApp& a, UiState& ui, FrameState& f);                   // DSM terms, minimum separation and clearance
void phase(GuiApp& a, UiState& ui, FrameState& f);                   // phase plane of the selected drone, V ≤ Γ
void lesson(GuiApp& a, UiState& ui, FrameState& f);                  // the open lesson's text
void help(GuiApp& a, UiState& ui, FrameState& f);                    // F1 overlay
void timeline(GuiApp& a, UiState& ui, FrameState& f, int w, int h);  // history scrub (docs/history.md)
void status(GuiApp& a, UiState& ui, FrameState& f, int w, int h);    // status bar
void overlays(GuiApp& a, UiState& ui, FrameState& f);                // viewport overlays

}  // namespace derg::gui::panels
