#include "core/scenario/inputs.h"

#include "core/sim/simulation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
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

std::string format_command(const TargetCommand& c) {
  std::string s;
  append_num(s, c.t);
  s += ',';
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

bool InputRecorder::open(const std::string& path, std::string& error) {
  if (f_) {
    std::fclose(f_);
    f_ = nullptr;
  }
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) {
    error = "cannot create input recording '" + path + "'";
    return false;
  }
  path_ = path;
  count_ = 0;
  if (std::fprintf(f_, "# derg inputs v1\n%s\n", kHeader) < 0 || std::fflush(f_) != 0) {
    error = "cannot write to '" + path + "'";
    return false;
  }
  return true;
}

bool InputRecorder::record(const TargetCommand& c, std::string& error) {
  if (!f_) {
    error = "input recorder is not open";
    return false;
  }
  if (!std::isfinite(c.t) || c.t < 0.0 || !c.r.allFinite() || c.agent < 0) {
    error = "refusing to record a command with a negative or non-finite time, agent or target";
    return false;
  }
  const std::string line = format_command(c) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), f_) != line.size() || std::fflush(f_) != 0) {
    error = "write to '" + path_ + "' failed";
    return false;
  }
  ++count_;
  return true;
}

bool InputRecorder::close(std::string& error) {
  if (!f_) return true;
  const bool ok = std::fflush(f_) == 0;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) {
    error = "closing '" + path_ + "' failed";
    return false;
  }
  return true;
}

std::vector<TargetCommand> read_inputs_from_string(const std::string& text, const std::string& name,
                                                   int num_agents, LoadError& err) {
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
      if (line != kHeader)
        return fail(line_no, 1, "header", std::string("expected the header line '") + kHeader + "'");
      header = true;
      continue;
    }
    if (out.size() >= 10000000) return fail(line_no, 1, "", "more than 10^7 commands");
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
                      "agent " + std::to_string(a) + " does not exist; the scenario has " +
                          std::to_string(num_agents) + " agents (indices 0.." +
                          std::to_string(num_agents - 1) + ")");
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

std::vector<TargetCommand> read_inputs(const std::string& path, int num_agents, LoadError& err) {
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

int CommandQueue::apply_due(sim::Simulation& sim, InputRecorder* rec) {
  // A command of time t applies before the first step whose start time sim.time() is ≥ t.
  const double now = sim.time();
  int n = 0;
  std::string err;
  while (next_ < cmds_.size() && cmds_[next_].t <= now) {
    const TargetCommand& c = cmds_[next_++];
    if (c.agent < 0 || c.agent >= sim.num_agents()) continue;
    if (!sim.set_target(c.agent, c.r)) continue;
    if (rec) rec->record(TargetCommand{now, c.agent, c.r}, err);
    ++n;
  }
  return n;
}

}  // namespace derg::scenario
