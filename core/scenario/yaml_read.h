// Internal to derg::scenario: strict, position-aware reading of yaml-cpp nodes. Every reader
// knows its file and YAML path; on bad input it throws LoadFailure carrying an Error with
// file:line:column, the path and what was expected. The public entry points (loader.h,
// inputs.h) catch it; it never leaves the library.
#pragma once

#include "core/common/error.h"
#include "core/common/types.h"

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace derg::scenario::detail {

struct LoadFailure {
  Error err;
};

// Closed or open numeric interval [lo, hi] / (lo, hi] etc.
struct Range {
  double lo = -1e300, hi = 1e300;
  bool lo_open = false, hi_open = false;
  bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  std::string str() const;
};
inline Range closed(double lo, double hi) { return {lo, hi, false, false}; }
inline Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
inline Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }

// A node with its file and YAML path.
struct Cur {
  const std::string* file = nullptr;
  YAML::Node node;
  std::string path;  // e.g. "governor.kappa", "agents[2]"; "" for the document root
  // Assigning a YAML::Node rebinds the node inside the document: never assign cursors.
  Cur& operator=(const Cur&) = delete;

  // Throws a LoadFailure at this node's position.
  [[noreturn]] void fail(const std::string& msg) const;
  // Throws at the position of `mark_node` (e.g. a key) with this cursor's path.
  [[noreturn]] void fail_at(const YAML::Node& mark_node, const std::string& field, const std::string& msg) const;
  std::string sub(const std::string& key) const { return path.empty() ? key : path + "." + key; }
  std::string idx(std::size_t i) const { return path + "[" + std::to_string(i) + "]"; }

  // Requires a mapping whose keys are all in `allowed`, scalar and unique.
  void expect_map(std::span<const char* const> allowed) const;
  void expect_map(std::initializer_list<const char*> allowed) const {
    expect_map(std::span<const char* const>(allowed.begin(), allowed.size()));
  }
  // Requires a mapping with unique scalar keys (any names).
  void expect_map_any() const;
  // Requires a sequence of at most max_len elements.
  void expect_seq(std::size_t max_len) const;
  std::size_t size() const { return node.size(); }
  // Child by key (mapping) or index (sequence); nullopt when the key is absent.
  std::optional<Cur> get(const char* key) const;
  Cur need(const char* key) const;  // like get(), but a missing key is an error
  Cur at(std::size_t i) const;
  // Keys of a mapping, in file order, with their cursors.
  std::vector<std::pair<std::string, Cur>> items() const;

  // Scalars. Numbers must be finite and inside `r`; quoted strings are not numbers.
  double as_double(const Range& r) const;
  std::int64_t as_int(std::int64_t lo, std::int64_t hi) const;
  std::uint64_t as_u64() const;

 private:
  template <class T>
  T parse_integer(const std::string& range) const;

 public:
  bool as_bool() const;
  std::string as_string() const;
  // A sequence of exactly three numbers in r.
  Vec3 as_vec3(const Range& r) const;
  // One of the names; returns its index.
  int as_enum(std::span<const char* const> names) const;
  int as_enum(std::initializer_list<const char*> names) const {
    return as_enum(std::span<const char* const>(names.begin(), names.size()));
  }

  // Optional fields: leave `out` unchanged when the key is absent.
  void opt(const char* key, double& out, const Range& r) const;
  void opt(const char* key, bool& out) const;
  void opt(const char* key, std::string& out) const;
  void opt(const char* key, Vec3& out, const Range& r) const;
};

// Parses text; a syntax error becomes a LoadFailure at the parser's mark.
YAML::Node parse_yaml(const std::string& text, const std::string& file);
// Reads a whole file (bounded size); a missing file becomes a LoadFailure.
std::string read_text_file(const std::string& path, const std::string& field, std::size_t max_bytes);

// Number formatting for messages (shortest form that round-trips).
std::string fmt(double x);

}  // namespace derg::scenario::detail
