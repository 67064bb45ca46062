// Non-cooperative movers (docs/theory.md §15): a person walking through a hovering swarm and a
// hand-flown drone driven at governed ones, in closed loop, with the distances measured; a mover
// beyond its bound is reported; recorded drags replay bit for bit; bad fields are refused by name.
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/runner.h"
#include "core/scenario/session.h"
#include "core/sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace derg::scenario {
namespace {

Scenario load(const std::string& text) {
  Error e;
  Scenario sc = load_scenario_from_string(text, "movers.yaml", e);
  EXPECT_TRUE(e.ok()) << e.str();
  return sc;
}

// Four drones hovering in a square; a person walks straight between them at its speed bound.
constexpr const char* kWalk = R"(version: 1
name: walk
duration: 16
agents:
  - {name: a, position: [-0.5, -0.5, 1.0]}
  - {name: b, position: [0.5, -0.5, 1.0]}
  - {name: c, position: [-0.5, 0.5, 1.0]}
  - {name: d, position: [0.5, 0.5, 1.2]}
movers:
  - name: walker
    radius: 0.25
    height: 1.8
    max_speed: 0.5
    path:
      - {t: 1.0, at: [-1.8, 0.1]}
      - {t: 8.2, at: [1.8, 0.1]}
)";

struct Measured {
  std::uint64_t violations = 0, exceeded = 0, cornered = 0;
  double min_mover_clearance = 1e9, min_separation = 1e9;
  double max_home_error = 0.0;  // largest ‖p − p0‖ of the governed agents at the end, m
};

Measured fly(const Scenario& sc, const std::vector<TargetCommand>& inputs = {}) {
  Session s(sc, SessionOptions{true, inputs});
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * sc.sim.control_rate - 1e-9));
  Measured m;
  for (std::uint64_t k = 0; k < steps; ++k) {
    s.step();
    const sim::StepRecord& r = s.sim().record();
    m.violations += r.violations.size();
    m.min_mover_clearance = std::min(m.min_mover_clearance, r.min_mover_clearance);
    m.min_separation = std::min(m.min_separation, r.min_separation);
  }
  m.exceeded = s.sim().mover_bound_exceeded();
  m.cornered = s.sim().mover_cornered();
  for (int i = 0; i < s.sim().num_agents(); ++i)
    if (!sc.sim.agents[i].hand_flown.on)
      m.max_home_error = std::max(m.max_home_error, (s.sim().states()[i].p - s.sim().targets()[i]).norm());
  return m;
}

// The live session's recorded commands through the input file's text and back, replayed: every
// step's agents and movers equal the live ones bit for bit. Returns the file's text.
std::string expect_replay_bit_for_bit(const Scenario& sc, const Session& live,
                                      const std::vector<sim::StepRecord>& recs) {
  std::string file = "# derg inputs v2\nt_s,agent,x_m,y_m,z_m\n";
  for (const TargetCommand& c : live.recorded()) file += format_command(c) + "\n";
  Error err;
  const std::vector<TargetCommand> back = read_inputs_from_string(file, "in.csv", sc.sim.agents.size(), err);
  EXPECT_TRUE(err.ok()) << err.str();
  EXPECT_EQ(back.size(), live.recorded().size());
  Session replay(sc, SessionOptions{true, back});
  for (std::size_t k = 0; k < recs.size(); ++k) {
    replay.step();
    const sim::StepRecord& r = replay.sim().record();
    for (std::size_t i = 0; i < r.agents.size(); ++i) {
      EXPECT_EQ(r.agents[i].p, recs[k].agents[i].p) << "step " << k << " agent " << i;
      EXPECT_EQ(r.agents[i].v, recs[k].agents[i].v) << "step " << k << " agent " << i;
    }
    EXPECT_EQ(r.movers.size(), recs[k].movers.size()) << "step " << k;
    for (std::size_t m = 0; m < std::min(r.movers.size(), recs[k].movers.size()); ++m)
      EXPECT_EQ(r.movers[m].p, recs[k].movers[m].p) << "step " << k << " mover " << m;
    if (::testing::Test::HasFailure()) break;  // one step's differences are enough to read
  }
  return file;
}

