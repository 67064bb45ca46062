#include "core/scenario/yaml_read.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace derg::scenario::detail {

namespace {

Error make_error(const std::string* file, const YAML::Node& n, const std::string& field, const std::string& msg) {
  Error e;
  e.file = file ? *file : std::string();
  if (n.IsDefined()) {
    const YAML::Mark m = n.Mark();
    if (m.line >= 0) {
      e.line = m.line + 1;
      e.column = m.column + 1;
    }
  }
  e.field = field;
  e.message = msg;
  return e;
}

std::string kind_of(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "nothing";
  }
}

// A scalar written in quotes (yaml-cpp tags non-plain scalars "!").
bool quoted(const YAML::Node& n) { return n.Tag() == "!"; }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

std::string Range::str() const {
  std::string s = lo_open ? "(" : "[";
  s += lo <= -1e299 ? std::string("-inf") : fmt(lo);
  s += ", ";
  s += hi >= 1e299 ? std::string("inf") : fmt(hi);
  s += hi_open ? ")" : "]";
  return s;
}

std::string fmt(double x) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

void Cur::fail(const std::string& msg) const { throw LoadFailure{make_error(file, node, path, msg)}; }

void Cur::fail_at(const YAML::Node& mark_node, const std::string& field, const std::string& msg) const {
  throw LoadFailure{make_error(file, mark_node, field, msg)};
}

void Cur::expect_map_any() const {
  if (!node.IsMap()) fail("expected a mapping (key: value), got " + kind_of(node));
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node k = it->first;
    if (!k.IsScalar()) fail_at(k, path, "expected a plain key, got " + kind_of(k));
    if (!seen.insert(k.Scalar()).second) fail_at(k, sub(k.Scalar()), "duplicate key '" + k.Scalar() + "'");
  }
}

void Cur::expect_map(std::span<const char* const> allowed) const {
  expect_map_any();
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node k = it->first;
    const std::string& key = k.Scalar();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail_at(k, sub(key), "unknown field '" + key + "'; expected one of: " + list);
    }
  }
}

void Cur::expect_seq(std::size_t max_len) const {
  if (!node.IsSequence()) fail("expected a list, got " + kind_of(node));
  if (node.size() > max_len)
    fail("list has " + std::to_string(node.size()) + " entries; at most " + std::to_string(max_len) + " are allowed");
}

std::optional<Cur> Cur::get(const char* key) const {
  if (!node.IsMap()) fail("expected a mapping (key: value), got " + kind_of(node));
  const YAML::Node& cn = node;
  for (auto it = cn.begin(); it != cn.end(); ++it)
    if (it->first.IsScalar() && it->first.Scalar() == key) {
      return Cur{file, it->second, sub(key)};
    }
  return std::nullopt;
}

Cur Cur::need(const char* key) const {
  auto c = get(key);
  if (!c) fail_at(node, sub(key), std::string("missing required field '") + key + "'");
  return *c;
}

Cur Cur::at(std::size_t i) const { return Cur{file, node[i], idx(i)}; }

std::vector<std::pair<std::string, Cur>> Cur::items() const {
  expect_map_any();
  std::vector<std::pair<std::string, Cur>> out;
  for (auto it = node.begin(); it != node.end(); ++it)
    out.emplace_back(it->first.Scalar(), Cur{file, it->second, sub(it->first.Scalar())});
  return out;
}

double Cur::as_double(const Range& r) const {
  if (!node.IsScalar()) fail("expected a number in " + r.str() + ", got " + kind_of(node));
  if (quoted(node)) fail("expected a number in " + r.str() + ", got the quoted string '" + node.Scalar() + "'");
  std::string s = node.Scalar();
  const std::string ls = lower(s);
  if (ls == ".nan" || ls == "nan" || ls == "+nan" || ls == "-nan")
    fail("NaN is not allowed; expected a finite number in " + r.str());
  if (ls == ".inf" || ls == "+.inf" || ls == "-.inf" || ls == "inf" || ls == "+inf" || ls == "-inf" ||
      ls == "infinity" || ls == "+infinity" || ls == "-infinity")
    fail("infinity is not allowed; expected a finite number in " + r.str());
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  double x = 0.0;
  auto res = std::from_chars(b, e, x);
  if (res.ec == std::errc::result_out_of_range)
    fail("number '" + s + "' is too large; expected a finite number in " + r.str());
  if (res.ec != std::errc() || res.ptr != e || b == e) fail("expected a number in " + r.str() + ", got '" + s + "'");
  if (!std::isfinite(x)) fail("expected a finite number in " + r.str() + ", got '" + s + "'");
  if (!r.contains(x)) fail("value " + s + " is out of range; expected a number in " + r.str());
  return x;
}

