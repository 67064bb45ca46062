// A cheap clock for per-call cost diagnostics (e.g. each agent's governor update, thousands per
// step): on x86-64 the time-stamp counter, which runs at a constant rate on current CPUs
// (constant_tsc), read in a few nanoseconds where a steady_clock read through a virtual machine's
// clock source costs tens; calibrated once per process against steady_clock. Elsewhere
// steady_clock itself. Only for measuring, never for simulation time.
#pragma once

#include <chrono>
#include <cstdint>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

namespace derg {

// Current tick count (monotonic on one thread; compare ticks taken on the same thread).
inline std::uint64_t ticks_now() {
#if defined(__x86_64__) || defined(__i386__)
  return __rdtsc();
#else
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
#endif
}

// Seconds per tick (calibrated on first use, about 2 ms, thread-safe).
double seconds_per_tick();

// Seconds between two tick counts (0 if the counter went backwards).
inline double ticks_to_seconds(std::uint64_t t0, std::uint64_t t1) {
  return t1 > t0 ? static_cast<double>(t1 - t0) * seconds_per_tick() : 0.0;
}

}  // namespace derg
