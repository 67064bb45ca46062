// `derg gui --dds` (viewer_app.h, docs/dds.md "The GUI as a viewer").
#include "ui/gui/viewer_app.h"

#include "core/scenario/loader.h"
#include "ui/gui/imgui_input.h"
#include "ui/render/egl_context.h"
#include "ui/render/gl_common.h"
#include "ui/render/gl_renderer.h"
#include "ui/render/png_writer.h"

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

namespace derg::gui {

namespace {

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

// What the panel says an agent is doing.
std::string agent_state_text(const dds::ViewedAgent& a) {
  if (!a.heard) return "not heard";
  if (a.lost) return "LOST";
  if (a.rec.motors_off) return "motors off";
  if (a.rec.landed) return "landed";
  return "live";
}

}  // namespace

ViewerApp::ViewerApp() : viewer_(std::make_unique<dds::SwarmViewer>()) {}

ViewerApp::~ViewerApp() {
  if (imgui_) {
    ImGui::SetCurrentContext(imgui_);
    if (imgui_backend_) ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext(imgui_);
  }
}

Error ViewerApp::init(const ViewerAppOptions& opt) {
  opt_ = opt;
  Error le;
  scenario_ = opt.scenario.empty() ? scenario::load_default_scenario(le) : scenario::load_scenario(opt.scenario, le);
  if (!le.ok()) return Error{le.str()};
  if (Error e = viewer_->open(scenario_, opt.dds)) return Error{"DDS viewer: " + e.message};
  const std::size_t n = scenario_.sim.agents.size();
  sent_.assign(n, Vec3::Zero());
  pending_.assign(n, 0);

  const double ui = std::clamp(opt_.ui_scale, 0.5, 4.0);
  IMGUI_CHECKVERSION();
  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the viewer keeps no window layout: its panels are placed each frame
  io.ConfigFlags &= ~(ImGuiConfigFlags_NavEnableGamepad | ImGuiConfigFlags_NavEnableKeyboard);
  io.BackendPlatformName = "derg";
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 4.0f;
  style.Colors[ImGuiCol_WindowBg].w = 0.88f;
  style.ScaleAllSizes(static_cast<float>(ui));
  io.FontGlobalScale = static_cast<float>(ui);
  if (!ImGui_ImplOpenGL3_Init("#version 330")) {
    return Error{"the ImGui OpenGL3 backend failed to initialise (needs OpenGL 3.3)"};
  }
  imgui_backend_ = true;
  renderer_ = std::make_unique<ui::GlRenderer>();
  if (const Error e = renderer_->init()) return Error{"3-D renderer: " + e.message};
  builder_.options.title = "derg DDS viewer: " + scenario_.name;
  builder_.options.lost.assign(n, std::string());
  builder_.options.layers.comm_graph = false;  // who hears whom is inside each agent, not published
  return {};
}

void ViewerApp::shutdown() { renderer_.reset(); }

Error ViewerApp::screenshot(const std::string& path) {
  if (fb_w_ <= 0 || fb_h_ <= 0) return Error{"nothing drawn yet"};
  pixels_.resize(static_cast<std::size_t>(fb_w_) * static_cast<std::size_t>(fb_h_) * 3);
  ui::read_drawn_framebuffer_rgb(fb_w_, fb_h_, pixels_.data());
  return ui::write_png(path, fb_w_, fb_h_, pixels_.data());
}

bool ViewerApp::panel_rect(const char* window_name, float& x, float& y, float& w, float& h) const {
  ImGui::SetCurrentContext(imgui_);
  ImGuiWindow* win = ImGui::FindWindowByName(window_name);
  if (!win || !win->WasActive) return false;
  x = win->Pos.x;
  y = win->Pos.y;
  w = win->Size.x;
  h = win->Size.y;
  return true;
}

std::string ViewerApp::status_line() const {
  const dds::SwarmViewer& v = *viewer_;
  std::string s = "DDS viewer, domain " + std::to_string(v.domain()) + ", ";
  s += v.run() ? "run " + std::to_string(v.run()) : std::string("no swarm heard yet");
  int heard = 0;
  for (int i = 0; i < v.num_agents(); ++i) heard += v.agent(i).heard ? 1 : 0;
  s += ": " + std::to_string(v.fresh()) + " of " + std::to_string(v.num_agents()) + " agents live";
  if (heard < v.num_agents()) s += ", " + std::to_string(v.num_agents() - heard) + " not heard";
  const std::vector<int> lost = v.lost();
  for (int i : lost) s += ", agent " + std::to_string(i) + " LOST (no state for " + fmt("%.1f", v.agent(i).age) + " s)";
  return s;
}

void ViewerApp::teleop_frame(const teleop::InputEvents& ev, int w, int h) {
  const int n = viewer_->num_agents();
  std::vector<Vec3> bodies(static_cast<std::size_t>(n)), targets(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const dds::ViewedAgent& a = viewer_->agent(i);
    // A target sent and not yet reported back is shown (and dragged on) as sent.
    if (pending_[u] && (a.rec.r - sent_[u]).norm() < 1e-9) pending_[u] = 0;
    bodies[u] = a.rec.p;
    targets[u] = pending_[u] ? sent_[u] : a.rec.r;
  }
  teleop::MouseTeleop::View view;
  view.cam = &camera_;
  view.width = w;
  view.height = h;
  view.bodies = bodies;
  view.targets = targets;
  view.mouse_free = !ImGui::GetIO().WantCaptureMouse;
  const teleop::MouseTeleop::Output out = mouse_.update(ev, view, selection_);
  for (const auto& [i, r] : out.targets) {
    if (const Error e = viewer_->set_target(i, r)) {
      notice_ = e.message;
      notice_time_ = 4.0;
      continue;
    }
    sent_[static_cast<std::size_t>(i)] = r;
    pending_[static_cast<std::size_t>(i)] = 1;
    if (viewer_->agent(i).lost) {
      notice_ = "agent " + std::to_string(i) + " is lost: nothing reads its target";
      notice_time_ = 4.0;
    }
  }
  camera_drag_.update(camera_, ev, !ImGui::GetIO().WantCaptureMouse, out.wheel_used, h);
}

void ViewerApp::draw_panels(int w, int h) {
  const dds::SwarmViewer& v = *viewer_;
  const float pw = 430.0f * static_cast<float>(std::clamp(opt_.ui_scale, 0.5, 4.0));
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(w) - pw - 10.0f, 10.0f), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(pw, 0.0f), ImGuiCond_Always);
  if (ImGui::Begin("Swarm over DDS", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize)) {
    ImGui::Text("domain %d, %s", v.domain(),
                v.run() ? ("run " + std::to_string(v.run())).c_str() : "no swarm heard yet");
    ImGui::Text("lost after %.2f s without a state", v.stale_after());
    if (ImGui::BeginTable("agents", 5, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
      ImGui::TableSetupColumn("agent");
      ImGui::TableSetupColumn("state");
      ImGui::TableSetupColumn("age, s");
      ImGui::TableSetupColumn("step");
      ImGui::TableSetupColumn("margin (active)");
      ImGui::TableHeadersRow();
      for (int i = 0; i < v.num_agents(); ++i) {
        const dds::ViewedAgent& a = v.agent(i);
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(scenario_.sim.agents[static_cast<std::size_t>(i)].name.empty()
                                   ? std::to_string(i).c_str()
                                   : scenario_.sim.agents[static_cast<std::size_t>(i)].name.c_str());
        ImGui::TableNextColumn();
        const std::string st = agent_state_text(a);
        if (a.lost) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.35f, 1.0f), "%s", st.c_str());
        else ImGui::TextUnformatted(st.c_str());
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(a.heard ? fmt("%.2f", a.age).c_str() : "-");
        ImGui::TableNextColumn();
        ImGui::Text("%llu", static_cast<unsigned long long>(a.step));
        ImGui::TableNextColumn();
        const double m = scene::agent_margin(scenario_.sim, a.rec);
        std::string act = fmt("%.2f", m);
        if (a.rec.gov.active >= 0 && a.rec.gov.active < governor::kDsmCount && m < 0.999)
          act += std::string(" (") + governor::kDsmNames[static_cast<std::size_t>(a.rec.gov.active)] + ")";
        ImGui::TextUnformatted(a.heard ? act.c_str() : "-");
      }
      ImGui::EndTable();
    }
    const dds::Rejected& rj = v.rejected();
    ImGui::Text("targets sent %llu", static_cast<unsigned long long>(v.targets_sent()));
    ImGui::Text("samples refused: other run %llu, unknown sender %llu,", static_cast<unsigned long long>(rj.other_run),
                static_cast<unsigned long long>(rj.unknown_sender));
    ImGui::Text("  malformed %llu, older step %llu", static_cast<unsigned long long>(rj.malformed),
                static_cast<unsigned long long>(rj.wrong_step));
    ImGui::Separator();
    ImGui::TextWrapped(
        "Drag a drone or its target to publish a new target (free-running agents take it at their "
        "next step). Right drag orbits, the wheel zooms.");
    ImGui::Separator();
    ImGui::TextDisabled("Not in viewer mode (docs/dds.md \"The GUI as a viewer\"):");
    ImGui::TextWrapped("- timeline and scrubbing: no simulation runs here, the agents keep their own history");
    ImGui::TextWrapped(
        "- governor settings: each agent runs its own governor; an edit would have to reach every "
        "agent between two exchanges, which the protocol does not carry");
    ImGui::TextWrapped(
        "- take-off, land, stop, lessons, scenario and input files: the swarm belongs to the derg "
        "swarm that started it; closing this window leaves it flying");
  }
  ImGui::End();

  // Status bar.
  const float bar_h = ImGui::GetFrameHeight() + 6.0f;
  ImGui::SetNextWindowPos(ImVec2(0.0f, static_cast<float>(h) - bar_h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(w), bar_h), ImGuiCond_Always);
  if (ImGui::Begin("Status", nullptr,
                   ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings)) {
    const std::string s = status_line();
    if (!v.lost().empty()) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.35f, 1.0f), "%s", s.c_str());
    else ImGui::TextUnformatted(s.c_str());
    if (notice_time_ > 0.0) {
      ImGui::SameLine();
      ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "   %s", notice_.c_str());
    }
  }
  ImGui::End();
}