// Reads an unquoted integer scalar of type T ("+" allowed); `range` names the valid values in
// the messages.
template <class T>
T Cur::parse_integer(const std::string& range) const {
  if (!node.IsScalar() || quoted(node)) fail("expected an integer in " + range + ", got " + kind_of(node));
  const std::string& s = node.Scalar();
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  T x = 0;
  auto res = std::from_chars(b, e, x);
  if (res.ec == std::errc::result_out_of_range)
    fail("integer '" + s + "' is too large; expected an integer in " + range);
  if (res.ec != std::errc() || res.ptr != e || b == e) fail("expected an integer in " + range + ", got '" + s + "'");
  return x;
}

std::int64_t Cur::as_int(std::int64_t lo, std::int64_t hi) const {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const std::int64_t x = parse_integer<std::int64_t>(range);
  if (x < lo || x > hi) fail("value " + node.Scalar() + " is out of range; expected an integer in " + range);
  return x;
}

std::uint64_t Cur::as_u64() const { return parse_integer<std::uint64_t>("[0, 18446744073709551615]"); }

bool Cur::as_bool() const {
  if (node.IsScalar() && !quoted(node)) {
    const std::string s = lower(node.Scalar());
    if (s == "true") return true;
    if (s == "false") return false;
  }
  fail("expected true or false, got " + kind_of(node));
}

std::string Cur::as_string() const {
  if (!node.IsScalar()) fail("expected a string, got " + kind_of(node));
  return node.Scalar();
}

Vec3 Cur::as_vec3(const Range& r) const {
  if (!node.IsSequence() || node.size() != 3)
    fail("expected a list of three numbers [x, y, z], got " +
         (node.IsSequence() ? "a list of " + std::to_string(node.size()) : kind_of(node)));
  return Vec3(at(0).as_double(r), at(1).as_double(r), at(2).as_double(r));
}

int Cur::as_enum(std::span<const char* const> names) const {
  std::string list;
  for (const char* a : names) list += std::string(list.empty() ? "" : ", ") + a;
  if (node.IsScalar()) {
    int i = 0;
    for (const char* a : names) {
      if (node.Scalar() == a) return i;
      ++i;
    }
  }
  fail("expected one of: " + list + "; got " + kind_of(node));
}

void Cur::opt(const char* key, double& out, const Range& r) const {
  if (auto c = get(key)) out = c->as_double(r);
}
void Cur::opt(const char* key, bool& out) const {
  if (auto c = get(key)) out = c->as_bool();
}
void Cur::opt(const char* key, std::string& out) const {
  if (auto c = get(key)) out = c->as_string();
}
void Cur::opt(const char* key, Vec3& out, const Range& r) const {
  if (auto c = get(key)) out = c->as_vec3(r);
}

namespace {

// Deepest nesting of flow collections ([ and {) outside comments and quotes, with the position
// where the limit is first exceeded. yaml-cpp parses nesting recursively: bound it first.
bool nesting_ok(const std::string& text, int limit, int& line, int& col) {
  int depth = 0;
  line = 1;
  col = 0;
  char quote = 0;
  bool comment = false;
  for (char c : text) {
    ++col;
    if (c == '\n') {
      ++line;
      col = 0;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '#') comment = true;
    else if (c == '"' || c == '\'') quote = c;
    else if (c == '[' || c == '{') {
      if (++depth > limit) return false;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return true;
}

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  int line = 0, col = 0;
  if (!nesting_ok(text, 64, line, col)) {
    Error e;
    e.file = file;
    e.line = line;
    e.column = col;
    e.message = "lists or mappings nested more than 64 deep";
    throw LoadFailure{e};
  }
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& ex) {
    Error e;
    e.file = file;
    if (ex.mark.line >= 0) {
      e.line = ex.mark.line + 1;
      e.column = ex.mark.column + 1;
    }
    e.message = "YAML syntax error: " + ex.msg;
    throw LoadFailure{e};
  }
}

std::string read_text_file(const std::string& path, const std::string& field, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Error e;
    e.file = path;
    e.field = field;
    e.message = "cannot open the file (missing or unreadable)";
    throw LoadFailure{e};
  }
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      Error e;
      e.file = path;
      e.field = field;
      e.message = "file is larger than " + std::to_string(max_bytes) + " bytes";
      throw LoadFailure{e};
    }
  }
  return text;
}

}  // namespace derg::scenario::detail
