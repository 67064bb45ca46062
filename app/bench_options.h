// Option parsing shared by the benchmark commands (cmd_bench.cpp, cmd_bench_swap.cpp).
#pragma once

#include "core/governor/governor_config.h"

#include <cstdio>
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

// The value after option argv[i] (i advances to it); null and "derg bench: OPT needs a value" on
// stderr when there is none.
inline const char* option_value(int argc, char** argv, int& i, const char* opt) {
  if (i + 1 >= argc) {
    std::fprintf(stderr, "derg bench: %s needs a value\n", opt);
    return nullptr;
  }
  return argv[++i];
}

// The number in v into out when it reads whole and lies in [lo, hi] (lo excluded when lo_open);
// otherwise "derg bench: OPT expects EXPECTS, got 'v'" on stderr and false.
inline bool parse_number_option(const char* opt, const char* v, double lo, double hi, bool lo_open, const char* expects,
                                double& out) {
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (*end != '\0' || !(lo_open ? x > lo : x >= lo) || !(x <= hi)) {
    std::fprintf(stderr, "derg bench: %s expects %s, got '%s'\n", opt, expects, v);
    return false;
  }
  out = x;
  return true;
}

// The whole number in v into out when it lies in [lo, hi]; otherwise the message as above.
inline bool parse_whole_option(const char* opt, const char* v, long lo, long hi, const char* expects, int& out) {
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0' || x < lo || x > hi) {
    std::fprintf(stderr, "derg bench: %s expects %s, got '%s'\n", opt, expects, v);
    return false;
  }
  out = static_cast<int>(x);
  return true;
}

// --dsm NAME|all into out; otherwise the message naming the DSMs.
inline bool parse_dsm_option(const char* v, std::vector<governor::DsmType>& out) {
  if (parse_dsm_list(v, out)) return true;
  std::fprintf(stderr,
               "derg bench: --dsm expects lyapunov, optimal_lyapunov, trajectory, invariance or all, got '%s'\n", v);
  return false;
}

}  // namespace derg::app