TEST(Movers, PersonWalkingThroughTheSwarmAtItsBoundTouchesNoDrone) {
  const Scenario sc = load(kWalk);
  const Measured m = fly(sc);
  EXPECT_EQ(m.violations, 0u);
  EXPECT_EQ(m.exceeded, 0u);
  EXPECT_EQ(m.cornered, 0u);
  // Body to body (capsule to sphere) at every step end: strictly positive.
  EXPECT_GT(m.min_mover_clearance, 0.0);
  EXPECT_LT(m.min_mover_clearance, 0.5);  // the person did pass close: the test means something
  // Afterwards every drone is back at its target (it had to leave it: see the next test).
  EXPECT_LT(m.max_home_error, 0.05);
}

TEST(Movers, WithoutTheGovernorAPersonOnTheDronesRowHitsThem) {
  // Direct mode, the person walking along the row of drones a and b: the check sees the contact
  // (the metric and the violations are live, not always zero).
  std::string text = kWalk;
  for (const char* y : {"[-1.8, 0.1]", "[1.8, 0.1]"}) {
    std::string to = y;
    to.replace(to.find("0.1"), 3, "-0.5");
    text.replace(text.find(y), std::string(y).size(), to);
  }
  Scenario sc = load(text);
  sc.sim.use_governor = false;
  const Measured m = fly(sc);
  EXPECT_GT(m.violations, 0u);
  EXPECT_LT(m.min_mover_clearance, 0.0);
}

// A hand-flown drone driven straight through the governed ones and back.
std::string hand_scenario(const std::string& hand) {
  return std::string(R"(version: 1
name: hand
duration: 20
agents:
  - {name: pilot, position: [-1.5, 0.0, 1.0], hand_flown: )") +
         hand + R"(}
  - {name: a, position: [0.0, 0.0, 1.0]}
  - {name: b, position: [0.45, 0.35, 1.0]}
  - {name: c, position: [0.4, -0.4, 1.2]}
targets:
  - agent: pilot
    waypoints:
      - {t: 1, p: [1.5, 0.0, 1.0]}
      - {t: 9, p: [-1.5, 0.3, 1.1]}
      - {t: 15, p: [-1.5, 0.0, 1.0]}
)";
}

// A mover within its bound passed close to the governed drones (clearance in (0, 0.5) m): no
// contact, nothing cornered or over its bound, and every governed drone back at its target.
void expect_no_contact_and_home(const Scenario& sc) {
  const Measured m = fly(sc);
  EXPECT_EQ(m.violations, 0u);
  EXPECT_EQ(m.exceeded, 0u);
  EXPECT_EQ(m.cornered, 0u);
  EXPECT_GE(m.min_separation, 2.0 * sc.sim.agent_radius);
  EXPECT_GT(m.min_mover_clearance, 0.0);
  EXPECT_LT(m.min_mover_clearance, 0.5);
  EXPECT_LT(m.max_home_error, 0.05);
}

// The governed drone in the pilot's way has two neighbours just behind it; there is room to
// retreat sideways (circulation) and the pilot keeps its bound: no contact, no cornering.
TEST(Movers, HandFlownDroneWithinItsBoundsNeverTouchesTheGovernedOnes) {
  const Scenario sc = load(hand_scenario("{max_speed: 0.5, max_accel: 1.0}"));
  ASSERT_TRUE(sc.sim.agents[0].hand_flown.on);
  expect_no_contact_and_home(sc);
}

// The same flight with the sphere protocol (as in the hand_flown lesson): the drone in the
// pilot's way cannot retreat straight ahead, where its neighbours hover, at the pilot's speed;
// it gets round (docs/theory.md §15 "Retreat": the mover term floored at κ·δ_o/ℓ, α_m).
TEST(Movers, HandFlownDroneWithTheSphereProtocolNeverTouchesTheGovernedOnes) {
  std::string text = hand_scenario("{max_speed: 0.5, max_accel: 1.0}");
  text.replace(text.find("agents:"), 7, "governor: {protocol: spheres}\nagents:");
  const Scenario sc = load(text);
  expect_no_contact_and_home(sc);
}

// A person walking straight at a hovering drone (the fifth, on its path) at speed `speed`.
Scenario walk_at_a_drone(const std::string& protocol, double speed) {
  std::string text = kWalk;
  text.replace(text.find("agents:"), 7, "governor: {protocol: " + protocol + "}\nagents:");
  text.replace(text.find("movers:"), 7, "  - {name: e, position: [0.0, 0.1, 1.0]}\nmovers:");
  text.replace(text.find("max_speed: 0.5"), 14, "max_speed: " + std::to_string(speed));
  text.replace(text.find("t: 8.2"), 6, "t: " + std::to_string(1.0 + 3.6 / speed));
  return load(text);
}