FrameResult ViewerApp::frame(const teleop::InputEvents& ev_in, int fb_w, int fb_h) {
  FrameResult res;
  ImGui::SetCurrentContext(imgui_);
  fb_w = std::max(fb_w, 1);
  fb_h = std::max(fb_h, 1);
  fb_w_ = fb_w;
  fb_h_ = fb_h;
  if (!camera_framed_) {
    camera_ = scene::SceneBuilder::default_camera(scenario_.sim, static_cast<double>(fb_w) / fb_h);
    camera_framed_ = true;
  }
  const double dt = std::clamp(ev_in.dt, 0.0, 0.25);
  viewer_->poll();

  feed_imgui_input(ev_in, fb_w, fb_h, dt);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  if (!ImGui::GetIO().WantCaptureKeyboard && ev_in.pressed(teleop::kKey0)) camera_framed_ = false;
  teleop_frame(ev_in, fb_w, fb_h);

  // The scene: every agent's newest state; a lost one grey where it was last heard.
  sim::StepRecord rec = viewer_->record();
  for (int i = 0; i < viewer_->num_agents(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    const dds::ViewedAgent& a = viewer_->agent(i);
    builder_.options.lost[u] = a.lost     ? "lost " + fmt("%.1f s", a.age)
                               : !a.heard ? std::string("not heard")
                                          : std::string();
    if (pending_[u]) rec.agents[u].r = sent_[u];
  }
  if (rec.step != observed_step_) {
    builder_.observe(rec);
    observed_step_ = rec.step;
  }
  builder_.options.selected = selection_.empty() ? -1 : selection_.front();
  builder_.build(scenario_.sim, rec, fb_w, fb_h, list_, 0);
  renderer_->render(list_, camera_, fb_w, fb_h);

  draw_panels(fb_w, fb_h);
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  notice_time_ = std::max(0.0, notice_time_ - dt);
  return res;
}

}  // namespace derg::gui
