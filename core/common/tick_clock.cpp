#include "core/common/tick_clock.h"

namespace derg {

double seconds_per_tick() {
#if defined(__x86_64__) || defined(__i386__)
  static const double s = [] {
    using clock = std::chrono::steady_clock;
    const auto c0 = clock::now();
    const std::uint64_t t0 = ticks_now();
    auto c1 = c0;
    while (c1 - c0 < std::chrono::milliseconds(2)) c1 = clock::now();
    const std::uint64_t t1 = ticks_now();
    const double dt = std::chrono::duration<double>(c1 - c0).count();
    return t1 > t0 ? dt / static_cast<double>(t1 - t0) : 1e-9;
  }();
  return s;
#else
  return 1e-9;
#endif
}

}  // namespace derg
