// The one error type of derg's libraries (docs/errors.md): what is wrong and, for errors in a
// file, where (file, line, column, dotted path of the field).
#pragma once

#include <string>
#include <utility>

namespace derg {

// A fallible function with no other result returns an Error (empty when it succeeded); one with
// a result returns the result and fills an `Error&` last parameter (docs/errors.md). The type is
// [[nodiscard]]: a returned Error that is ignored is a compiler warning.
struct [[nodiscard]] Error {
  std::string message;  // what is wrong and what was expected; empty: no error
  std::string file;     // path of the file at fault, if any
  int line = 0;         // 1-based line in that file, 0 when unknown
  int column = 0;       // 1-based column in that file, 0 when unknown
  std::string field;    // dotted path of the field, e.g. "governor.kappa" or "agents[3].position"

  Error() = default;
  explicit Error(std::string msg) : message(std::move(msg)) {}

  bool ok() const { return message.empty(); }
  // True when there is an error, so that `if (Error e = f()) …` reads "if f failed".
  explicit operator bool() const { return !ok(); }
  void clear() { *this = Error{}; }
  // "file:line:column: field: message". Unknown parts are left out; a position without a file
  // is written "<input>:line:column".
  std::string str() const;
};

}  // namespace derg
