// The swarm split into agents without a transport (core/dds/agent_core.h, swarm_record.h,
// swarm_run.h): agents stepped one by one in this process, exchanging by copy, give the same
// log.csv and summary.json as `derg run`; the coordinator's pair checks find collisions; bad
// commands are refused with a message.
#include <unistd.h>

#include "core/dds/swarm_run.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "tests/dds/summary_compare.h"
#include "tests/scenario/test_util.h"

#include <gtest/gtest.h>

#include <string>

namespace derg::dds {
namespace {

scenario::Scenario load(const std::string& name) {
  Error err;
  scenario::Scenario sc = scenario::load_scenario(std::string(DERG_TEST_DATA) + "/dds/" + name, err);
  EXPECT_TRUE(err.ok()) << err.str();
  return sc;
}

class LocalEquivalence : public ::testing::TestWithParam<const char*> {};

TEST_P(LocalEquivalence, SameLogAndSummaryAsDergRun) {
  test::TempDir dir("dds-local");
  const scenario::Scenario sc = load(GetParam());
  scenario::RunOptions ro;
  ro.out_dir = dir.file("run");
  scenario::RunSummary a, b;
  const Error run_err = scenario::run_scenario(sc, ro, a);
  ASSERT_TRUE(run_err.ok()) << run_err.str();
  LocalAgents agents(sc.sim);
  SwarmRunOptions so;
  so.out_dir = dir.file("local");
  ASSERT_EQ(run_swarm(sc, agents, so, b).message, "");
  const std::string log_a = test::read_file(dir.file("run/log.csv"));
  const std::string log_b = test::read_file(dir.file("local/log.csv"));
  // Not vacuous: rows for the whole run, and pairs close enough for the nearest-neighbour column.
  ASSERT_GT(a.log_rows, 40u * sc.sim.agents.size());
  ASSERT_LT(a.min_separation, 0.5);
  EXPECT_TRUE(log_a == log_b) << "log.csv differs at byte " << first_difference(log_a, log_b);
  EXPECT_EQ(deterministic_summary(test::read_file(dir.file("run/summary.json"))),
            deterministic_summary(test::read_file(dir.file("local/summary.json"))));
  EXPECT_EQ(a.commands_applied, b.commands_applied);
  EXPECT_EQ(a.violations, b.violations);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, LocalEquivalence,
                         ::testing::Values("spheres4.yaml", "tubes4.yaml", "swap16_spheres.yaml", "swap16_tubes.yaml"));

TEST(LocalEquivalence, LandAndEmergencyStopCommandsMatch) {
  test::TempDir dir("dds-land");
  scenario::Scenario sc = load("tubes4.yaml");
  sc.duration = 2.5;
  sc.script.push_back(scenario::agent_command(0.8, scenario::CommandKind::Land, 1));
  sc.script.push_back(scenario::agent_command(1.0, scenario::CommandKind::EmergencyStop, 2));
  scenario::RunOptions ro;
  ro.out_dir = dir.file("run");
  scenario::RunSummary a, b;
  const Error run_err = scenario::run_scenario(sc, ro, a);
  ASSERT_TRUE(run_err.ok()) << run_err.str();
  LocalAgents agents(sc.sim);
  SwarmRunOptions so;
  so.out_dir = dir.file("local");
  ASSERT_EQ(run_swarm(sc, agents, so, b).message, "");
  const std::string log_a = test::read_file(dir.file("run/log.csv"));
  const std::string log_b = test::read_file(dir.file("local/log.csv"));
  EXPECT_TRUE(log_a == log_b) << "log.csv differs at byte " << first_difference(log_a, log_b);
  EXPECT_EQ(a.commands_applied, b.commands_applied);
}

TEST(LocalEquivalence, BiasedMeasurementErrorMatches) {
  test::TempDir dir("dds-bias");
  scenario::Scenario sc = load("spheres4.yaml");
  sc.sim.noise = sim::NoiseConfig{};
  sc.sim.noise.mode = sim::NoiseMode::Bias;
  sc.sim.noise.position_bound = 0.003;
  sc.sim.noise.velocity_bound = 0.01;
  sc.sim.noise.bias_period = 1.0;
  scenario::RunOptions ro;
  ro.out_dir = dir.file("run");
  scenario::RunSummary a, b;
  const Error run_err = scenario::run_scenario(sc, ro, a);
  ASSERT_TRUE(run_err.ok()) << run_err.str();
  LocalAgents agents(sc.sim);
  SwarmRunOptions so;
  so.out_dir = dir.file("local");
  ASSERT_EQ(run_swarm(sc, agents, so, b).message, "");
  const std::string log_a = test::read_file(dir.file("run/log.csv"));
  const std::string log_b = test::read_file(dir.file("local/log.csv"));
  EXPECT_TRUE(log_a == log_b) << "log.csv differs at byte " << first_difference(log_a, log_b);
  // The adversarial direction needs every agent's position: refused by name.
  sc.sim.noise.mode = sim::NoiseMode::Adversarial;
  try {
    AgentCore agent(sc.sim, 0);
    ADD_FAILURE() << "adversarial noise accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("adversarial"), std::string::npos) << e.what();
  }
}

TEST(SwarmRecord, FindsACollisionBetweenTwoAgents) {
  scenario::Scenario sc = load("tubes4.yaml");
  sc.sim.agents.resize(2);
  SwarmRecord rec(sc);
  std::vector<AgentPart> parts(2);
  const Vec3 a(0.0, 0.0, 1.0), b(0.15, 0.0, 1.0);  // 0.15 m < 2R = 0.2 m
  for (int i = 0; i < 2; ++i) {
    parts[i].rec.p = i == 0 ? a : b;
    parts[i].rec.wall_clearance = 0.5;
    parts[i].sub.assign(2, parts[i].rec.p);
  }
  const sim::StepRecord& r = rec.step(0, parts, 0.0);
  ASSERT_FALSE(r.violations.empty());
  EXPECT_TRUE(r.agents[0].violation && r.agents[1].violation);
  EXPECT_EQ(r.agents[0].nearest_id, 1);
  EXPECT_NEAR(r.agents[0].nearest, 0.15, 1e-12);
  EXPECT_NEAR(r.min_separation, 0.15, 1e-12);
  EXPECT_EQ(rec.summary().violations, r.violations.size());
  // Apart again: no new violation.
  parts[1].rec.p = parts[1].sub[0] = parts[1].sub[1] = Vec3(0.8, 0.0, 1.0);
  const std::uint64_t before = rec.summary().violations;
  rec.step(1, parts, 0.0);
  EXPECT_EQ(rec.summary().violations, before);
}

TEST(AgentCore, RefusesCommandsItCannotCarry) {
  const scenario::Scenario sc = load("tubes4.yaml");
  AgentCore agent(sc.sim, 2);
  EXPECT_NE(agent.apply(scenario::TargetCommand{0.0, 1, Vec3(0, 0, 1)}).message.find("agent 1"), std::string::npos);
  EXPECT_NE(agent.apply(scenario::TargetCommand{0.0, 2, Vec3(0, std::nan(""), 1)}).message.find("not finite"),
            std::string::npos);
  EXPECT_NE(agent.apply(scenario::agent_command(0.0, scenario::CommandKind::Arm, 2)).message.find("not carried"),
            std::string::npos);
  EXPECT_EQ(agent.apply(scenario::TargetCommand{0.0, 2, Vec3(0, 0, 1)}).message, "");
  EXPECT_THROW(AgentCore(sc.sim, 4), std::invalid_argument);
}

TEST(SwarmRun, ScriptWithAGovernorChangeIsRefusedByName) {
  scenario::Scenario sc = load("tubes4.yaml");
  sc.script.push_back(scenario::governor_command(0.5, 0, 1.0));
  const std::string e = check_script(sc, true);
  EXPECT_NE(e.find("governor"), std::string::npos) << e;
  EXPECT_NE(e.find("0.5"), std::string::npos) << e;
  LocalAgents agents(sc.sim);
  scenario::RunSummary out;
  EXPECT_EQ(run_swarm(sc, agents, SwarmRunOptions{}, out).message, e);
}

// The hexrotor's six motors do not fit derg's wire (docs/dds.md "Limits"): refused by name, before
// anything flies; an F450 scenario passes the check.
TEST(SwarmRun, HexrotorScenarioIsRefusedByName) {
  Error err;
  scenario::Scenario sc = scenario::load_scenario(test::asset("hexrotor.yaml"), err);
  ASSERT_TRUE(err.ok()) << err.str();
  const std::string e = check_script(sc, false);
  EXPECT_NE(e.find("hexrotor"), std::string::npos) << e;
  LocalAgents agents(sc.sim);
  scenario::RunSummary out;
  EXPECT_EQ(run_swarm(sc, agents, SwarmRunOptions{}, out).message, e);
  const scenario::Scenario f450 = scenario::load_scenario(test::asset("f450_outdoor.yaml"), err);
  ASSERT_TRUE(err.ok()) << err.str();
  EXPECT_EQ(check_script(f450, true), "");
}

}  // namespace
}  // namespace derg::dds