TEST(Movers, PersonWalkingStraightAtADroneIsAvoidedUpToTheProtocolsRetreatSpeed) {
  // Tubes retreat at up to 1 m/s, the sphere protocol's own sphere caps the retreat lower
  // (docs/theory.md §15, the table of "Retreat"): both at those speeds touch no drone.
  for (const auto& [protocol, speed] :
       {std::pair<std::string, double>{"tubes", 1.0}, {"tubes", 0.5}, {"spheres", 0.5}}) {
    const Scenario sc = walk_at_a_drone(protocol, speed);
    ASSERT_EQ(sc.sim.agents.size(), 5u);
    const Measured m = fly(sc);
    EXPECT_EQ(m.violations, 0u) << protocol << " " << speed;
    EXPECT_EQ(m.exceeded, 0u) << protocol << " " << speed;
    EXPECT_GT(m.min_mover_clearance, 0.0) << protocol << " " << speed;
    EXPECT_LT(m.max_home_error, 0.05) << protocol << " " << speed;
  }
}

TEST(Movers, PersonFasterThanTheSphereProtocolCanRetreatIsReportedAsCornering) {
  // At 0.8 m/s the sphere protocol's drone is run down (case 2 of §15): the contact is counted
  // and the run says the drone was cornered.
  const Scenario sc = walk_at_a_drone("spheres", 0.8);
  const Measured m = fly(sc);
  EXPECT_GT(m.violations, 0u);
  EXPECT_GT(m.cornered, 0u);
  EXPECT_LT(m.min_mover_clearance, 0.0);
  EXPECT_EQ(m.exceeded, 0u);  // the person kept its bound: the limit is the protocol's
}

TEST(Movers, HandFlownDroneFromTheOpenSideIsAvoidedWithoutContact) {
  // The pilot comes at the three governed drones from +y, across the line a-b-c, where each has
  // free space to its side, at its bound and back.
  std::string text = hand_scenario("{max_speed: 0.5, max_accel: 1.0}");
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"[-1.5, 0.0, 1.0]", "[0.1, 1.5, 1.0]"},
                                 {"[1.5, 0.0, 1.0]", "[0.1, -1.5, 1.0]"},
                                 {"[-1.5, 0.3, 1.1]", "[0.3, 1.5, 1.1]"},
                                 {"[-1.5, 0.0, 1.0]", "[0.1, 1.5, 1.0]"}})
    text.replace(text.find(from), from.size(), to);
  const Scenario sc = load(text);
  ASSERT_NEAR(sc.sim.agents[0].p0.y(), 1.5, 1e-12);
  const Measured m = fly(sc);
  EXPECT_EQ(m.violations, 0u);
  EXPECT_EQ(m.cornered, 0u);
  EXPECT_GE(m.min_separation, 2.0 * sc.sim.agent_radius);
  EXPECT_GT(m.min_mover_clearance, 0.0);
  EXPECT_LT(m.min_mover_clearance, 0.5);
  EXPECT_LT(m.max_home_error, 0.05);
}

// Taken by hand at run time (docs/theory.md §15 "At run time"): the pilot starts governed, is
// switched to hand flight at 0.8 s, driven through the governed ones within its bounds, and
// given back to the governor at 14 s, which then flies it to its last target.
std::vector<TargetCommand> hand_switches() { return {hand_command(0.8, 0, true), hand_command(14.0, 0, false)}; }

