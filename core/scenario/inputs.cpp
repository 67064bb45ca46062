#include "core/scenario/inputs.h"

#include "core/sim/simulation.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace derg::scenario {

namespace {

// Shortest decimal form that parses back to the same double.
void append_num(std::string& s, double x) {
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  s.append(buf, r.ptr);
}

constexpr const char* kHeader = "t_s,agent,x_m,y_m,z_m";

}  // namespace

int governor_setting_index(const std::string& name) { return governor::setting_index(name); }

namespace {

const governor::Setting& setting(int k) { return governor::kSettings[static_cast<std::size_t>(k)]; }

double setting_of(const governor::GovernorConfig& g, bool on, int k) {
  if (k < 0 || k >= kGovernorSettingCount) return 0.0;
  const governor::Setting& s = setting(k);
  if (s.kind == governor::SettingKind::Switch) return on ? 1.0 : 0.0;
  return s.get(g);
}

// The value column of a Governor line: true/false, an enum name or a number.
std::string format_setting(int k, double value) {
  if (k < 0 || k >= kGovernorSettingCount) return governor::setting_number_text(value);
  return governor::setting_value_text(setting(k), value);
}

}  // namespace

const char* command_kind_word(CommandKind k) {
  switch (k) {
    case CommandKind::Governor:
      return "governor";
    case CommandKind::Land:
      return "land";
    case CommandKind::EmergencyStop:
      return "emergency_stop";
    case CommandKind::Arm:
      return "arm";
    case CommandKind::Script:
      return "script";
    case CommandKind::Mover:
      return "mover";
    case CommandKind::Hand:
      return "hand";
    case CommandKind::Target:
      break;
  }
  return "";
}

double governor_setting_value(const sim::SimConfig& cfg, int setting) {
  return setting_of(cfg.governor, cfg.use_governor, setting);
}

TargetCommand governor_command(double t, int setting, double value) {
  TargetCommand c;
  c.t = t;
  c.agent = -1;
  c.kind = CommandKind::Governor;
  c.setting = setting;
  c.value = value;
  return c;
}

TargetCommand agent_command(double t, CommandKind kind, int agent) {
  TargetCommand c;
  c.t = t;
  c.kind = kind;
  c.agent = agent;
  return c;
}

TargetCommand hand_command(double t, int agent, bool on) {
  TargetCommand c = agent_command(t, CommandKind::Hand, agent);
  c.value = on ? 1.0 : 0.0;
  return c;
}

TargetCommand script_command(double t, bool on) {
  TargetCommand c;
  c.t = t;
  c.agent = -1;
  c.kind = CommandKind::Script;
  c.value = on ? 1.0 : 0.0;
  return c;
}

std::vector<TargetCommand> governor_changes(double t, const sim::SimConfig& from, bool from_on,
                                            const governor::GovernorConfig& to, bool to_on) {
  std::vector<TargetCommand> out;
  for (int k = 0; k < kGovernorSettingCount; ++k) {
    const double a = setting_of(from.governor, from_on, k), b = setting_of(to, to_on, k);
    if (a != b) out.push_back(governor_command(t, k, b));
  }
  return out;
}

