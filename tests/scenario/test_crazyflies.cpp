// Import of Crazyswarm2 crazyflies.yaml: the real file loads unchanged; precedence robots >
// robot_types > all; disabled robots are skipped; errors point into the crazyflies file.
#include "core/scenario/crazyflies.h"
#include "core/scenario/loader.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <unistd.h>

namespace derg::scenario {
namespace {

const std::string kData = DERG_TEST_DATA;

TEST(Crazyflies, RealCrazyswarm2FileLoadsUnchanged) {
  Error err;
  const CrazyfliesFile f = load_crazyflies(kData + "/crazyswarm2/crazyflies.yaml", {}, err);
  ASSERT_TRUE(err.ok()) << err.str();
  EXPECT_EQ(f.fileversion, 3);
  ASSERT_EQ(f.robots.size(), 2u);
  EXPECT_EQ(f.robots[0].name, "cf231");
  EXPECT_TRUE(f.robots[0].enabled);
  EXPECT_EQ(f.robots[0].type, "cf21");
  EXPECT_EQ(f.robots[0].initial_position, Vec3(0, 0, 0));
  EXPECT_EQ(f.robots[1].name, "cf5");
  EXPECT_FALSE(f.robots[1].enabled);
  EXPECT_EQ(f.robots[1].initial_position, Vec3(0, -0.5, 0));
  EXPECT_EQ(f.robots[0].line, 6);  // "cf231:" entry's value starts on the next line
}

TEST(Crazyflies, ScenarioWithRealFileSkipsDisabledAndStartsLanded) {
  Error err;
  const Scenario sc = load_scenario(kData + "/scenarios/crazyswarm2_real.yaml", err);
  ASSERT_TRUE(err.ok()) << err.str();
  ASSERT_EQ(sc.sim.agents.size(), 1u);  // cf5 is disabled
  EXPECT_EQ(sc.sim.agents[0].name, "cf231");
  EXPECT_TRUE(sc.sim.agents[0].landed);
  // Take-off target at t = 0 to the default height above its floor position.
  ASSERT_EQ(sc.script.size(), 1u);
  EXPECT_EQ(sc.script[0].t, 0.0);
  EXPECT_EQ(sc.script[0].r, Vec3(0, 0, 0.5));
}

TEST(Crazyflies, PrecedenceRobotsOverTypesOverAll) {
  Error err;
  const Scenario sc = load_scenario(kData + "/scenarios/precedence.yaml", err);
  ASSERT_TRUE(err.ok()) << err.str();
  // a (robot enabled), b (type enables), d (robot re-enables a disabled type); c, e disabled.
  ASSERT_EQ(sc.sim.agents.size(), 4u);
  EXPECT_EQ(sc.sim.agents[0].name, "a");
  EXPECT_EQ(sc.sim.agents[1].name, "b");
  EXPECT_EQ(sc.sim.agents[2].name, "d");
  EXPECT_EQ(sc.sim.agents[3].name, "extra");       // agents: come after the crazyflies robots
  EXPECT_EQ(sc.sim.agents[0].params.mass, 0.030);  // robot level
  EXPECT_EQ(sc.sim.agents[1].params.mass, 0.028);  // type level
  EXPECT_EQ(sc.sim.agents[2].params.mass, 0.034);  // type level
  for (int i = 0; i < 3; ++i) EXPECT_EQ(sc.sim.agents[i].params.f_max, 0.16);  // all level
  EXPECT_EQ(sc.sim.agents[3].params.f_max, model::VehicleParams{}.f_max);
  EXPECT_TRUE(sc.sim.agents[0].landed);
  EXPECT_FALSE(sc.sim.agents[3].landed);
}

TEST(Crazyflies, ErrorsPointIntoTheCrazyfliesFile) {
  test::TempDir dir("cf");
  dir.write("cf.yaml", "fileversion: 3\nrobots:\n  x:\n    enabled: true\n    initial_position: [0, 0]\n");
  dir.write("s.yaml", "version: 1\ncrazyflies: cf.yaml\n");
  Error err;
  load_scenario(dir.file("s.yaml"), err);
  ASSERT_FALSE(err.ok());
  EXPECT_EQ(err.file, dir.file("cf.yaml"));
  EXPECT_EQ(err.line, 5);
  EXPECT_EQ(err.column, 23);
  EXPECT_EQ(err.field, "robots.x.initial_position");

  dir.write("cf2.yaml", "robots:\n  x:\n    initial_position: [0, 0, 0]\n    type: nosuch\n");
  dir.write("s2.yaml", "version: 1\ncrazyflies: cf2.yaml\n");
  load_scenario(dir.file("s2.yaml"), err);
  ASSERT_FALSE(err.ok());
  EXPECT_EQ(err.field, "robots.x.type");
  EXPECT_NE(err.message.find("nosuch"), std::string::npos) << err.str();

  // Two robots on the same spot overlap; the error names the second robot's entry.
  dir.write("cf3.yaml", "robots:\n  p:\n    initial_position: [0, 0, 0]\n  q:\n    initial_position: [0.1, 0, 0]\n");
  dir.write("s3.yaml", "version: 1\ncrazyflies: cf3.yaml\n");
  load_scenario(dir.file("s3.yaml"), err);
  ASSERT_FALSE(err.ok());
  EXPECT_EQ(err.file, dir.file("cf3.yaml"));
  EXPECT_EQ(err.field, "robots.q");
  EXPECT_EQ(err.line, 5);
  EXPECT_NE(err.message.find("overlaps"), std::string::npos) << err.str();
}

TEST(Crazyflies, TeleopYamlIsNotACrazyfliesFile) {
  Error err;
  load_crazyflies(kData + "/crazyswarm2/teleop.yaml", {}, err);
  ASSERT_FALSE(err.ok());
  EXPECT_EQ(err.field, "robots");
  EXPECT_NE(err.message.find("missing required field"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace derg::scenario