TEST(Movers, DroneTakenByHandAtRunTimeIsAvoidedAndArrivesWhenGivenBack) {
  Scenario sc = load(hand_scenario("{max_speed: 0.5, max_accel: 1.0, active: false}"));
  sc.duration = 22.0;
  ASSERT_FALSE(sc.sim.agents[0].hand_flown.on);
  Session s(sc, SessionOptions{true, hand_switches()});
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * sc.sim.control_rate - 1e-9));
  std::uint64_t violations = 0, hand_steps = 0;
  double min_sep = 1e9, min_clear = 1e9;
  bool moved_while_hand = false;
  for (std::uint64_t k = 0; k < steps; ++k) {
    s.step();
    const sim::StepRecord& r = s.sim().record();
    violations += r.violations.size();
    min_sep = std::min(min_sep, r.min_separation);
    if (s.sim().hand_flown(0)) {
      ++hand_steps;
      ASSERT_EQ(r.movers.size(), 1u) << "step " << k;  // the pilot is a mover for the others
      EXPECT_EQ(r.movers[0].agent, 0);
      min_clear = std::min(min_clear, r.min_mover_clearance);
      moved_while_hand = moved_while_hand || r.agents[0].p.x() > 0.5;
    } else {
      ASSERT_TRUE(r.movers.empty()) << "step " << k;
    }
  }
  // Hand flight from the step at 0.8 s to the step at 14 s.
  EXPECT_EQ(hand_steps, static_cast<std::uint64_t>(std::llround((14.0 - 0.8) * sc.sim.control_rate)));
  EXPECT_TRUE(moved_while_hand);  // it did fly through where the governed ones hovered
  EXPECT_EQ(violations, 0u);
  EXPECT_EQ(s.sim().mover_bound_exceeded(), 0u);
  EXPECT_EQ(s.sim().mover_cornered(), 0u);
  EXPECT_GE(min_sep, 2.0 * sc.sim.agent_radius);
  EXPECT_GT(min_clear, 0.0);
  EXPECT_LT(min_clear, 0.5);
  // Governed again, it arrived at its last target (set at 15 s), and every other drone is home.
  for (int i = 0; i < s.sim().num_agents(); ++i)
    EXPECT_LT((s.sim().states()[i].p - s.sim().targets()[i]).norm(), 0.05) << "agent " << i;
  EXPECT_NEAR(s.sim().targets()[0].x(), -1.5, 1e-12);
  EXPECT_GT(s.sim().record().agents[0].gov.delta, 0.0);  // its governor runs again
}

TEST(Movers, HandSwitchesReplayBitForBitAndTravelInSnapshots) {
  Scenario sc = load(hand_scenario("{max_speed: 0.5, max_accel: 1.0, active: false}"));
  sc.duration = 16.0;
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * sc.sim.control_rate));
  // Live, as the GUI gives them (Session::command), with a snapshot taken during hand flight.
  Session live(sc, SessionOptions{});
  std::vector<sim::StepRecord> recs;
  SessionSnapshot snap;
  for (std::uint64_t k = 0; k < steps; ++k) {
    if (k == 400) {
      ASSERT_TRUE(live.command(hand_command(0.0, 0, true)).ok());
    }
    if (k == 2000) live.save(snap);
    if (k == 7000) {
      ASSERT_TRUE(live.command(hand_command(0.0, 0, false)).ok());
    }
    live.step();
    recs.push_back(live.sim().record());
  }
  const std::string file = expect_replay_bit_for_bit(sc, live, recs);
  EXPECT_NE(file.find(",hand,0,on"), std::string::npos) << file;
  EXPECT_NE(file.find(",hand,0,off"), std::string::npos) << file;
  // Scrubbed back to the snapshot (taken by hand) and resumed, the live session goes on exactly
  // as it did, up to the switch back, which the restore discarded with the later commands.
  std::string warning;
  ASSERT_TRUE(live.restore(snap, warning).ok());
  EXPECT_TRUE(live.sim().hand_flown(0));
  EXPECT_EQ(live.recorded().size(), 1u);  // the switch on only
  for (std::uint64_t k = 2000; k < steps; ++k) {
    live.step();
    for (int i = 0; i < live.sim().num_agents(); ++i)
      ASSERT_EQ(live.sim().states()[i].p, recs[k].agents[i].p) << "step " << k;
    if (k + 1 == 7000) break;
  }
  EXPECT_TRUE(live.sim().hand_flown(0));
}