Error apply_command(sim::Simulation& sim, const TargetCommand& c) {
  const bool agent_ok = c.agent >= 0 && c.agent < sim.num_agents();
  switch (c.kind) {
    case CommandKind::Target:
      if (!agent_ok || !sim.set_target(c.agent, c.r)) {
        return Error{"target of agent " + std::to_string(c.agent) + " refused (no such agent or not finite)"};
      }
      return {};
    case CommandKind::Land:
    case CommandKind::EmergencyStop:
    case CommandKind::Arm:
      if (!agent_ok) {
        return Error{std::string(command_kind_word(c.kind)) + ": no agent " + std::to_string(c.agent)};
      }
      if (c.kind == CommandKind::Land) sim.land(c.agent);
      else if (c.kind == CommandKind::EmergencyStop) sim.emergency_stop(c.agent);
      else sim.arm(c.agent);
      return {};
    case CommandKind::Mover:
      if (!sim.set_mover_goal(c.agent, c.r.x(), c.r.y())) {
        return Error{"mover " + std::to_string(c.agent) + " refused (no such mover or a goal not finite)"};
      }
      return {};
    case CommandKind::Hand:
      if (c.value != 0.0 && c.value != 1.0) return Error{"hand must be on or off"};
      return sim.set_hand_flown(c.agent, c.value != 0.0);
    case CommandKind::Script:
      // Gates the script queue of the Session that runs it (session.h); the simulation is untouched.
      if (c.value != 0.0 && c.value != 1.0) {
        return Error{"script must be on or off"};
      }
      return {};
    case CommandKind::Governor: {
      if (c.setting < 0 || c.setting >= kGovernorSettingCount) {
        return Error{"unknown governor setting index " + std::to_string(c.setting)};
      }
      const governor::Setting& s = setting(c.setting);
      if (s.kind == governor::SettingKind::Switch) {
        if (!governor::setting_fits(s, c.value)) {
          return Error{"governor enabled must be true or false"};
        }
        sim.set_use_governor(c.value != 0.0);
        return {};
      }
      if (!governor::setting_fits(s, c.value)) {
        return Error{std::string("governor ") + s.name + ": value " + format_setting(c.setting, c.value) +
                     " does not fit the setting"};
      }
      governor::GovernorConfig g = sim.config().governor;
      s.set(g, c.value);
      if (const Error e = sim.set_governor_config(g)) {
        return Error{std::string("governor ") + s.name + ": " + e.message};
      }
      return {};
    }
  }
  return Error{"unknown command kind"};
}

std::string format_command(const TargetCommand& c) {
  std::string s;
  append_num(s, c.t);
  s += ',';
  if (c.kind == CommandKind::Governor) {
    s += "governor,";
    s += c.setting >= 0 && c.setting < kGovernorSettingCount ? kGovernorSettings[c.setting] : "?";
    s += ',';
    s += format_setting(c.setting, c.value);
    return s;
  }
  if (c.kind == CommandKind::Script) {
    s += c.value != 0.0 ? "script,on" : "script,off";
    return s;
  }
  if (c.kind == CommandKind::Hand) {
    s += "hand,";
    s += std::to_string(c.agent);
    s += c.value != 0.0 ? ",on" : ",off";
    return s;
  }
  if (c.kind == CommandKind::Mover) {
    s += "mover,";
    s += std::to_string(c.agent);
    s += ',';
    append_num(s, c.r.x());
    s += ',';
    append_num(s, c.r.y());
    return s;
  }
  if (c.kind != CommandKind::Target) {
    s += command_kind_word(c.kind);
    s += ',';
    s += std::to_string(c.agent);
    return s;
  }
  s += std::to_string(c.agent);
  for (int k = 0; k < 3; ++k) {
    s += ',';
    append_num(s, c.r[k]);
  }
  return s;
}

InputRecorder::~InputRecorder() {
  if (f_) std::fclose(f_);
}

Error InputRecorder::open(const std::string& path) {
  if (f_) {
    std::fclose(f_);
    f_ = nullptr;
  }
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) {
    return Error{"cannot create input recording '" + path + "'"};
  }
  path_ = path;
  count_ = 0;
  ends_.clear();
  if (std::fprintf(f_, "# derg inputs v2\n%s\n", kHeader) < 0 || std::fflush(f_) != 0) {
    return Error{"cannot write to '" + path + "'"};
  }
  ends_.push_back(std::ftell(f_));
  return {};
}

