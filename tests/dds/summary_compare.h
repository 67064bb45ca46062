// Comparing two runs' outputs: summary.json without its wall-clock fields (and without the DDS
// section), and where two logs first differ.
#pragma once

#include <algorithm>
#include <regex>
#include <sstream>
#include <string>

namespace derg::dds {

// summary.json with the wall-clock timing fields and the "dds" member removed.
inline std::string deterministic_summary(const std::string& js) {
  static const std::regex timing(
      R"re("(wall_time_s|real_time_factor|step_time_mean_s|step_time_max_s|governor_time_mean_s|governor_time_max_s|governor_step_time_mean_s|governor_step_time_max_s)": [^,}\n]*,? ?)re");
  static const std::regex dds_member(R"re(,\n  "dds": \{.*\}\n\})re");
  std::string s = std::regex_replace(js, dds_member, "\n}");
  return std::regex_replace(s, timing, "");
}

inline std::string first_difference(const std::string& a, const std::string& b) {
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  if (i == a.size() && i == b.size()) return "none";
  const std::size_t line = static_cast<std::size_t>(std::count(a.begin(), a.begin() + static_cast<long>(i), '\n')) + 1;
  std::ostringstream o;
  o << i << " (line " << line << ")";
  return o.str();
}

}  // namespace derg::dds
