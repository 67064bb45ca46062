// GuiApp: see gui_app.h. Panels are in panel_*.cpp (panels.h), lessons in lessons.cpp.
#include "ui/gui/gui_app.h"
#include "ui/gui/imgui_input.h"
#include "ui/gui/panels.h"

#include "core/governor/governor_settings.h"
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "ui/gui/lessons.h"
#include "ui/gui/timeline.h"
#include "ui/render/egl_context.h"
#include "ui/render/gl_common.h"
#include "ui/render/gl_renderer.h"
#include "ui/render/png_writer.h"
#include "ui/render/video_pipe.h"

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace derg::gui {

using teleop::InputEvents;

// [SECTION] setup

GuiApp::GuiApp() : timeline_(std::make_unique<Timeline>()) {}

GuiApp::~GuiApp() {
  stop_video();
  if (imgui_) {
    ImGui::SetCurrentContext(imgui_);
    if (imgui_backend_) ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext(imgui_);
  }
}

std::string GuiApp::config_path(const char* file) const {
  const std::string dir = opt_.config_dir.empty() ? default_config_dir() : opt_.config_dir;
  return dir.empty() ? std::string() : dir + "/" + file;
}

Error GuiApp::init(const GuiOptions& opt) {
  opt_ = opt;
  const double ui = std::clamp(opt_.ui_scale, 0.5, 4.0);

  // The simulation shares the machine with the GL rasteriser (software GL uses threads) and
  // the UI: unless OMP_NUM_THREADS says otherwise, it gets half the cores. Results do not
  // depend on the thread count, so replays still match `derg run`.
  if (!std::getenv("OMP_NUM_THREADS")) omp_set_num_threads(std::max(1, omp_get_num_procs() / 2));

  // Settings first: they choose layers, panels, speed and the gamepad mapping.
  if (opt_.persist) {
    if (const Error e = ui_.settings.load(config_path("gui.yaml"))) notify(e.message + " (defaults used)", 6.0);
    ini_path_ = config_path("imgui.ini");
    if (!ini_path_.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(std::filesystem::path(ini_path_).parent_path(), ec);
    }
  }

  // ImGui with the OpenGL3 backend only: input comes from InputEvents (feed_imgui_input), so the
  // same code runs in a GLFW window and offscreen. Gamepad navigation stays off: the gamepad
  // flies the drones.
  IMGUI_CHECKVERSION();
  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = opt_.persist && !ini_path_.empty() ? ini_path_.c_str() : nullptr;
  io.ConfigFlags &= ~(ImGuiConfigFlags_NavEnableGamepad | ImGuiConfigFlags_NavEnableKeyboard);
  io.BackendPlatformName = "derg";
  io.KeyMap[ImGuiKey_Tab] = teleop::kKeyTab;
  io.KeyMap[ImGuiKey_LeftArrow] = teleop::kKeyLeft;
  io.KeyMap[ImGuiKey_RightArrow] = teleop::kKeyRight;
  io.KeyMap[ImGuiKey_UpArrow] = teleop::kKeyUp;
  io.KeyMap[ImGuiKey_DownArrow] = teleop::kKeyDown;
  io.KeyMap[ImGuiKey_PageUp] = teleop::kKeyPageUp;
  io.KeyMap[ImGuiKey_PageDown] = teleop::kKeyPageDown;
  io.KeyMap[ImGuiKey_Home] = teleop::kKeyHome;
  io.KeyMap[ImGuiKey_End] = teleop::kKeyEnd;
  io.KeyMap[ImGuiKey_Insert] = teleop::kKeyInsert;
  io.KeyMap[ImGuiKey_Delete] = teleop::kKeyDelete;
  io.KeyMap[ImGuiKey_Backspace] = teleop::kKeyBackspace;
  io.KeyMap[ImGuiKey_Space] = teleop::kKeySpace;
  io.KeyMap[ImGuiKey_Enter] = teleop::kKeyEnter;
  io.KeyMap[ImGuiKey_Escape] = teleop::kKeyEscape;
  io.KeyMap[ImGuiKey_KeyPadEnter] = teleop::kKeyKpEnter;
  io.KeyMap[ImGuiKey_A] = teleop::kKeyA;
  io.KeyMap[ImGuiKey_C] = teleop::kKeyC;
  io.KeyMap[ImGuiKey_V] = teleop::kKeyV;
  io.KeyMap[ImGuiKey_X] = teleop::kKeyX;
  io.KeyMap[ImGuiKey_Y] = teleop::kKeyY;
  io.KeyMap[ImGuiKey_Z] = teleop::kKeyZ;
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 4.0f;
  style.FrameRounding = 3.0f;
  style.Colors[ImGuiCol_WindowBg].w = 0.88f;
  style.ScaleAllSizes(static_cast<float>(ui));
  io.FontGlobalScale = static_cast<float>(ui);
  if (!ImGui_ImplOpenGL3_Init("#version 330")) {
    return Error{"the ImGui OpenGL3 backend failed to initialise (needs OpenGL 3.3)"};
  }
  imgui_backend_ = true;

  // The shared 3-D renderer.
  renderer_ = std::make_unique<ui::GlRenderer>();
  if (const Error e = renderer_->init()) {
    return Error{"3-D renderer: " + e.message};
  }

  // Gamepad mapping: command line, settings, assets/gamepad.yaml, built-in defaults.
  std::string mapping = opt_.gamepad_mapping.empty() ? ui_.settings.gamepad_mapping : opt_.gamepad_mapping;
  if (mapping.empty()) {
    const std::string a = find_asset("gamepad.yaml");
    if (!a.empty()) mapping = a;
  }
  if (!mapping.empty()) {
    teleop::GamepadMapping m;
    if (const Error e = teleop::load_gamepad_mapping(mapping, m))
      notify(e.message + " (built-in gamepad mapping used)", 6.0);
    else operator_.set_mapping(m);
  }

  // Event script (test hook).
  if (!opt_.script.empty()) {
    if (Error e = teleop::load_event_script(opt_.script, script_)) return e;
    have_script_ = true;
  }

  // Scenario.
  if (Error e = open_scenario(opt_.scenario)) return e;
  if (opt_.lesson >= 0)
    if (Error e = open_lesson(opt_.lesson)) return e;
  std::snprintf(ui_.path_buf, sizeof ui_.path_buf, "%s",
                opt_.scenario.empty() ? "scenario.yaml" : opt_.scenario.c_str());
  std::snprintf(ui_.inputs_buf, sizeof ui_.inputs_buf, "inputs.csv");
  std::snprintf(ui_.shot_buf, sizeof ui_.shot_buf, "derg-screenshot.png");
  std::snprintf(ui_.video_buf, sizeof ui_.video_buf, "derg-video.mp4");
  last_frame_time_ = std::chrono::steady_clock::now();
  return {};
}

void GuiApp::shutdown() {
  stop_video();
  release_view_targets();
  if (opt_.persist) {
    ui_.settings.cam_yaw = camera_.yaw;
    ui_.settings.cam_pitch = camera_.pitch;
    ui_.settings.cam_distance = camera_.distance;
    const std::string p = config_path("gui.yaml");
    if (!p.empty()) (void)ui_.settings.save(p);  // at shutdown: nowhere left to show a failure
    if (imgui_ && !ini_path_.empty()) {
      ImGui::SetCurrentContext(imgui_);
      ImGui::SaveIniSettingsToDisk(ini_path_.c_str());
    }
  }
}

Error GuiApp::open_scenario(const std::string& path) {
  Error le;
  scenario::Scenario sc = path.empty() ? scenario::load_default_scenario(le) : scenario::load_scenario(path, le);
  if (!le.ok()) {
    return Error{le.str()};
  }
  Error serr;
  std::unique_ptr<scenario::Session> s = scenario::Session::create(sc, {}, serr);
  if (!s) {
    return Error{(path.empty() ? std::string(scenario::kDefaultScenarioName) : path) + ": " + serr.message};
  }
  // The script stays off across a load: the new recording starts with `0,script,off`.
  const bool script_on = !session_ || session_->script_on();
  end_compare();
  scenario_ = std::move(sc);
  session_ = std::move(s);
  if (!script_on) session_->set_script(false);
  scenario_path_ = path;
  lesson_ = -1;
  ui_.lesson_text.clear();
  if (!path.empty()) ui_.settings.last_scenario = path;
  after_load();
  return {};
}

Error GuiApp::open_lesson(int index) {
  const auto& ls = lessons();
  if (index < 0 || index >= static_cast<int>(ls.size())) {
    return Error{"no lesson " + std::to_string(index)};
  }
  const std::string file =
      *ls[index].file ? find_asset(std::string("scenarios/lessons/") + ls[index].file) : std::string();
  if (*ls[index].file && file.empty()) {
    return Error{std::string("lesson scenario assets/scenarios/lessons/") + ls[index].file + " not found"};
  }
  if (Error e = open_scenario(file)) return e;
  lesson_ = index;
  ui_.lesson_text = ls[index].text;
  ui_.settings.show_lesson = true;
  if (ls[index].governor_off) set_governor(simulation().config().governor, false);
  if (ls[index].compare_dsm) {
    Error e;
    dsm_compare_ = DsmCompare::create(scenario_, *session_, e);
    if (!dsm_compare_) return Error{"DSM comparison: " + e.message};
    // The four views need the window: the side panels are hidden while the lesson is open.
    panels_before_compare_ = {ui_.settings.show_controls, ui_.settings.show_safety, ui_.settings.show_plots,
                              ui_.settings.show_phase};
    ui_.settings.show_controls = ui_.settings.show_safety = ui_.settings.show_plots = ui_.settings.show_phase = false;
    camera_framed_ = false;
  }
  return {};
}

Error GuiApp::apply_lesson_step(int k) {
  if (lesson_ < 0) return Error{"no lesson open"};
  const Lesson& l = lessons()[static_cast<std::size_t>(lesson_)];
  if (k < 0 || k >= static_cast<int>(l.steps.size()))
    return Error{std::string("lesson '") + l.title + "' has no step " + std::to_string(k)};
  governor::GovernorConfig g = simulation().config().governor;
  l.steps[static_cast<std::size_t>(k)].apply(g);
  set_governor(g, true);  // recorded, as a change in the governor panel
  reset();                // the whole run with it; reset keeps the governor settings
  paused_ = false;
  return {};
}

void GuiApp::end_compare() {
  if (!dsm_compare_) return;
  dsm_compare_.reset();
  ui_.settings.show_controls = panels_before_compare_[0];
  ui_.settings.show_safety = panels_before_compare_[1];
  ui_.settings.show_plots = panels_before_compare_[2];
  ui_.settings.show_phase = panels_before_compare_[3];
}

void GuiApp::after_load() {
  ui_.selection.clear();
  if (simulation().num_agents() > 0) ui_.selection = {0};
  estop_ = false;
  accum_ = 0.0;
  ui_.plots.min_sep_sampled = 1e9;
  ui_.plots.samples.clear();
  ui_.plots.dsm.assign(static_cast<std::size_t>(simulation().num_agents()), {});
  ui_.plots.next_t = 0.0;
  ui_.plots.phase_trail.clear();
  builder_.reset();
  camera_framed_ = false;
  timeline_reset();
}

void GuiApp::reset() {
  session_->reset();
  if (dsm_compare_) dsm_compare_->reset();
  after_load();
  notify("reset: time 0, recording restarted", 3.0);
}

void GuiApp::select(std::vector<int> agents) {
  std::sort(agents.begin(), agents.end());
  agents.erase(std::unique(agents.begin(), agents.end()), agents.end());
  agents.erase(
      std::remove_if(agents.begin(), agents.end(), [&](int a) { return a < 0 || a >= simulation().num_agents(); }),
      agents.end());
  ui_.selection = std::move(agents);
}

Error GuiApp::save_inputs(const std::string& path) const {
  scenario::InputRecorder rec;
  Error e = rec.open(path);
  for (const auto& c : session_->recorded())
    if (!e) e = rec.record(c);
  if (!e) e = rec.close();
  return e;
}

Error GuiApp::save_scenario(const std::string& path) const {
  // The scenario is written as its source text with the governor section replaced by every
  // governor setting in force (the GUI's choices included), at full precision.
  std::string text;
  if (scenario_path_.empty()) {
    text = std::string(scenario::default_scenario_text());
  } else {
    std::ifstream f(scenario_path_);
    if (!f) {
      return Error{scenario_path_ + ": cannot read the scenario to save it"};
    }
    std::stringstream ss;
    ss << f.rdbuf();
    text = ss.str();
  }
  const sim::SimConfig& cfg = simulation().config();
  std::ostringstream gov;
  gov.precision(17);
  gov << "governor:\n";
  for (const governor::Setting& st : governor::kSettings) {
    gov << "  " << st.name << ": ";
    if (st.kind == governor::SettingKind::Switch) gov << (cfg.use_governor ? "true" : "false");
    else if (st.kind == governor::SettingKind::Number) gov << st.get(cfg.governor);
    else gov << governor::setting_value_text(st, st.get(cfg.governor));
    gov << "\n";
  }
  // Replace the top-level `governor:` block (up to the next top-level key) or append one.
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  bool in_gov = false, replaced = false;
  while (std::getline(in, line)) {
    const bool top = !line.empty() && line[0] != ' ' && line[0] != '#' && line[0] != '\t';
    if (top && line.rfind("governor:", 0) == 0) {
      out << gov.str();
      in_gov = true;
      replaced = true;
      continue;
    }
    if (in_gov && top) in_gov = false;
    if (!in_gov) out << line << "\n";
  }
  if (!replaced) out << "\n" << gov.str();
  // Check that what is written loads.
  Error le;
  scenario::load_scenario_from_string(out.str(), path, le,
                                      std::filesystem::path(scenario_path_).parent_path().string());
  if (!le.ok()) {
    return Error{"the saved scenario would not load: " + le.str()};
  }
  std::ofstream f(path);
  if (!f) {
    return Error{path + ": cannot write the scenario"};
  }
  f << out.str();
  if (!f) return Error{path + ": writing the scenario failed"};
  return {};
}

const ImDrawData* GuiApp::draw_data() const {
  ImGui::SetCurrentContext(imgui_);
  return ImGui::GetDrawData();
}

bool GuiApp::panel_rect(const char* window_name, float& x, float& y, float& w, float& h) const {
  ImGui::SetCurrentContext(imgui_);
  ImGuiWindow* win = ImGui::FindWindowByName(window_name);
  if (!win) return false;
  x = win->Pos.x;
  y = win->Pos.y;
  w = win->Size.x;
  h = win->Size.y;
  return win->WasActive || win->Active;
}

// [SECTION] input

void GuiApp::apply_script(InputEvents& ev, int w, int h) {
  using K = teleop::ScriptAction::Kind;
  InputEvents& s = script_state_;
  s.presses.clear();
  s.wheel = 0.0;
  s.chars.clear();
  // Keys pressed with `key` last frame are released now.
  for (int k = 0; k < teleop::kKeyCount; ++k)
    if (s.keys_down.test(static_cast<std::size_t>(k)) && k >= 0 && held_keys_.count(k) == 0)
      s.keys_down.reset(static_cast<std::size_t>(k));
  while (script_pos_ < script_.actions.size() && script_.actions[script_pos_].frame <= frame_) {
    const auto& a = script_.actions[script_pos_++];
    switch (a.kind) {
      case K::Move:
        s.mouse_x = a.x;
        s.mouse_y = a.y;
        break;
      case K::MoveWorld: {
        scene::Vec2 px;
        if (camera_.project(a.world, w, h, px)) {
          s.mouse_x = px.x();
          s.mouse_y = px.y();
        }
        break;
      }
      case K::Down:
        s.mouse_down[static_cast<std::size_t>(a.button)] = true;
        break;
      case K::Up:
        s.mouse_down[static_cast<std::size_t>(a.button)] = false;
        break;
      case K::Key:
        s.presses.push_back({a.key, false});
        s.keys_down.set(static_cast<std::size_t>(a.key));
        break;
      case K::Hold:
        s.presses.push_back({a.key, false});
        s.keys_down.set(static_cast<std::size_t>(a.key));
        held_keys_.insert(a.key);
        break;
      case K::Release:
        s.keys_down.reset(static_cast<std::size_t>(a.key));
        held_keys_.erase(a.key);
        break;
      case K::Shift:
        s.shift = a.on;
        break;
      case K::Ctrl:
        s.ctrl = a.on;
        break;
      case K::Wheel:
        s.wheel += a.amount;
        break;
      case K::Screenshot:
        pending_shots_.push_back(a.path);
        break;
      case K::Quit:
        fs_.quit = true;
        break;
    }
  }
  // The script replaces mouse and keyboard; the real gamepad and close button still count.
  ev.mouse_x = s.mouse_x;
  ev.mouse_y = s.mouse_y;
  ev.mouse_down = s.mouse_down;
  ev.wheel = s.wheel;
  ev.keys_down = s.keys_down;
  ev.presses = s.presses;
  ev.chars.clear();
  ev.shift = s.shift;
  ev.ctrl = s.ctrl;
  ev.alt = ev.super = false;
}

void GuiApp::global_keys(const InputEvents& ev) {
  using namespace teleop;
  if (ev.ctrl) {
    if (ev.pressed(kKeyP)) fs_.screenshot_request = ui_.shot_buf;
    if (ev.pressed(kKeyA)) {
      std::vector<int> all(static_cast<std::size_t>(simulation().num_agents()));
      for (int i = 0; i < simulation().num_agents(); ++i) all[static_cast<std::size_t>(i)] = i;
      select(all);
    }
    return;
  }
  // Left/Right/Home/End/Space on the timeline while it shows the past (gui_timeline.cpp).
  const bool timeline = timeline_keys(ev);
  if (!timeline && ev.pressed(kKeySpace)) paused_ = !paused_;
  if (!timeline && (ev.pressed(kKeyRight) ||
                    (ev.presses.size() && ev.presses.back().key == kKeyRight && ev.presses.back().repeat))) {
    paused_ = true;
    ++fs_.step_requests;
  }
  if (ev.pressed(kKeyEqual) || ev.pressed(kKeyKpAdd)) ui_.settings.speed = std::min(16.0, ui_.settings.speed * 2.0);
  if (ev.pressed(kKeyMinus) || ev.pressed(kKeyKpSubtract))
    ui_.settings.speed = std::max(1.0 / 16.0, ui_.settings.speed / 2.0);
  if (ev.pressed(kKeyF1)) ui_.settings.show_help = !ui_.settings.show_help;
  if (ev.pressed(kKeyBackspace)) reset();
  if (ev.pressed(kKeyG)) {
    set_governor(simulation().config().governor, !simulation().config().use_governor);
    notify(simulation().config().use_governor ? "governor ON"
                                              : "governor OFF: direct mode, the drones fly straight at the targets",
           4.0);
  }
  if (ev.pressed(kKeyEscape)) select({});
  if (ev.pressed(kKeyF9)) {
    if (video_) stop_video();
    else {
      if (const Error e = start_video(ui_.video_buf, fs_.fb_w, fs_.fb_h)) {
        notify(e.message, 5.0);
      }
    }
  }
  if (ev.pressed(kKey1)) set_camera_preset(1, fs_.fb_w, fs_.fb_h);
  if (ev.pressed(kKey2)) set_camera_preset(2, fs_.fb_w, fs_.fb_h);
  if (ev.pressed(kKey3)) set_camera_preset(3, fs_.fb_w, fs_.fb_h);
  if (ev.pressed(kKey0)) set_camera_preset(0, fs_.fb_w, fs_.fb_h);
}

void GuiApp::set_camera_preset(int which, int w, int h) {
  const auto& room = simulation().config().world.room;
  const Vec3 c = room.centre();
  const double extent = room.size().maxCoeff();
  const int vw = dsm_compare_ ? DsmCompare::view_w(w) : w;  // one view of the comparison
  const int vh = dsm_compare_ ? DsmCompare::view_h(h) : h;
  const double aspect = h > 0 ? static_cast<double>(vw) / vh : 1.6;
  switch (which) {
    case 1:
      camera_ = scene::Camera::top(c, extent);
      break;
    case 2:
      camera_ = scene::Camera::front(c, extent);
      break;
    case 3:
      camera_ = scene::Camera::side(c, extent);
      break;
    default:
      camera_ = scene::SceneBuilder::default_camera(simulation().config(), aspect);
      break;
  }
}

// [SECTION] teleop

void GuiApp::set_target(int agent, const Vec3& r) {
  scenario::TargetCommand c;
  c.agent = agent;
  c.r = r;
  command(c);
}

bool GuiApp::command(scenario::TargetCommand c) {
  if (!resume_from_shown()) return false;  // a command given while the past is shown resumes from it
  if (const Error e = session_->command(c)) {
    if (c.kind != scenario::CommandKind::Target) {
      notify(e.message, 6.0);
    }
    return false;
  }
  if (dsm_compare_) dsm_compare_->command(c);
  return true;
}

void GuiApp::set_play_script(bool on) {
  if (!resume_from_shown()) return;
  session_->set_script(on);
  if (dsm_compare_) dsm_compare_->set_script(on);
}

void GuiApp::set_governor(const governor::GovernorConfig& g, bool on) {
  // One command per changed setting, each applied and recorded as `derg run --inputs` replays it.
  for (const auto& c : scenario::governor_changes(simulation().time(), simulation().config(),
                                                  simulation().config().use_governor, g, on))
    if (!command(c)) break;
}

void GuiApp::take_off_all() {
  // Motors on again for drones that landed or were stopped, then a target above each.
  const double z = simulation().config().world.room.min.z() + operator_.mapping().take_off_height;
  for (int i = 0; i < simulation().num_agents(); ++i) {
    if (simulation().mode(i) != sim::FlightMode::Flying)
      command(scenario::agent_command(0.0, scenario::CommandKind::Arm, i));
    const Vec3 p = simulation().states()[static_cast<std::size_t>(i)].p;
    set_target(i, Vec3(p.x(), p.y(), std::max(z, p.z())));
  }
  notify("take off: all drones to at least " + std::to_string(z).substr(0, 4) + " m", 3.0);
}

void GuiApp::land_all() {
  // Each drone lands under its reference: the governor takes it down to its floor margin, then
  // it goes straight down at a bounded speed and its motors stop on the floor.
  for (int i = 0; i < simulation().num_agents(); ++i)
    command(scenario::agent_command(0.0, scenario::CommandKind::Land, i));
  notify("land: all drones down to the floor, motors off on touch-down (take off to fly again)", 4.0);
}

void GuiApp::emergency_stop() {
  // Motors off at once (as on a real Crazyflie): the drones fall and stay disarmed on the floor
  // until a take-off; teleop stays locked until the stop is released.
  estop_ = true;
  for (int i = 0; i < simulation().num_agents(); ++i)
    command(scenario::agent_command(0.0, scenario::CommandKind::EmergencyStop, i));
  notify(
      "EMERGENCY STOP: motors off, the drones fall; teleop locked (stop control twice again or Release; then take off)",
      6.0);
}

void GuiApp::teleop_frame(const InputEvents& ev_in, int w, int h) {
  // The DSM comparison: the views share one camera, so the view under the cursor picks and
  // drags as the first view would (the command then reaches all four copies).
  InputEvents ev_view;
  if (dsm_compare_) {
    const int vw = DsmCompare::view_w(w), vh = DsmCompare::view_h(h);
    ev_view = ev_in;
    if (ev_view.mouse_x >= 0) ev_view.mouse_x = std::fmod(ev_view.mouse_x, static_cast<double>(vw));
    if (ev_view.mouse_y >= 0) ev_view.mouse_y = std::fmod(ev_view.mouse_y, static_cast<double>(vh));
    w = vw;
    h = vh;
  }
  const InputEvents& ev = dsm_compare_ ? ev_view : ev_in;
  const int n = simulation().num_agents();
  std::vector<Vec3> bodies(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    bodies[static_cast<std::size_t>(i)] = simulation().states()[static_cast<std::size_t>(i)].p;
  const std::vector<Vec3>& targets = simulation().targets();
  const auto& room = simulation().config().world.room;

  teleop::MouseTeleop::View view;
  view.cam = &camera_;
  view.width = w;
  view.height = h;
  view.bodies = bodies;
  view.targets = targets;
  view.body_radius = std::max(0.08, 1.2 * simulation().config().agent_radius);
  view.target_radius = 0.07;
  view.bound_min = room.min - Vec3::Constant(1.5);
  view.bound_max = room.max + Vec3::Constant(1.5);
  view.mouse_free = !ImGui::GetIO().WantCaptureMouse;

  // People (docs/theory.md §15): a press on a person's body drags it (it walks to where the
  // cursor puts it at its speed bound, a recorded `mover` command); MouseTeleop does not see that
  // press. A drone in front of the person wins the press.
  std::vector<teleop::MoverBody> people;
  for (const sim::MoverRecord& m : simulation().record().movers)
    if (m.agent < 0) people.push_back({m.p.x(), m.p.y(), m.radius, m.height});
  teleop::MoverDrag::View mv;
  mv.cam = &camera_;
  mv.width = w;
  mv.height = h;
  mv.bodies = people;
  mv.floor_z = room.min.z();
  mv.mouse_free = view.mouse_free;
  if (!people.empty() && ev.mouse_x >= 0 && ev.mouse_y >= 0 && ev.mouse_x < w && ev.mouse_y < h) {
    Vec3 o, d;
    camera_.ray(ev.mouse_x, ev.mouse_y, w, h, o, d);
    mv.nearest_drone = teleop::pick(o, d, bodies, targets, view.body_radius, view.target_radius).distance;
  }
  if (const auto goal = mover_drag_.update(ev, mv)) {
    scenario::TargetCommand c;
    c.kind = scenario::CommandKind::Mover;
    c.agent = goal->mover;
    c.r = Vec3(goal->x, goal->y, 0.0);
    command(c);
  }
  InputEvents ev_drones = ev;
  if (mover_drag_.holding()) ev_drones.mouse_down[teleop::kMouseLeft] = false;
  const teleop::MouseTeleop::Output out = mouse_.update(ev_drones, view, ui_.selection);
  if (!estop_)
    for (const auto& [a, r] : out.targets) set_target(a, r);

  intent_ = operator_.update(ev, !ImGui::GetIO().WantCaptureKeyboard);
  // Next / previous drone.
  if ((intent_.next_drone || intent_.previous_drone) && n > 0) {
    const int cur = ui_.selection.empty() ? (intent_.next_drone ? -1 : 0) : ui_.selection.front();
    const int nx = intent_.next_drone ? (cur + 1) % n : (cur - 1 + n) % n;
    ui_.selection = {nx};
  }
  if (intent_.emergency_stop) {
    if (estop_) {
      estop_ = false;
      notify("emergency stop released", 3.0);
    } else {
      emergency_stop();
    }
  }
  if (!estop_) {
    if (intent_.take_off) take_off_all();
    if (intent_.land) land_all();
    // Velocity command, camera-relative, moves every selected target.
    if ((intent_.forward != 0.0 || intent_.right != 0.0 || intent_.up != 0.0) && !ui_.selection.empty()) {
      Vec3 fwd = camera_.target - camera_.eye();
      fwd.z() = 0.0;
      if (fwd.norm() < 1e-6) fwd = Vec3(std::cos(camera_.yaw), std::sin(camera_.yaw), 0.0);
      fwd.normalize();
      const Vec3 rgt(fwd.y(), -fwd.x(), 0.0);
      const Vec3 vel = intent_.forward * fwd + intent_.right * rgt + intent_.up * Vec3::UnitZ();
      for (int a : ui_.selection) {
        Vec3 r = targets[static_cast<std::size_t>(a)] + vel * ev.dt;
        r = r.cwiseMax(view.bound_min).cwiseMin(view.bound_max);
        set_target(a, r);
      }
    }
  }
  fs_.wheel_used = out.wheel_used;
}

// [SECTION] stepping

void GuiApp::step_sim(double wall_dt) {
  // The past is shown: Run (unpaused) resumes from it; nothing runs otherwise.
  if (timeline_->scrubbing() && (paused_ || !resume_from_shown())) paused_ = true;
  const double dt_c = 1.0 / simulation().config().control_rate;
  const auto t0 = std::chrono::steady_clock::now();
  int steps = 0;
  auto one = [&]() {
    session_->step();
    timeline_->observe(*session_);
    if (dsm_compare_) {
      dsm_compare_->step_copies();
      dsm_compare_->observe();
    }
    ++steps;
    const sim::StepRecord& rec = simulation().record();
    builder_.observe(rec);
    if (rec.t + 1e-12 >= ui_.plots.next_t) {
      sample_history();
      ui_.plots.next_t = rec.t + ui_.plots.dt;
    }
  };
  const double sim_before = simulation().time();
  if (paused_) {
    accum_ = 0.0;
    for (; fs_.step_requests > 0; --fs_.step_requests) one();
  } else {
    fs_.step_requests = 0;
    accum_ += wall_dt * ui_.settings.speed;
    // Never spend more than ~40 ms of a frame on physics: the UI stays responsive and the
    // real-time factor shows how far behind the simulation falls.
    while (accum_ >= dt_c) {
      one();
      accum_ -= dt_c;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > 0.04) {
        accum_ = std::min(accum_, dt_c);
        break;
      }
    }
  }
  // Real-time factor over the last ~0.5 s of wall time.
  rtf_sim_ += simulation().time() - sim_before;
  rtf_wall_ += wall_dt;
  if (rtf_wall_ >= 0.5) {
    rtf_ = rtf_sim_ / rtf_wall_;
    rtf_sim_ = rtf_wall_ = 0.0;
  }
}

void GuiApp::sample_history() {
  const sim::StepRecord& rec = simulation().record();
  const double two_r = 2.0 * simulation().config().agent_radius;
  // The record's separation covers the pairs the simulation checks (near ones); for a
  // classroom-size swarm the closest pair is computed here so the plot is never empty.
  double sep = rec.min_separation;
  if (sep >= 1e8 && rec.agents.size() >= 2 && rec.agents.size() <= 300) {
    for (std::size_t i = 0; i < rec.agents.size(); ++i)
      for (std::size_t j = i + 1; j < rec.agents.size(); ++j)
        sep = std::min(sep, (rec.agents[i].p - rec.agents[j].p).norm());
  }
  ui_.plots.min_sep_sampled = std::min(ui_.plots.min_sep_sampled, sep);
  ui_.plots.samples.push_back({rec.t, sep >= 1e8 ? 1e9 : sep - two_r, rec.min_clearance});
  const std::size_t keep = static_cast<std::size_t>(ui_.settings.plot_seconds / ui_.plots.dt) + 1;
  while (ui_.plots.samples.size() > keep) ui_.plots.samples.pop_front();
  if (ui_.plots.dsm.size() != rec.agents.size()) ui_.plots.dsm.assign(rec.agents.size(), {});
  for (std::size_t i = 0; i < rec.agents.size(); ++i) {
    std::array<float, governor::kDsmCount + 1> s{};
    for (int k = 0; k < governor::kDsmCount; ++k)
      s[static_cast<std::size_t>(k)] = static_cast<float>(rec.agents[i].gov.dsm[static_cast<std::size_t>(k)]);
    s[governor::kDsmCount] = static_cast<float>(rec.agents[i].gov.delta);
    auto& h = ui_.plots.dsm[i];
    h.push_back(s);
    while (h.size() > keep) h.pop_front();
  }
  // Phase-plane trail of the selected drone.
  const int a = ui_.selection.empty() ? -1 : ui_.selection.front();
  if (a != ui_.plots.phase_trail_agent) {
    ui_.plots.phase_trail.clear();
    ui_.plots.phase_trail_agent = a;
  }
  if (a >= 0 && a < static_cast<int>(rec.agents.size())) {
    const governor::PhasePlane g =
        governor::phase_plane(simulation().governor_model(), rec.agents[static_cast<std::size_t>(a)].gov);
    ui_.plots.phase_trail.push_back({static_cast<float>(g.e), static_cast<float>(g.edot)});
    while (ui_.plots.phase_trail.size() > 100) ui_.plots.phase_trail.pop_front();
  }
}

// [SECTION] drawing

void GuiApp::build_scene(int w, int h) {
  if (dsm_compare_) {
    w = DsmCompare::view_w(w);
    h = DsmCompare::view_h(h);
  }
  scene::SceneOptions& o = builder_.options;
  o.layers = ui_.settings.layers;
  o.selected = ui_.selection.empty() ? -1 : ui_.selection.front();
  o.field_agent = o.selected >= 0 ? o.selected : 0;
  {
    const Vec3 size = simulation().config().world.room.size();
    o.field_spacing = std::max(size.x(), size.y()) / std::clamp(ui_.settings.field_resolution, 3, 25);
  }
  // The field arrows are left out of the DSM comparison (four views: clutter and cost).
  o.layers.nav_field = ui_.settings.layers.nav_field && o.selected >= 0 && !dsm_compare_;
  o.title = dsm_compare_ ? std::string(governor::kDsmTypeNames[static_cast<int>(simulation().config().governor.dsm)])
                         : scenario_.name;
  // Large swarms: the nearest communication links only, and names only up to 30 drones, so
  // the picture stays readable (and cheap to draw in software GL).
  const int n = simulation().num_agents();
  o.max_graph_edges = n > 20 ? static_cast<std::size_t>(3 * n) : 4000;
  o.layers.labels = ui_.settings.layers.labels && n <= 30;
  builder_.build(shown(), w, h, list_);  // the instant the timeline shows, or the present
  // GUI overlays: selection rings, hover ring, the grabbed target's height guide.
  const double ring = std::max(0.12, 1.6 * simulation().config().agent_radius);
  for (int a : ui_.selection) {
    const Vec3 p = shown().states()[static_cast<std::size_t>(a)].p;
    list_.spheres.push_back({p, ring, {1.0f, 1.0f, 1.0f, 1.0f}, true});
    list_.spheres.push_back({shown().targets()[static_cast<std::size_t>(a)], 0.09, {1.0f, 0.95f, 0.3f, 1.0f}, true});
  }
  if (mouse_.hover() >= 0 && !mouse_.dragging()) {
    const Vec3 p = simulation().states()[static_cast<std::size_t>(mouse_.hover())].p;
    list_.spheres.push_back({p, ring * 1.15, {0.6f, 0.9f, 1.0f, 1.0f}, true});
  }
  // A person under the cursor or held: a ring on the floor around it; held, a line to its goal.
  const int person = mover_drag_.holding() ? mover_drag_.held() : mover_drag_.hover();
  if (person >= 0 && static_cast<std::size_t>(person) < simulation().record().movers.size()) {
    const sim::MoverRecord& m = simulation().record().movers[static_cast<std::size_t>(person)];
    const double floor = simulation().config().world.room.min.z();
    const float col[4] = {0.6f, 0.9f, 1.0f, 1.0f};
    constexpr int kSeg = 24;
    for (int k = 0; k < kSeg; ++k) {
      const double a0 = 2.0 * std::numbers::pi * k / kSeg, a1 = 2.0 * std::numbers::pi * (k + 1) / kSeg,
                   r = m.radius + 0.05;
      list_.lines.push_back({Vec3(m.p.x() + r * std::cos(a0), m.p.y() + r * std::sin(a0), floor + 0.01),
                             Vec3(m.p.x() + r * std::cos(a1), m.p.y() + r * std::sin(a1), floor + 0.01),
                             {col[0], col[1], col[2], col[3]},
                             2.0f});
    }
    if (mover_drag_.holding()) {
      const Vec3 g = mover_drag_.goal() + Vec3(0, 0, 0.01);
      const double s = 0.15;
      list_.lines.push_back({Vec3(m.p.x(), m.p.y(), floor + 0.01), g, {1.0f, 0.95f, 0.3f, 1.0f}, 2.0f});
      list_.lines.push_back({g - Vec3(s, 0, 0), g + Vec3(s, 0, 0), {1.0f, 0.95f, 0.3f, 1.0f}, 2.0f});
      list_.lines.push_back({g - Vec3(0, s, 0), g + Vec3(0, s, 0), {1.0f, 0.95f, 0.3f, 1.0f}, 2.0f});
    }
  }
  if (mouse_.dragging()) {
    const Vec3 a = mouse_.drag_anchor();
    const double floor = simulation().config().world.room.min.z();
    list_.lines.push_back({a, Vec3(a.x(), a.y(), floor), {1.0f, 0.95f, 0.3f, 1.0f}, 2.0f});
    // A cross on the drag plane under the cursor.
    const double s = 0.15;
    list_.lines.push_back({a - Vec3(s, 0, 0), a + Vec3(s, 0, 0), {1.0f, 0.95f, 0.3f, 1.0f}, 2.0f});
    list_.lines.push_back({a - Vec3(0, s, 0), a + Vec3(0, s, 0), {1.0f, 0.95f, 0.3f, 1.0f}, 2.0f});
  }
}

Error GuiApp::ensure_view_targets(int w, int h) {
  if (view_fbo_[0] && view_w_ == w && view_h_ == h) return {};
  release_view_targets();
  glGenFramebuffers(DsmCompare::kViews, view_fbo_.data());
  glGenTextures(DsmCompare::kViews, view_tex_.data());
  glGenRenderbuffers(DsmCompare::kViews, view_depth_.data());
  for (int k = 0; k < DsmCompare::kViews; ++k) {
    glBindTexture(GL_TEXTURE_2D, view_tex_[static_cast<std::size_t>(k)]);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindRenderbuffer(GL_RENDERBUFFER, view_depth_[static_cast<std::size_t>(k)]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, view_fbo_[static_cast<std::size_t>(k)]);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, view_tex_[static_cast<std::size_t>(k)],
                           0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                              view_depth_[static_cast<std::size_t>(k)]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      release_view_targets();
      return Error{"the view framebuffer is incomplete"};
    }
  }
  glBindTexture(GL_TEXTURE_2D, 0);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  view_w_ = w;
  view_h_ = h;
  return {};
}