TEST(Movers, HandSwitchIsRefusedForAFastOrLandedDroneAndBadLines) {
  Scenario sc = load(hand_scenario("{max_speed: 0.2, active: false}"));
  sim::Simulation sim(sc.sim);
  // Flying at the governor's pace toward (1.5, 0, 1): faster than 0.2 m/s after a moment.
  ASSERT_TRUE(sim.set_target(0, Vec3(1.5, 0.0, 1.0)));
  sim.run_until(1.0);
  ASSERT_GT(sim.states()[0].v.norm(), 0.2);
  Error e = apply_command(sim, hand_command(0.0, 0, true));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message.find("faster than its hand_flown.max_speed 0.2"), std::string::npos) << e.message;
  EXPECT_FALSE(sim.hand_flown(0));
  // A drone on the floor cannot be taken by hand.
  ASSERT_TRUE(sim.emergency_stop(1));
  sim.run_until(3.0);
  e = apply_command(sim, hand_command(0.0, 1, true));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message.find("not flying"), std::string::npos) << e.message;
  EXPECT_FALSE(apply_command(sim, hand_command(0.0, 9, true)).ok());
  // Input lines.
  (void)read_inputs_from_string("t_s,agent,x_m,y_m,z_m\n1,hand,0,maybe\n", "in.csv", 4, e);
  EXPECT_EQ(e.field, "hand") << e.str();
  (void)read_inputs_from_string("t_s,agent,x_m,y_m,z_m\n1,hand,7,on\n", "in.csv", 4, e);
  EXPECT_EQ(e.field, "agent") << e.str();
  EXPECT_NE(e.str().find("does not exist"), std::string::npos) << e.str();
}

TEST(Movers, DroneCorneredByAPersonIsReported) {
  // A drone hovering in a corner of the room, a person walking into that corner: the walls leave
  // no retreat (docs/theory.md §15 case 2). The run must say so: cornered agent-steps, and the
  // contact itself as violations with a negative clearance.
  const std::string text = R"(version: 1
name: corner
duration: 10
agents:
  - {name: a, position: [-1.75, -1.75, 1.0]}
movers:
  - {name: walker, radius: 0.25, height: 1.8, max_speed: 0.5, path: [{t: 1, at: [0, 0]}, {t: 5.5, at: [-1.6, -1.6]}]}
)";
  const Scenario sc = load(text);
  const Measured m = fly(sc);
  EXPECT_GT(m.cornered, 0u);
  EXPECT_GT(m.violations, 0u);
  EXPECT_LT(m.min_mover_clearance, 0.0);
  RunSummary sum;
  ASSERT_TRUE(run_scenario(sc, RunOptions{}, sum).ok());
  EXPECT_EQ(sum.mover_cornered, m.cornered);
  EXPECT_NE(summary_text(sum).find("cornered by a mover"), std::string::npos);
  EXPECT_NE(summary_json(sum).find("\"mover_cornered\": " + std::to_string(m.cornered)), std::string::npos);
}

TEST(Movers, HandFlownDroneBeyondItsBoundIsReported) {
  // The pilot ignores the stated 0.3 m/s: the reference jumps to each target.
  const Scenario sc = load(hand_scenario("{max_speed: 0.3, max_accel: 1.0, enforce: false}"));
  const Measured m = fly(sc);
  EXPECT_GT(m.exceeded, 100u);
  RunSummary sum;
  ASSERT_TRUE(run_scenario(sc, RunOptions{}, sum).ok());
  EXPECT_EQ(sum.movers, 1);
  EXPECT_EQ(sum.mover_bound_exceeded, m.exceeded);
  EXPECT_NE(summary_text(sum).find("bound exceeded"), std::string::npos);
  EXPECT_NE(summary_json(sum).find("\"mover_bound_exceeded\": " + std::to_string(m.exceeded)), std::string::npos);
}

TEST(Movers, PersonPathFasterThanItsBoundIsReported) {
  std::string text = kWalk;
  text.replace(text.find("t: 8.2"), 6, "t: 3.0");  // 3.6 m in 2 s: 1.8 m/s against a 0.5 m/s bound
  const Scenario sc = load(text);
  const Measured m = fly(sc);
  EXPECT_EQ(m.exceeded, 1000u);  // 2 s at 500 Hz
}

TEST(Movers, RecordedDragsOfAPersonReplayBitForBit) {
  Scenario sc = load(kWalk);
  sc.duration = 8.0;
  const auto steps = static_cast<std::uint64_t>(std::ceil(sc.duration * sc.sim.control_rate));
  // Live: the operator drags the person twice (as the GUI does, Session::command).
  Session live(sc, SessionOptions{});
  std::vector<sim::StepRecord> recs;
  for (std::uint64_t k = 0; k < steps; ++k) {
    if (k == 600) {
      TargetCommand c;
      c.kind = CommandKind::Mover;
      c.agent = 0;
      c.r = Vec3(0.0, -0.2, 0.0);
      ASSERT_TRUE(live.command(c).ok());
    }
    if (k == 1500) {
      TargetCommand c;
      c.kind = CommandKind::Mover;
      c.agent = 0;
      c.r = Vec3(-1.0, 1.3, 0.0);
      ASSERT_TRUE(live.command(c).ok());
    }
    live.step();
    recs.push_back(live.sim().record());
  }
  const std::string file = expect_replay_bit_for_bit(sc, live, recs);
  EXPECT_NE(file.find(",mover,0,0,-0.2"), std::string::npos) << file;
  // The drag moved the person where it was sent.
  ASSERT_EQ(recs.back().movers.size(), 1u);
  EXPECT_NEAR(recs.back().movers[0].p.x(), -1.0, 1e-9);
  EXPECT_NEAR(recs.back().movers[0].p.y(), 1.3, 1e-9);
}

