#include "core/common/error.h"

namespace derg {

std::string Error::str() const {
  std::string s;
  if (!file.empty() || line > 0) {
    s.append(file.empty() ? std::string("<input>") : file);
    if (line > 0) s.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
    s.append(": ");
  }
  if (!field.empty()) s.append(field).append(": ");
  s.append(message);
  return s;
}

}  // namespace derg