void GuiApp::release_view_targets() {
  if (!view_fbo_[0]) return;
  glDeleteFramebuffers(DsmCompare::kViews, view_fbo_.data());
  glDeleteTextures(DsmCompare::kViews, view_tex_.data());
  glDeleteRenderbuffers(DsmCompare::kViews, view_depth_.data());
  view_fbo_ = view_tex_ = view_depth_ = {};
  view_w_ = view_h_ = 0;
}

void GuiApp::render_scene(int w, int h) {
  if (!dsm_compare_) {
    renderer_->render(list_, camera_, w, h);
    return;
  }
  // The DSM comparison: each copy drawn with the same camera into its own view texture; the
  // overlay (panels::overlays) shows the four in a 2 × 2 grid under the panels.
  const int vw = DsmCompare::view_w(w), vh = DsmCompare::view_h(h);
  GLint dst = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &dst);
  if (const Error e = ensure_view_targets(vw, vh)) {
    notify("DSM comparison views: " + e.message + " (one view shown)", 6.0);
    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(dst));
    renderer_->render(list_, camera_, w, h);
    return;
  }
  for (int k = 0; k < DsmCompare::kViews; ++k) {
    const sim::Simulation& s = dsm_compare_->sim(k);
    const scene::DrawList* list = &list_;
    if (&s != &simulation()) {
      scene::SceneBuilder& b = dsm_compare_->builder(k);
      b.options = builder_.options;
      b.options.title = governor::kDsmTypeNames[static_cast<std::size_t>(s.config().governor.dsm)];
      b.build(s, vw, vh, compare_list_);
      list = &compare_list_;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, view_fbo_[static_cast<std::size_t>(k)]);
    renderer_->render(*list, camera_, vw, vh);
    // Opaque image: translucent solids may have left alpha below 1.
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(dst));
  glViewport(0, 0, w, h);
  glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

