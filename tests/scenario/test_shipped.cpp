// Every shipped scenario (assets/scenarios) runs headless to its end with zero safety violations.
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace derg::scenario {
namespace {

class Shipped : public ::testing::TestWithParam<const char*> {};

TEST_P(Shipped, RunsWithZeroViolations) {
  Error err;
  const Scenario sc = load_scenario(test::asset(GetParam()), err);
  ASSERT_TRUE(err.ok()) << err.str();
  RunOptions o;  // no output folder: nothing written
  RunSummary s;
  ASSERT_EQ(run_scenario(sc, o, s).message, "");
  std::printf("%s", summary_text(s).c_str());
  EXPECT_GT(s.commands_applied, 0u);
  EXPECT_EQ(s.violations, 0u) << "min separation " << s.min_separation << " m, min clearance " << s.min_clearance
                              << " m";
  EXPECT_GE(s.min_clearance, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Assets, Shipped,
                         ::testing::Values("default.yaml", "letters9.yaml", "swap16.yaml", "swap32.yaml",
                                           "cylinders.yaml", "crazyswarm_lab.yaml", "swarm100.yaml", "swarm512.yaml",
                                           "f450_outdoor.yaml", "hexrotor.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           std::string n = i.param;
                           n = n.substr(0, n.find('.'));
                           return n;
                         });

}  // namespace
}  // namespace derg::scenario
