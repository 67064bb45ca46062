// Soak (core/scenario/soak.h): the default scenario flown for a few simulated minutes with its
// script looping and seeded random drags: finite states, unit quaternions, no violation, flat
// memory. The hour-long soak is `derg soak assets/scenarios/default.yaml --duration 3600`.
#include "core/scenario/loader.h"
#include "core/scenario/soak.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace derg::scenario {
namespace {

TEST(Soak, DefaultScenarioMinutesWithRandomDrags) {
  Error err;
  const Scenario sc = load_scenario(test::asset("default.yaml"), err);
  ASSERT_TRUE(err.ok()) << err.str();
  SoakOptions o;
  o.duration = 150.0;  // s: five loops of the 28 s script and the start of a sixth
  o.warmup = 30.0;
  o.seed = 4;
  SoakResult r;
  ASSERT_EQ(run_soak(sc, o, r).message, "");
  SCOPED_TRACE(soak_summary_text(r));
  EXPECT_NEAR(r.sim_time, 150.0, 1e-6);
  EXPECT_EQ(r.loops, 6);
  EXPECT_GT(r.drags, 20u);
  EXPECT_GE(r.checks, 1500u);
  EXPECT_EQ(r.nan_states, 0u);
  // The physics renormalises q after each integration step (measured max |‖q‖ − 1| = 1.1e-16).
  EXPECT_LT(r.max_quat_error, 1e-12);
  EXPECT_EQ(r.violations, 0u);
  EXPECT_GE(r.min_margin, 0.0);
  // Memory: what the process holds after the warm-up does not grow (`derg soak --duration 3600`
  // measured +60 KiB from 30 s to the end of the hour, the same as over 300 s; the bound is 256 KiB).
  ASSERT_GT(r.rss_warm, 0u);
  EXPECT_LE(r.rss_end, r.rss_warm + 256u * 1024u);
  EXPECT_LE(r.rss_max, r.rss_warm + 256u * 1024u);
}

TEST(Soak, BadOptionsAreNamed) {
  Error err;
  const Scenario sc = load_default_scenario(err);
  ASSERT_TRUE(err.ok());
  SoakResult r;
  std::string error;
  SoakOptions o;
  o.duration = -1.0;
  error = run_soak(sc, o, r).message;
  EXPECT_FALSE(error.empty());
  EXPECT_NE(error.find("soak duration must be in (0, 1e6] s, got -1"), std::string::npos) << error;
  o = SoakOptions{};
  o.drag_gap = 0.0;
  error = run_soak(sc, o, r).message;
  EXPECT_FALSE(error.empty());
  EXPECT_NE(error.find("drag gap"), std::string::npos) << error;
  o = SoakOptions{};
  o.duration = 10.0;
  o.warmup = 10.0;
  error = run_soak(sc, o, r).message;
  EXPECT_FALSE(error.empty());
  EXPECT_NE(error.find("warm-up must be in [0, duration)"), std::string::npos) << error;
}

}  // namespace
}  // namespace derg::scenario
