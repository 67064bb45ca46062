#include "teleop/gamepad_mapping.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace derg::teleop {

// [SECTION] axis and validation

double AxisMap::apply(const GamepadState& pad) const {
  if (axis < 0 || axis >= static_cast<int>(pad.axes.size()) || !pad.present) return 0.0;
  double a = static_cast<double>(pad.axes[static_cast<std::size_t>(axis)]);
  if (!std::isfinite(a)) return 0.0;
  a = std::clamp(a, -1.0, 1.0);
  const double u = sign * a * max_speed;
  const double mag = std::abs(u);
  if (mag <= deadband) return 0.0;
  return std::copysign((mag - deadband) * max_speed / (max_speed - deadband), u);
}

namespace {

std::string check_axis(const char* name, const AxisMap& a) {
  std::ostringstream os;
  if (a.axis < -1 || a.axis > 5) os << "axes." << name << ".axis must be in [-1, 5], got " << a.axis;
  else if (a.sign != 1.0 && a.sign != -1.0) os << "axes." << name << ".sign must be 1 or -1";
  else if (!(a.max_speed > 0.0 && a.max_speed <= 5.0)) os << "axes." << name << ".max_speed must be in (0, 5] m/s";
  else if (!(a.deadband >= 0.0 && a.deadband < a.max_speed))
    os << "axes." << name << ".deadband must be in [0, max_speed) m/s";
  return os.str();
}

std::string check_button(const char* name, const ButtonMap& b) {
  if (b.button < -1 || b.button > 14)
    return std::string("buttons.") + name + ".button must be in [-1, 14], got " + std::to_string(b.button);
  const Error g = b.guard.validate();
  return g.ok() ? std::string() : std::string("buttons.") + name + ": " + g.message;
}

}  // namespace

Error GamepadMapping::validate() const {
  for (auto [n, a] : {std::pair{"forward", &forward}, {"right", &right}, {"up", &up}})
    if (auto e = check_axis(n, *a); !e.empty()) return Error{e};
  for (auto [n, b] : {std::pair{"next_drone", &next_drone},
                      {"previous_drone", &previous_drone},
                      {"take_off", &take_off},
                      {"land", &land},
                      {"emergency_stop", &emergency_stop}})
    if (auto e = check_button(n, *b); !e.empty()) return Error{e};
  if (!(take_off_height > 0.0 && take_off_height <= 10.0)) return Error{"take_off_height must be in (0, 10] m"};
  if (!(land_height >= 0.0 && land_height <= 10.0)) return Error{"land_height must be in [0, 10] m"};
  return {};
}

// [SECTION] YAML reading