TEST(Movers, SnapshotsCarryTheMovers) {
  Scenario sc = load(kWalk);
  sim::Simulation a(sc.sim);
  a.run_until(2.0);
  ASSERT_TRUE(a.set_mover_goal(0, 0.0, 1.0));
  a.run_until(2.5);
  sim::SimSnapshot snap;
  a.save(snap);
  a.run_until(4.0);
  sim::Simulation b(sc.sim);
  ASSERT_TRUE(b.restore(snap).ok());
  b.run_until(4.0);
  EXPECT_EQ(a.record().movers[0].p, b.record().movers[0].p);
  for (int i = 0; i < a.num_agents(); ++i) EXPECT_EQ(a.states()[i].p, b.states()[i].p);
}

TEST(Movers, BadFieldsAreRefusedByName) {
  const std::string head = "version: 1\nagents:\n  - {name: a, position: [0, 0, 1]";
  struct Case {
    std::string text, field, words;
  };
  const std::string person = "}\nmovers:\n  - {";
  const Case cases[] = {
      {head + person + "max_speed: 0.5, speed: 1, path: [{t: 0, at: [1, 1]}]}\n", "movers[0].speed", "unknown"},
      {head + person + "max_speed: .nan, path: [{t: 0, at: [1, 1]}]}\n", "movers[0].max_speed", "NaN"},
      {head + person + "max_speed: -1, path: [{t: 0, at: [1, 1]}]}\n", "movers[0].max_speed", "(0, 10]"},
      {head + person + "max_speed: 1, path: []}\n", "movers[0].path", "empty"},
      {head + person + "max_speed: 1, path: [{t: 2, at: [1, 1]}, {t: 1, at: [0, 1]}]}\n", "movers[0].path[1].t",
       "increase"},
      {head + person + "max_speed: 1, path: [{t: 0, at: [1]}]}\n", "movers[0].path[0].at", "[x, y]"},
      {head + person + "kind: robot, max_speed: 1, path: [{t: 0, at: [1, 1]}]}\n", "movers[0].kind", "person"},
      {head + person + "radius: 0.5, height: 0.4, max_speed: 1, path: [{t: 0, at: [1, 1]}]}\n", "movers[0].height",
       "radius"},
      {head + ", hand_flown: {max_speed: -0.5}}\n", "agents[0].hand_flown.max_speed", "(0, 10]"},
      {head + ", hand_flown: {max_speed: 0.5, max_acc: 1}}\n", "agents[0].hand_flown.max_acc", "unknown"},
      {head + "}\nmover_horizon: -1\n", "mover_horizon", "[0, 10]"},
  };
  for (const Case& c : cases) {
    Error e;
    (void)load_scenario_from_string(c.text, "bad.yaml", e);
    ASSERT_FALSE(e.ok()) << c.text;
    EXPECT_EQ(e.field, c.field) << e.str();
    EXPECT_NE(e.str().find(c.words), std::string::npos) << e.str();
  }
  // Input lines: a mover line needs an index and two finite numbers.
  Error e;
  (void)read_inputs_from_string("t_s,agent,x_m,y_m,z_m\n1,mover,0,nan,1\n", "in.csv", 1, e);
  EXPECT_EQ(e.field, "x_m") << e.str();
  (void)read_inputs_from_string("t_s,agent,x_m,y_m,z_m\n1,mover,0,1\n", "in.csv", 1, e);
  EXPECT_EQ(e.field, "mover") << e.str();
  // A command for a person that does not exist is refused when applied.
  const Scenario sc = load(kWalk);
  sim::Simulation sim(sc.sim);
  TargetCommand c;
  c.kind = CommandKind::Mover;
  c.agent = 3;
  EXPECT_FALSE(apply_command(sim, c).ok());
}

}  // namespace
}  // namespace derg::scenario
