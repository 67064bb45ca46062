// The one error type of scenario, crazyflies.yaml and input-file loading: where (file, line,
// column, YAML path of the field) and what was expected.
#pragma once

#include <string>

namespace derg::scenario {

struct LoadError {
  std::string file;     // path of the file at fault (may be a crazyflies.yaml or an inputs file)
  int line = 0;         // 1-based line, 0 when unknown
  int column = 0;       // 1-based column, 0 when unknown
  std::string field;    // YAML path of the field, e.g. "governor.kappa" or "agents[3].position"
  std::string message;  // what is wrong and what was expected

  bool ok() const { return message.empty(); }
  void clear() { *this = LoadError{}; }
  // "file:line:column: field: message" (parts that are unknown are left out).
  std::string str() const;
};

}  // namespace derg::scenario