Error InputRecorder::truncate(std::size_t count) {
  if (!f_) return Error{"input recorder is not open"};
  if (count > count_ || ends_.size() != count_ + 1)
    return Error{"cannot cut the input recording '" + path_ + "' to " + std::to_string(count) + " commands: it has " +
                 std::to_string(count_)};
  if (count == count_) return {};
  std::error_code ec;
  if (std::fflush(f_) != 0) ec = std::make_error_code(std::errc::io_error);
  if (!ec) std::filesystem::resize_file(path_, static_cast<std::uintmax_t>(ends_[count]), ec);
  if (ec || std::fseek(f_, ends_[count], SEEK_SET) != 0)
    return Error{"cannot cut the input recording '" + path_ + "': " + (ec ? ec.message() : std::string("seek failed"))};
  ends_.resize(count + 1);
  count_ = count;
  return {};
}

Error InputRecorder::record(const TargetCommand& c) {
  if (!f_) {
    return Error{"input recorder is not open"};
  }
  const bool bad_agent = c.kind == CommandKind::Governor || c.kind == CommandKind::Script ? false : c.agent < 0;
  const bool bad_setting = c.kind == CommandKind::Governor &&
                           (c.setting < 0 || c.setting >= kGovernorSettingCount || !std::isfinite(c.value));
  if (!std::isfinite(c.t) || c.t < 0.0 || !c.r.allFinite() || bad_agent || bad_setting) {
    return Error{"refusing to record a command with a negative or non-finite time, agent, target or setting"};
  }
  const std::string line = format_command(c) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), f_) != line.size() || std::fflush(f_) != 0) {
    return Error{"write to '" + path_ + "' failed"};
  }
  ++count_;
  if (ends_.size() == count_) ends_.push_back(std::ftell(f_));
  return {};
}

Error InputRecorder::close() {
  if (!f_) return {};
  const bool ok = std::fflush(f_) == 0;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) {
    return Error{"closing '" + path_ + "' failed"};
  }
  return {};
}

