// Option parsing shared by the benchmark commands (cmd_bench.cpp, cmd_bench_swap.cpp).
#pragma once

#include "core/governor/governor_config.h"

#include <cstdlib>
#include <string>
#include <vector>

namespace derg::app {

// "N[,N...]" of whole numbers in [1, max] into out; false (out unspecified) on anything else.
inline bool parse_int_list(const char* arg, long max, std::vector<int>& out) {
  out.clear();
  const std::string s(arg);
  std::size_t pos = 0;
  while (pos <= s.size()) {
    const std::size_t comma = s.find(',', pos);
    const std::string tok = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    const long v = std::strtol(tok.c_str(), &end, 10);
    if (tok.empty() || *end != '\0' || v < 1 || v > max) return false;
    out.push_back(static_cast<int>(v));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return !out.empty();
}

// A DSM name, or "all", into the list of DSM types; false when nothing matches.
inline bool parse_dsm_list(const std::string& name, std::vector<governor::DsmType>& out) {
  out.clear();
  for (int k = 0; k < static_cast<int>(governor::kDsmTypeNames.size()); ++k)
    if (name == "all" || name == governor::kDsmTypeNames[static_cast<std::size_t>(k)])
      out.push_back(static_cast<governor::DsmType>(k));
  return !out.empty();
}

}  // namespace derg::app