Error GuiApp::screenshot(const std::string& path) {
  if (fs_.fb_w <= 0 || fs_.fb_h <= 0) {
    return Error{"nothing drawn yet"};
  }
  pixels_.resize(static_cast<std::size_t>(fs_.fb_w) * fs_.fb_h * 3);
  ui::read_drawn_framebuffer_rgb(fs_.fb_w, fs_.fb_h, pixels_.data());
  return ui::write_png(path, fs_.fb_w, fs_.fb_h, pixels_.data());
}

Error GuiApp::start_video(const std::string& path, int w, int h) {
  if (video_) return {};
  if (w <= 0 || h <= 0) {
    return Error{"video: no frame size yet"};
  }
  // Raw RGB frames go to an ffmpeg child through a pipe (ui/render/video_pipe.h); nothing is
  // buffered here. An odd window size is cropped to even (yuv420p).
  ui::VideoOptions vo;
  vo.path = path;
  vo.width = w;
  vo.height = h;
  vo.fps = 30;
  vo.preset = "veryfast";
  vo.crop_to_even = true;
  Error e;
  video_ = ui::VideoPipe::open(vo, e);
  if (!video_) return e;
  notify("recording video to " + path + " (F9 stops)", 3.0);
  return {};
}

void GuiApp::stop_video() {
  if (!video_) return;
  const Error e = video_->close();
  const std::string path = video_->path();
  video_.reset();
  notify(e.ok() ? "video written to " + path : e.message, 5.0);
}

