#include "core/common/rng.h"

#include <cmath>
#include <numbers>

namespace derg {

double standard_normal(std::uint64_t h1, std::uint64_t h2) {
  const double u1 = 1.0 - u01(h1);  // (0, 1]: log is finite
  const double u2 = u01(h2);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace derg
