// The cheap clock behind the per-agent governor times: calibrated ticks measure the same
// intervals as steady_clock.
#include "core/common/tick_clock.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace derg;

TEST(TickClock, MeasuresWhatSteadyClockMeasures) {
  EXPECT_GT(seconds_per_tick(), 0.0);
  for (const int ms : {5, 30}) {
    const auto c0 = std::chrono::steady_clock::now();
    const std::uint64_t t0 = ticks_now();
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    const std::uint64_t t1 = ticks_now();
    const double ref = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    const double got = ticks_to_seconds(t0, t1);
    // Same interval within 10 % (the two reads are not simultaneous: a little slack on top).
    EXPECT_NEAR(got, ref, 0.1 * ref + 2e-4) << ms << " ms";
  }
  EXPECT_EQ(ticks_to_seconds(10, 5), 0.0);
}
