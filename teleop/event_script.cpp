#include "teleop/event_script.h"

#include "teleop/input_events.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

namespace derg::teleop {

long EventScript::last_frame() const {
  long m = -1;
  for (const auto& a : actions) m = std::max(m, a.frame);
  return m;
}

int key_from_name(const std::string& name) {
  std::string n;
  for (char c : name) n.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (n.size() == 1 && n[0] >= 'a' && n[0] <= 'z') return kKeyA + (n[0] - 'a');
  if (n.size() == 1 && n[0] >= '0' && n[0] <= '9') return kKey0 + (n[0] - '0');
  if (n.size() >= 2 && n[0] == 'f' && std::all_of(n.begin() + 1, n.end(), ::isdigit)) {
    const int k = std::stoi(n.substr(1));
    if (k >= 1 && k <= 12) return kKeyF1 + k - 1;
  }
  static const std::pair<const char*, int> named[] = {
      {"space", kKeySpace},   {"right", kKeyRight}, {"left", kKeyLeft},
      {"up", kKeyUp},         {"down", kKeyDown},   {"tab", kKeyTab},
      {"escape", kKeyEscape}, {"enter", kKeyEnter}, {"backspace", kKeyBackspace},
      {"delete", kKeyDelete}, {"plus", kKeyEqual},  {"equal", kKeyEqual},
      {"minus", kKeyMinus},   {"kpadd", kKeyKpAdd}, {"kpsubtract", kKeyKpSubtract},
      {"home", kKeyHome},     {"end", kKeyEnd}};
  for (const auto& [s, k] : named)
    if (n == s) return k;
  return -1;
}

Error parse_event_script(const std::string& text, const std::string& name, EventScript& out) {
  EventScript s;
  s.source = name;
  std::istringstream in(text);
  std::string line;
  int ln = 0;
  auto fail = [&](const std::string& msg) { return Error{name + ":" + std::to_string(ln) + ": " + msg}; };
  while (std::getline(in, line)) {
    ++ln;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ls(line);
    std::string w;
    if (!(ls >> w)) continue;
    if (w == "fixed_dt") {
      if (!(ls >> s.fixed_dt) || !(s.fixed_dt > 0.0 && s.fixed_dt <= 1.0))
        return fail("fixed_dt needs a number of seconds in (0, 1]");
      continue;
    }
    if (w != "at") return fail("expected 'at FRAME ACTION ...' or 'fixed_dt S', got '" + w + "'");
    ScriptAction a;
    a.line = ln;
    std::string act;
    if (!(ls >> a.frame) || a.frame < 0) return fail("'at' needs a frame number ≥ 0");
    if (!(ls >> act)) return fail("missing action after the frame number");
    auto button = [&](int& b) {
      std::string s2;
      ls >> s2;
      if (s2 == "left") b = 0;
      else if (s2 == "right") b = 1;
      else if (s2 == "middle") b = 2;
      else return false;
      return true;
    };
    auto onoff = [&](bool& v) {
      std::string s2;
      ls >> s2;
      if (s2 == "on") v = true;
      else if (s2 == "off") v = false;
      else return false;
      return true;
    };
    using K = ScriptAction::Kind;
    if (act == "move") {
      a.kind = K::Move;
      if (!(ls >> a.x >> a.y)) return fail("move needs X Y in pixels");
    } else if (act == "move_world") {
      a.kind = K::MoveWorld;
      if (!(ls >> a.world.x() >> a.world.y() >> a.world.z())) return fail("move_world needs X Y Z in metres");
    } else if (act == "down" || act == "up") {
      a.kind = act == "down" ? K::Down : K::Up;
      if (!button(a.button)) return fail(act + " needs left, right or middle");
    } else if (act == "key" || act == "hold" || act == "release") {
      a.kind = act == "key" ? K::Key : act == "hold" ? K::Hold : K::Release;
      std::string k;
      ls >> k;
      a.key = key_from_name(k);
      if (a.key < 0) return fail("unknown key name '" + k + "'");
    } else if (act == "shift" || act == "ctrl") {
      a.kind = act == "shift" ? K::Shift : K::Ctrl;
      if (!onoff(a.on)) return fail(act + " needs on or off");
    } else if (act == "wheel") {
      a.kind = K::Wheel;
      if (!(ls >> a.amount)) return fail("wheel needs a number of notches");
    } else if (act == "screenshot") {
      a.kind = K::Screenshot;
      if (!(ls >> a.path)) return fail("screenshot needs a file path");
    } else if (act == "quit") {
      a.kind = K::Quit;
    } else {
      return fail("unknown action '" + act + "'");
    }
    std::string extra;
    if (ls >> extra) return fail("unexpected '" + extra + "' at the end of the line");
    s.actions.push_back(a);
  }
  std::stable_sort(s.actions.begin(), s.actions.end(),
                   [](const ScriptAction& x, const ScriptAction& y) { return x.frame < y.frame; });
  out = std::move(s);
  return {};
}

Error load_event_script(const std::string& path, EventScript& out) {
  std::ifstream f(path);
  if (!f) {
    return Error{path + ": cannot open the event script"};
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_event_script(ss.str(), path, out);
}

}  // namespace derg::teleop