std::vector<TargetCommand> read_inputs_from_string(const std::string& text, const std::string& name, int num_agents,
                                                   Error& err) {
  err.clear();
  static const char* kCols[] = {"t_s", "agent", "x_m", "y_m", "z_m"};
  std::vector<TargetCommand> out;
  auto fail = [&](int line, int col, const std::string& field, const std::string& msg) {
    err.file = name;
    err.line = line;
    err.column = col;
    err.field = field;
    err.message = msg;
    out.clear();
    return out;
  };
  std::size_t pos = 0;
  int line_no = 0;
  bool header = false;
  double last_t = 0.0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != kHeader) return fail(line_no, 1, "header", std::string("expected the header line '") + kHeader + "'");
      header = true;
      continue;
    }
    if (out.size() >= 10000000) return fail(line_no, 1, "", "more than 10^7 commands");
    // Lines whose second field is a word: governor, land, emergency_stop, arm.
    if (const std::size_t c1 = line.find(',');
        c1 != std::string::npos && c1 + 1 < line.size() && std::isalpha(static_cast<unsigned char>(line[c1 + 1]))) {
      std::vector<std::string> f;
      std::vector<int> col;
      for (std::size_t b = 0;;) {
        const std::size_t e = line.find(',', b);
        f.push_back(line.substr(b, e == std::string::npos ? std::string::npos : e - b));
        col.push_back(static_cast<int>(b) + 1);
        if (e == std::string::npos) break;
        b = e + 1;
      }
      TargetCommand c;
      double t = 0.0;
      {
        auto r = std::from_chars(f[0].data(), f[0].data() + f[0].size(), t);
        if (r.ec != std::errc() || r.ptr != f[0].data() + f[0].size() || !std::isfinite(t))
          return fail(line_no, 1, "t_s", "expected a finite number");
        if (t < 0.0 || t > 1e7) return fail(line_no, 1, "t_s", "expected a time in [0, 1e7] s");
        if (t < last_t) return fail(line_no, 1, "t_s", "times must not decrease (previous line has a later time)");
        c.t = last_t = t;
      }
      const std::string& w = f[1];
      if (w == "governor") {
        if (f.size() != 4) return fail(line_no, col[1], "governor", "expected t_s,governor,SETTING,VALUE");
        c.kind = CommandKind::Governor;
        c.agent = -1;
        c.setting = governor_setting_index(f[2]);
        if (c.setting < 0) {
          std::string all;
          for (const char* k : kGovernorSettings) all += std::string(all.empty() ? "" : ", ") + k;
          return fail(line_no, col[2], "setting",
                      "unknown governor setting '" + f[2] + "' (expected one of " + all + ")");
        }
        const std::string& v = f[3];
        const governor::Setting& s = setting(c.setting);
        if (s.kind == governor::SettingKind::Switch || s.kind == governor::SettingKind::Bool) {
          if (v != "true" && v != "false") return fail(line_no, col[3], "value", "expected true or false");
          c.value = v == "true" ? 1.0 : 0.0;
        } else if (s.kind == governor::SettingKind::Enum) {
          int idx = -1;
          for (int j = 0; j < s.n_names; ++j)
            if (v == s.names[j]) idx = j;
          if (idx < 0) return fail(line_no, col[3], "value", "expected one of " + governor::names_text(s));
          c.value = idx;
        } else {
          double x = 0.0;
          auto r = std::from_chars(v.data(), v.data() + v.size(), x);
          if (r.ec != std::errc() || r.ptr != v.data() + v.size() || !std::isfinite(x))
            return fail(line_no, col[3], "value", "expected a finite number");
          c.value = x;
        }
      } else if (w == "script") {
        if (f.size() != 3 || (f[2] != "on" && f[2] != "off"))
          return fail(line_no, col[1], "script", "expected t_s,script,on or t_s,script,off");
        c.kind = CommandKind::Script;
        c.agent = -1;
        c.value = f[2] == "on" ? 1.0 : 0.0;
      } else if (w == "mover") {
        // A person walks to (x, y) at its speed bound (a GUI drag, docs/theory.md §15).
        if (f.size() != 5) return fail(line_no, col[1], "mover", "expected t_s,mover,INDEX,x_m,y_m");
        c.kind = CommandKind::Mover;
        long long a = 0;
        auto r = std::from_chars(f[2].data(), f[2].data() + f[2].size(), a);
        if (r.ec != std::errc() || r.ptr != f[2].data() + f[2].size() || a < 0 || a > 1000)
          return fail(line_no, col[2], "mover", "expected a mover index in [0, 1000]");
        c.agent = static_cast<int>(a);
        for (int k = 0; k < 2; ++k) {
          double x = 0.0;
          const std::string& v = f[3 + k];
          auto rx = std::from_chars(v.data(), v.data() + v.size(), x);
          if (rx.ec != std::errc() || rx.ptr != v.data() + v.size() || !std::isfinite(x))
            return fail(line_no, col[3 + k], k == 0 ? "x_m" : "y_m", "expected a finite number");
          c.r[k] = x;
        }
      } else if (w == "land" || w == "emergency_stop" || w == "arm" || w == "hand") {
        // hand: an agent taken out of the governor (on) or given back (off), docs/theory.md §15.
        const bool hand = w == "hand";
        if (hand && (f.size() != 4 || (f[3] != "on" && f[3] != "off")))
          return fail(line_no, col[1], "hand", "expected t_s,hand,AGENT,on or t_s,hand,AGENT,off");
        if (!hand && f.size() != 3) return fail(line_no, col[1], w, "expected t_s," + w + ",AGENT");
        if (hand) c.value = f[3] == "on" ? 1.0 : 0.0;
        c.kind = hand          ? CommandKind::Hand
                 : w == "land" ? CommandKind::Land
                 : w == "arm"  ? CommandKind::Arm
                               : CommandKind::EmergencyStop;
        long long a = 0;
        auto r = std::from_chars(f[2].data(), f[2].data() + f[2].size(), a);
        if (r.ec != std::errc() || r.ptr != f[2].data() + f[2].size() || a < 0 || a > 100000000)
          return fail(line_no, col[2], "agent", "expected a non-negative agent index");
        if (num_agents > 0 && a >= num_agents)
          return fail(line_no, col[2], "agent",
                      "agent " + std::to_string(a) + " does not exist; the scenario has " + std::to_string(num_agents) +
                          " agents (indices 0.." + std::to_string(num_agents - 1) + ")");
        c.agent = static_cast<int>(a);
      } else {
        return fail(
            line_no, col[1], "agent",
            "expected an agent index or one of governor, land, emergency_stop, arm, script, mover, hand; got '" + w +
                "'");
      }
      out.push_back(c);
      continue;
    }
    TargetCommand c;
    std::size_t b = 0;
    for (int k = 0; k < 5; ++k) {
      std::size_t e = k < 4 ? line.find(',', b) : line.size();
      if (e == std::string::npos)
        return fail(line_no, static_cast<int>(line.size()) + 1, kCols[k + 1],
                    "expected 5 comma-separated values t_s,agent,x_m,y_m,z_m");
      const char* s0 = line.data() + b;
      const char* s1 = line.data() + e;
      const int col = static_cast<int>(b) + 1;
      if (k == 1) {
        long long a = 0;
        auto r = std::from_chars(s0, s1, a);
        if (r.ec != std::errc() || r.ptr != s1 || a < 0 || a > 100000000)
          return fail(line_no, col, kCols[k], "expected a non-negative agent index");
        if (num_agents > 0 && a >= num_agents)
          return fail(line_no, col, kCols[k],
                      "agent " + std::to_string(a) + " does not exist; the scenario has " + std::to_string(num_agents) +
                          " agents (indices 0.." + std::to_string(num_agents - 1) + ")");
        c.agent = static_cast<int>(a);
      } else {
        double x = 0.0;
        auto r = std::from_chars(s0, s1, x);
        if (r.ec != std::errc() || r.ptr != s1 || !std::isfinite(x))
          return fail(line_no, col, kCols[k], "expected a finite number");
        if (k == 0) {
          if (x < 0.0 || x > 1e7) return fail(line_no, col, kCols[k], "expected a time in [0, 1e7] s");
          if (x < last_t)
            return fail(line_no, col, kCols[k], "times must not decrease (previous line has a later time)");
          c.t = last_t = x;
        } else {
          if (std::abs(x) > 1e4) return fail(line_no, col, kCols[k], "expected a coordinate in [-1e4, 1e4] m");
          c.r[k - 2] = x;
        }
      }
      b = e + 1;
    }
    out.push_back(c);
  }
  if (!header) return fail(0, 0, "header", std::string("missing the header line '") + kHeader + "'");
  return out;
}

std::vector<TargetCommand> read_inputs(const std::string& path, int num_agents, Error& err) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    err.clear();
    err.file = path;
    err.message = "cannot open input file (missing or unreadable)";
    return {};
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return read_inputs_from_string(ss.str(), path, num_agents, err);
}

CommandQueue::CommandQueue(std::vector<TargetCommand> cmds) : cmds_(std::move(cmds)) {
  std::stable_sort(cmds_.begin(), cmds_.end(),
                   [](const TargetCommand& a, const TargetCommand& b) { return a.t < b.t; });
}

int CommandQueue::apply_due(sim::Simulation& sim, InputRecorder* rec,
                            const std::function<void(const TargetCommand&)>& after) {
  // A command of time t applies before the first step whose start time sim.time() is ≥ t.
  const double now = sim.time();
  int n = 0;
  while (next_ < cmds_.size() && cmds_[next_].t <= now) {
    const TargetCommand& c = cmds_[next_++];
    if (apply_command(sim, c)) continue;  // refused: skipped
    if (rec) {
      TargetCommand done = c;
      done.t = now;
      (void)rec->record(done);  // a failed write does not stop the queue
    }
    ++n;
    if (after) after(c);
  }
  return n;
}

}  // namespace derg::scenario