namespace {

struct Ctx {
  std::string file;
  std::string where(const YAML::Node& n, const std::string& field) const {
    std::ostringstream os;
    os << file;
    if (n.Mark().line >= 0) os << ":" << n.Mark().line + 1;
    os << ": field '" << field << "'";
    return os.str();
  }
};

template <class T>
bool read(const Ctx& c, const YAML::Node& parent, const char* key, const std::string& path, T& out, std::string& err) {
  const YAML::Node n = parent[key];
  if (!n) return true;  // optional: keep the default
  try {
    out = n.as<T>();
  } catch (const YAML::Exception&) {
    err = c.where(n, path + key) + ": expected a " + (std::is_same_v<T, int> ? "whole number" : "number");
    return false;
  }
  return true;
}

bool read_axis(const Ctx& c, const YAML::Node& axes, const char* name, AxisMap& a, std::string& err) {
  const YAML::Node n = axes[name];
  if (!n) return true;
  if (!n.IsMap()) {
    err = c.where(n, std::string("axes.") + name) + ": expected a map {axis, sign, max_speed, deadband}";
    return false;
  }
  const std::string p = std::string("axes.") + name + ".";
  return read(c, n, "axis", p, a.axis, err) && read(c, n, "sign", p, a.sign, err) &&
         read(c, n, "max_speed", p, a.max_speed, err) && read(c, n, "deadband", p, a.deadband, err);
}

bool read_button(const Ctx& c, const YAML::Node& buttons, const char* name, ButtonMap& b, std::string& err) {
  const YAML::Node n = buttons[name];
  if (!n) return true;
  if (!n.IsMap()) {
    err = c.where(n, std::string("buttons.") + name) + ": expected a map {button, guard, hold, window}";
    return false;
  }
  const std::string p = std::string("buttons.") + name + ".";
  if (!read(c, n, "button", p, b.button, err) || !read(c, n, "hold", p, b.guard.hold, err) ||
      !read(c, n, "window", p, b.guard.window, err))
    return false;
  if (const YAML::Node g = n["guard"]) {
    const std::string s = g.as<std::string>("");
    if (s == "none") b.guard.guard = Guard::None;
    else if (s == "hold") b.guard.guard = Guard::Hold;
    else if (s == "double" || s == "double_press") b.guard.guard = Guard::DoublePress;
    else {
      err = c.where(g, p + "guard") + ": expected one of none, hold, double (got '" + s + "')";
      return false;
    }
  }
  return true;
}

// Crazyswarm2 teleop.yaml: /teleop/ros__parameters/{cmd_vel_world, takeoff, land, emergency}.
bool read_crazyswarm2(const Ctx& c, const YAML::Node& params, GamepadMapping& m, std::string& err) {
  const YAML::Node vel = params["cmd_vel_world"];
  auto axis = [&](const char* key, AxisMap& a, double sign) {
    const YAML::Node n = vel ? vel[key] : YAML::Node();
    if (!n) return true;
    const std::string p = std::string("cmd_vel_world.") + key + ".";
    a.sign = sign;
    return read(c, n, "axis", p, a.axis, err) && read(c, n, "max", p, a.max_speed, err) &&
           read(c, n, "deadband", p, a.deadband, err);
  };
  if (!axis("x_velocity", m.forward, 1.0) || !axis("y_velocity", m.right, -1.0) || !axis("z_velocity", m.up, 1.0))
    return false;
  auto button = [&](const char* key, ButtonMap& b) {
    const YAML::Node n = params[key];
    return !n || read(c, n, "button", std::string(key) + ".", b.button, err);
  };
  if (!button("takeoff", m.take_off) || !button("land", m.land) || !button("emergency", m.emergency_stop)) return false;
  if (const YAML::Node t = params["takeoff"]) {
    if (!read(c, t, "height", "takeoff.", m.take_off_height, err)) return false;
  }
  // Crazyswarm2 numbers buttons and axes for the Linux joystick driver; GLFW's gamepad indices
  // differ, so indices beyond GLFW's range are dropped rather than misread.
  for (AxisMap* a : {&m.forward, &m.right, &m.up})
    if (a->axis > 5) a->axis = -1;
  for (ButtonMap* b : {&m.take_off, &m.land, &m.emergency_stop})
    if (b->button > 14) b->button = -1;
  return true;
}

}  // namespace

Error load_gamepad_mapping(const std::string& path, GamepadMapping& out) {
  Ctx c{path};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return Error{path + ": cannot open the gamepad mapping file"};
  } catch (const YAML::ParserException& e) {
    return Error{path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg};
  }
  GamepadMapping m;
  std::string error;  // the field readers' message
  if (!root.IsMap()) return Error{path + ": expected a map at the top level"};
  if (const YAML::Node cs = root["/teleop"]; cs && cs["ros__parameters"]) {
    if (!read_crazyswarm2(c, cs["ros__parameters"], m, error)) return Error{error};
  } else {
    if (const YAML::Node v = root["version"]; v && v.as<int>(0) != 1) {
      return Error{c.where(v, "version") + ": expected 1"};
    }
    const YAML::Node axes = root["axes"];
    const YAML::Node buttons = root["buttons"];
    if (axes && (!read_axis(c, axes, "forward", m.forward, error) || !read_axis(c, axes, "right", m.right, error) ||
                 !read_axis(c, axes, "up", m.up, error)))
      return Error{error};
    if (buttons &&
        (!read_button(c, buttons, "next_drone", m.next_drone, error) ||
         !read_button(c, buttons, "previous_drone", m.previous_drone, error) ||
         !read_button(c, buttons, "take_off", m.take_off, error) || !read_button(c, buttons, "land", m.land, error) ||
         !read_button(c, buttons, "emergency_stop", m.emergency_stop, error)))
      return Error{error};
    if (!read(c, root, "take_off_height", "", m.take_off_height, error) ||
        !read(c, root, "land_height", "", m.land_height, error))
      return Error{error};
  }
  if (const Error e = m.validate()) return Error{path + ": " + e.message};
  m.source = path;
  out = m;
  return {};
}