void GuiApp::write_video_frame(int w, int h) {
  if (!video_) return;
  if (w != video_->width() || h != video_->height()) {
    stop_video();
    notify("video stopped: the window size changed", 5.0);
    return;
  }
  pixels_.resize(static_cast<std::size_t>(w) * h * 3);
  ui::read_drawn_framebuffer_rgb(w, h, pixels_.data());
  if (const Error e = video_->write(pixels_.data())) {
    video_.reset();
    notify("video stopped: " + e.message, 6.0);
  }
}

void GuiApp::notify(std::string text, double seconds) {
  ui_.notice = std::move(text);
  ui_.notice_time = seconds;
}

FrameResult GuiApp::frame(const InputEvents& ev_in, int fb_w, int fb_h) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  FrameResult res;
  ImGui::SetCurrentContext(imgui_);
  fb_w = std::max(fb_w, 1);
  fb_h = std::max(fb_h, 1);
  if (!camera_framed_) {
    set_camera_preset(0, fb_w, fb_h);
    if (ui_.settings.cam_distance > 0.0 && frame_ == 0 && opt_.persist) {
      camera_.yaw = ui_.settings.cam_yaw;
      camera_.pitch = ui_.settings.cam_pitch;
      camera_.distance = ui_.settings.cam_distance;
    }
    camera_framed_ = true;
  }
  fs_.fb_w = fb_w;
  fs_.fb_h = fb_h;

  // Input: the script (if any) replaces mouse and keys; then ImGui sees everything.
  InputEvents ev = ev_in;
  fs_.pad = ev.pad;
  if (have_script_) apply_script(ev, fb_w, fb_h);
  const double dt = have_script_ && script_.fixed_dt > 0.0 ? script_.fixed_dt : std::clamp(ev.dt, 0.0, 0.25);
  ev.dt = dt;
  feed_imgui_input(ev, fb_w, fb_h, dt);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();

  // Keys and teleop, unless ImGui wants them (text fields, dragging a panel).
  if (!ImGui::GetIO().WantCaptureKeyboard) global_keys(ev);
  fs_.wheel_used = false;
  teleop_frame(ev, fb_w, fb_h);
  // A camera drag starts only outside the panels but continues over them.
  camera_drag_.update(camera_, ev, !ImGui::GetIO().WantCaptureMouse, fs_.wheel_used, fb_h);

  // Simulation.
  const auto t1 = clock::now();
  step_sim(dt);
  const auto t2 = clock::now();

  // 3-D scene into the bound framebuffer.
  build_scene(fb_w, fb_h);
  const auto t2b = clock::now();
  render_scene(fb_w, fb_h);
  const auto t3 = clock::now();

  // Panels over it.
  draw_panels(fb_w, fb_h);
  ImGui::Render();
  const auto t3b = clock::now();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  const auto t4 = clock::now();

  // Captures of the finished frame.
  for (const std::string& p : pending_shots_) {
    if (const Error e = screenshot(p)) {
      notify(e.message, 6.0);
      res.exit_code = 1;
    }
  }
  pending_shots_.clear();
  if (!fs_.screenshot_request.empty()) {
    std::string path = fs_.screenshot_request;
    if (path == "derg-screenshot.png") {
      char buf[64];
      const std::time_t now = std::time(nullptr);
      std::strftime(buf, sizeof buf, "derg-%Y%m%d-%H%M%S.png", std::localtime(&now));
      path = buf;
    }
    const Error e = screenshot(path);
    notify(e ? e.message : "screenshot saved to " + path, 4.0);
    fs_.screenshot_request.clear();
  }
  write_video_frame(fb_w, fb_h);

  ui_.notice_time = std::max(0.0, ui_.notice_time - dt);
  ++frame_;
  if (fs_.quit || ev.close_requested) res.quit = true;
  // A script without `quit` leaves the app running for the user once its last action is done.
  res.idle = paused_ && !mouse_.dragging() && fs_.step_requests == 0 && !video_ && !have_script_;

  const auto t5 = clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  times_.frame_ms = ms(t0, t5);
  times_.sim_ms = ms(t1, t2);
  times_.scene_ms = ms(t2, t3);
  times_.scene_build_ms = ms(t2, t2b);
  times_.ui_ms = ms(t3, t4);
  times_.ui_build_ms = ms(t3, t3b);
  times_.avg_frame_ms = frame_ == 1 ? times_.frame_ms : 0.95 * times_.avg_frame_ms + 0.05 * times_.frame_ms;
  return res;
}

void GuiApp::draw_panels(int w, int h) {
  panels::menu(*this, ui_, fs_);
  panels::controls(*this, ui_, fs_);
  panels::safety(*this, ui_, fs_);
  panels::plots(*this, ui_, fs_);
  panels::phase(*this, ui_, fs_);
  panels::lesson(*this, ui_, fs_);
  panels::help(*this, ui_, fs_);
  panels::timeline(*this, ui_, fs_, w, h);
  panels::status(*this, ui_, fs_, w, h);
  panels::overlays(*this, ui_, fs_);
}

}  // namespace derg::gui