Error save_gamepad_mapping(const std::string& path, const GamepadMapping& m) {
  YAML::Emitter y;
  auto axis = [&](const char* n, const AxisMap& a) {
    y << YAML::Key << n << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "axis" << YAML::Value << a.axis
      << YAML::Key << "sign" << YAML::Value << a.sign << YAML::Key << "max_speed" << YAML::Value << a.max_speed
      << YAML::Key << "deadband" << YAML::Value << a.deadband << YAML::EndMap;
  };
  auto button = [&](const char* n, const ButtonMap& b) {
    const char* g = b.guard.guard == Guard::Hold ? "hold" : b.guard.guard == Guard::DoublePress ? "double" : "none";
    y << YAML::Key << n << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "button" << YAML::Value
      << b.button << YAML::Key << "guard" << YAML::Value << g << YAML::Key << "hold" << YAML::Value << b.guard.hold
      << YAML::Key << "window" << YAML::Value << b.guard.window << YAML::EndMap;
  };
  y << YAML::BeginMap << YAML::Key << "version" << YAML::Value << 1;
  y << YAML::Key << "axes" << YAML::Value << YAML::BeginMap;
  axis("forward", m.forward);
  axis("right", m.right);
  axis("up", m.up);
  y << YAML::EndMap << YAML::Key << "buttons" << YAML::Value << YAML::BeginMap;
  button("next_drone", m.next_drone);
  button("previous_drone", m.previous_drone);
  button("take_off", m.take_off);
  button("land", m.land);
  button("emergency_stop", m.emergency_stop);
  y << YAML::EndMap << YAML::Key << "take_off_height" << YAML::Value << m.take_off_height << YAML::Key << "land_height"
    << YAML::Value << m.land_height << YAML::EndMap;
  std::ofstream f(path);
  if (!f) {
    return Error{path + ": cannot write the gamepad mapping file"};
  }
  f << y.c_str() << "\n";
  if (!f) return Error{path + ": write to the gamepad mapping file failed"};
  return {};
}

// [SECTION] operator input

OperatorInput::OperatorInput(GamepadMapping pad, KeyboardMapping keys) : keys_(keys) {
  set_mapping(pad);
  key_takeoff_ = GuardedButton({Guard::Hold, 1.0, 0.5});
  key_land_ = GuardedButton({Guard::Hold, 1.0, 0.5});
  key_estop_ = GuardedButton({Guard::DoublePress, 1.0, 0.5});
}

void OperatorInput::set_mapping(const GamepadMapping& m) {
  pad_ = m;
  pad_next_ = GuardedButton(m.next_drone.guard);
  pad_prev_ = GuardedButton(m.previous_drone.guard);
  pad_takeoff_ = GuardedButton(m.take_off.guard);
  pad_land_ = GuardedButton(m.land.guard);
  pad_estop_ = GuardedButton(m.emergency_stop.guard);
}

namespace {
bool pad_down(const GamepadState& pad, const ButtonMap& b) {
  return pad.present && b.button >= 0 && b.button < static_cast<int>(pad.buttons.size()) &&
         pad.buttons[static_cast<std::size_t>(b.button)] != 0;
}
}  // namespace

Intent OperatorInput::update(const InputEvents& ev, bool keyboard) {
  Intent in;
  const double dt = ev.dt;
  // Gamepad axes and buttons.
  in.forward = pad_.forward.apply(ev.pad);
  in.right = pad_.right.apply(ev.pad);
  in.up = pad_.up.apply(ev.pad);
  in.next_drone = pad_next_.update(pad_down(ev.pad, pad_.next_drone), dt);
  in.previous_drone = pad_prev_.update(pad_down(ev.pad, pad_.previous_drone), dt);
  in.take_off = pad_takeoff_.update(pad_down(ev.pad, pad_.take_off), dt);
  in.land = pad_land_.update(pad_down(ev.pad, pad_.land), dt);
  in.emergency_stop = pad_estop_.update(pad_down(ev.pad, pad_.emergency_stop), dt);
  in.take_off_progress = pad_takeoff_.progress();
  in.land_progress = pad_land_.progress();
  in.emergency_armed = pad_estop_.armed();

  // Keyboard equivalents (ignored while a text field has the keyboard, but guards still see
  // the keys released so a hold cannot carry over).
  const bool k = keyboard && !ev.ctrl && !ev.alt && !ev.super;
  const double s = keys_.speed * (ev.shift ? keys_.fast_factor : 1.0);
  if (k) {
    in.forward += s * ((ev.down(kKeyW) ? 1.0 : 0.0) - (ev.down(kKeyS) ? 1.0 : 0.0));
    in.right += s * ((ev.down(kKeyD) ? 1.0 : 0.0) - (ev.down(kKeyA) ? 1.0 : 0.0));
    in.up += s * ((ev.down(kKeyR) ? 1.0 : 0.0) - (ev.down(kKeyF) ? 1.0 : 0.0));
    if (ev.pressed(kKeyTab)) (ev.shift ? in.previous_drone : in.next_drone) = true;
  }
  in.take_off |= key_takeoff_.update(k && ev.down(kKeyT), dt);
  in.land |= key_land_.update(k && ev.down(kKeyL), dt);
  in.emergency_stop |= key_estop_.update(k && ev.down(kKeyX), dt);
  in.take_off_progress = std::max(in.take_off_progress, key_takeoff_.progress());
  in.land_progress = std::max(in.land_progress, key_land_.progress());
  in.emergency_armed = in.emergency_armed || key_estop_.armed();
  return in;
}

}  // namespace derg::teleop
