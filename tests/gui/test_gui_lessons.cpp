// The Lessons menu: every lesson opens, runs and draws in the GUI (offscreen, EGL), and the
// lessons that quote measurements (the crowd, the measurement-error margin) quote what the
// closed loop really does: each test flies the lesson's scenario with each of the lesson's
// suggested settings and finds the measured figures, formatted as the text prints them, in the
// lesson's text. A change of the dynamics that moves a number fails here until the text says so.
#include "core/governor/error_margin.h"
#include "core/scenario/loader.h"
#include "core/scenario/session.h"
#include "tests/gui/offscreen.h"
#include "ui/gui/gui_app.h"
#include "ui/gui/lessons.h"
#include "ui/render/png_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <tuple>

using namespace derg;

namespace {

// The lesson that opens `file` (found by its scenario, not its place in the menu).
int lesson_index(const char* file) {
  const auto& ls = gui::lessons();
  for (std::size_t i = 0; i < ls.size(); ++i)
    if (std::strcmp(ls[i].file, file) == 0) return static_cast<int>(i);
  return -1;
}

scenario::Scenario lesson_scenario(int index) {
  const std::string path =
      gui::find_asset(std::string("scenarios/lessons/") + gui::lessons()[static_cast<std::size_t>(index)].file);
  EXPECT_FALSE(path.empty());
  Error err;
  scenario::Scenario sc = scenario::load_scenario(path, err);
  EXPECT_TRUE(err.ok()) << err.str();
  return sc;
}

// The scenario with step k of the lesson applied to its governor settings.
scenario::Scenario with_step(int lesson, int k) {
  scenario::Scenario sc = lesson_scenario(lesson);
  gui::lessons()[static_cast<std::size_t>(lesson)].steps[static_cast<std::size_t>(k)].apply(sc.sim.governor);
  return sc;
}

struct Flight {
  scenario::RunSummary sum;
  std::vector<Vec3> p, v;  // final true positions and applied references, m
};

Flight fly(const scenario::Scenario& sc) {
  scenario::Session s(sc);
  while (s.sim().time() < sc.duration - 1e-9) s.step();
  Flight f;
  f.sum = s.summary();
  for (int i = 0; i < s.sim().num_agents(); ++i) {
    f.p.push_back(s.sim().states()[static_cast<std::size_t>(i)].p);
    f.v.push_back(s.sim().record().agents[static_cast<std::size_t>(i)].v);
  }
  return f;
}

// The last arrival: the latest time at which an agent that was given a target settled for good
// at its last one (summary.json's t_change + settling time); `unsettled` counts the others.
double last_arrival(const scenario::RunSummary& s, int& unsettled) {
  double last = 0.0;
  unsettled = 0;
  for (const scenario::AgentSummary& a : s.per_agent) {
    if (a.settles.empty()) continue;
    const scenario::Settle& st = a.settles.back();
    if (st.time) last = std::max(last, st.t_change + *st.time);
    else ++unsettled;
  }
  return last;
}

const scenario::AgentSummary& agent(const scenario::RunSummary& s, const char* name) {
  for (const scenario::AgentSummary& a : s.per_agent)
    if (a.name == name) return a;
  ADD_FAILURE() << "no agent " << name;
  return s.per_agent.front();
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

// The lesson's text says `s` (a measured figure as printed).
::testing::AssertionResult says(int lesson, const std::string& s) {
  const char* text = gui::lessons()[static_cast<std::size_t>(lesson)].text;
  if (std::string(text).find(s) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "the lesson text does not say \"" << s << "\"";
}

std::string shot_path(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

}  // namespace

// Every lesson of the menu opens, runs (time advances, the governor as the lesson says) and
// draws its Lesson panel; a lesson's step buttons apply their setting and restart the run.
TEST(Lessons, EveryLessonOpensRunsAndDraws) {
  test::Offscreen o;
  ASSERT_TRUE(o.start("")) << o.err;
  const auto& ls = gui::lessons();
  ASSERT_GE(ls.size(), 8u);
  for (int i = 0; i < static_cast<int>(ls.size()); ++i) {
    SCOPED_TRACE(ls[static_cast<std::size_t>(i)].title);
    ASSERT_EQ(o.app.open_lesson(i).message, "");
    EXPECT_EQ(o.app.lesson(), i);
    EXPECT_EQ(o.app.simulation().config().use_governor, !ls[static_cast<std::size_t>(i)].governor_off);
    o.app.settings().speed = 2.0;
    for (int k = 0; k < 10; ++k) o.frame({});
    EXPECT_GT(o.app.simulation().time(), 0.1);
    float x, y, w, h;
    EXPECT_TRUE(o.app.panel_rect("Lesson", x, y, w, h));
    const auto& steps = ls[static_cast<std::size_t>(i)].steps;
    for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
      ASSERT_EQ(o.app.apply_lesson_step(k).message, "");
      EXPECT_EQ(o.app.simulation().time(), 0.0);  // restarted
      governor::GovernorConfig g = o.app.simulation().config().governor;
      steps[static_cast<std::size_t>(k)].apply(g);
      EXPECT_TRUE(scenario::governor_changes(0.0, o.app.simulation().config(), true, g, true).empty())
          << "step " << steps[static_cast<std::size_t>(k)].label << " is not in force";
      o.frame({});
    }
    EXPECT_NE(o.app.apply_lesson_step(static_cast<int>(steps.size())).message, "");
  }
}

// The crowd: 27 drones turn a cube inside out. Both protocols are safe and every drone arrives;
// spheres stall more drones and arrive later than tubes, which pass closer; the text quotes the
// arrival times, the stall counts, the separations and the repulsive field's times.
TEST(Lessons, CrowdSpheresWaitTubesGetThrough) {
  const int li = lesson_index("crowd_swap.yaml");
  ASSERT_GE(li, 0);
  const auto& steps = gui::lessons()[static_cast<std::size_t>(li)].steps;
  ASSERT_EQ(steps.size(), 2u);
  ASSERT_STREQ(steps[0].label, "Spheres");
  ASSERT_STREQ(steps[1].label, "Tubes");
  Flight f[2];
  double arrival[2];
  for (int k = 0; k < 2; ++k) {
    f[k] = fly(with_step(li, k));
    int unsettled = 0;
    arrival[k] = last_arrival(f[k].sum, unsettled);
    std::printf("%s: last arrival %.2f s, %d unsettled, %llu violations, min separation %.3f m, stalled at most %d\n",
                steps[static_cast<std::size_t>(k)].label, arrival[k], unsettled,
                static_cast<unsigned long long>(f[k].sum.violations), f[k].sum.min_separation, f[k].sum.stalled_max);
    EXPECT_EQ(f[k].sum.violations, 0u);
    EXPECT_GE(f[k].sum.min_separation, 2.0 * lesson_scenario(li).sim.agent_radius);
    EXPECT_EQ(unsettled, 0);
  }
  // Spheres wait: later, more drones stalled at once, farther apart.
  EXPECT_GT(arrival[0], 1.5 * arrival[1]);
  EXPECT_GT(f[0].sum.stalled_max, f[1].sum.stalled_max);
  EXPECT_GT(f[0].sum.min_separation, f[1].sum.min_separation);
  EXPECT_TRUE(says(li, fmt("%.1f s with spheres", arrival[0])));
  EXPECT_TRUE(says(li, fmt("%.1f s with tubes", arrival[1])));
  EXPECT_TRUE(says(li, "up to " + std::to_string(f[0].sum.stalled_max) + " drones stalled at once"));
  EXPECT_TRUE(says(li, "tubes (" + std::to_string(f[1].sum.stalled_max) + ")"));
  EXPECT_TRUE(says(li, fmt("(%.2f m between centres", f[1].sum.min_separation)));
  EXPECT_TRUE(says(li, fmt("%.2f m with spheres)", f[0].sum.min_separation)));
  // The plain repulsive field (docs/theory.md §2.4) is slower with either protocol.
  double repulsive[2];
  for (int k = 0; k < 2; ++k) {
    scenario::Scenario sc = with_step(li, k);
    sc.sim.governor.agent_field = governor::AgentField::Repulsive;
    const Flight r = fly(sc);
    int unsettled = 0;
    repulsive[k] = last_arrival(r.sum, unsettled);
    std::printf("repulsive field, %s: last arrival %.2f s, %d unsettled\n", steps[static_cast<std::size_t>(k)].label,
                repulsive[k], unsettled);
    EXPECT_EQ(r.sum.violations, 0u);
    EXPECT_EQ(unsettled, 0);
    EXPECT_GT(repulsive[k], arrival[k]);
  }
  EXPECT_TRUE(says(li, fmt("%.1f s and ", repulsive[0]) + fmt("%.1f s.", repulsive[1])));
}

// The margin: with the adversarial error at the bound and no margin the wall drone's body enters
// the wall and the pair touch; with the margin no violation, the bodies keep clear, the
// references stand farther off and the traveller arrives later.
TEST(Lessons, MeasurementErrorMarginKeepsClearAndCostsTime) {
  const int li = lesson_index("error_margin.yaml");
  ASSERT_GE(li, 0);
  const auto& steps = gui::lessons()[static_cast<std::size_t>(li)].steps;
  ASSERT_EQ(steps.size(), 2u);
  ASSERT_STREQ(steps[0].label, "Margin off");
  ASSERT_STREQ(steps[1].label, "Margin on");
  const scenario::Scenario base = lesson_scenario(li);
  const double R = base.sim.agent_radius, wall_x = base.sim.world.room.max.x();
  // The lesson starts with the margin off and the error at its bound.
  EXPECT_EQ(base.sim.governor.error_position, 0.0);
  EXPECT_EQ(base.sim.governor.error_velocity, 0.0);
  const scenario::Scenario on_sc = with_step(li, 1);
  const double eps_p = on_sc.sim.governor.error_position, eps_v = on_sc.sim.governor.error_velocity;
  EXPECT_EQ(base.sim.noise.position_bound, eps_p);
  EXPECT_EQ(base.sim.noise.velocity_bound, eps_v);
  EXPECT_TRUE(says(li, fmt("%g m and ", eps_p) + fmt("%g m/s", eps_v)));

  // No error at all: where the wall drone's reference stops.
  scenario::Scenario clean = base;
  clean.sim.noise.position_bound = clean.sim.noise.velocity_bound = 0.0;
  const Flight c = fly(clean);
  const Flight off = fly(with_step(li, 0));
  const Flight on = fly(on_sc);
  const int wall = 0, traveller = 3;
  ASSERT_EQ(base.sim.agents.size(), 4u);
  for (const Flight* f : {&c, &off, &on})
    std::printf("violations %llu, wall clearance %.4f m, pair %.4f m, wall drone: v.x %.4f p.x %.4f m\n",
                static_cast<unsigned long long>(f->sum.violations), agent(f->sum, "wall").min_clearance,
                agent(f->sum, "mover").min_separation, f->v[wall].x(), f->p[wall].x());

  // Margin off: the reference stops where it stops without error; the body beyond it, in the wall.
  EXPECT_EQ(c.sum.violations, 0u);
  EXPECT_NEAR(off.v[wall].x(), c.v[wall].x(), 0.005);
  EXPECT_TRUE(says(li, fmt("%.1f cm", 100.0 * (wall_x - off.v[wall].x() - R)) + " clear"));
  EXPECT_TRUE(says(li, fmt("body sits %.0f cm beyond it", 100.0 * (off.p[wall].x() - off.v[wall].x()))));
  EXPECT_GT(off.sum.violations, 0u);
  EXPECT_LT(agent(off.sum, "wall").min_clearance, 0.0);
  EXPECT_TRUE(says(li, fmt("enters the wall by %.1f cm", -100.0 * agent(off.sum, "wall").min_clearance)));
  EXPECT_LT(agent(off.sum, "mover").min_separation, 2.0 * R);
  EXPECT_TRUE(says(li, fmt("touch (%.2f m between centres", agent(off.sum, "mover").min_separation)));

  // Margin on: no violation, the bodies clear, the references farther off.
  EXPECT_EQ(on.sum.violations, 0u);
  EXPECT_GT(agent(on.sum, "wall").min_clearance, 0.0);
  EXPECT_GT(agent(on.sum, "mover").min_separation, 2.0 * R);
  EXPECT_TRUE(says(li, fmt("reference stops %.0f cm farther", 100.0 * (off.v[wall].x() - on.v[wall].x()))));
  EXPECT_TRUE(says(li, fmt("keeps %.1f cm clear", 100.0 * agent(on.sum, "wall").min_clearance)));
  EXPECT_TRUE(says(li, fmt("stays %.2f m apart", agent(on.sum, "mover").min_separation)));
  const governor::ErrorMargins mu = governor::error_margins(base.sim.gains.kp_xy, base.sim.gains.kd_xy, eps_p, eps_v);
  EXPECT_TRUE(says(li, fmt("(about %.2f m here)", mu.position)));

  // The cost: the traveller (a plain move) arrives later with the margin.
  const std::optional<double>& t_off = agent(off.sum, "traveller").settles.back().time;
  const std::optional<double>& t_on = agent(on.sum, "traveller").settles.back().time;
  ASSERT_TRUE(t_off && t_on);
  (void)traveller;
  std::printf("traveller settles in %.3f s without the margin, %.3f s with it\n", *t_off, *t_on);
  EXPECT_GT(*t_on, *t_off);
  EXPECT_TRUE(says(li, fmt("takes %.1f s", *t_on) + fmt(" instead of %.1f s", *t_off)));
}

// Screenshots of the two lessons at the moment that shows the point: the crowd with spheres at
// t ≈ 6 s (drones stalled in the middle, marked), the margin lesson without the margin at
// t ≈ 6 s (the wall drone in the wall, the pair touching: violations, red spheres). Written to
// the temporary folder for a look; the test checks the state they show.
TEST(Lessons, CrowdAndMarginScreenshotsShowThePoint) {
  test::Offscreen o;
  ASSERT_TRUE(o.start("")) << o.err;
  const int crowd = lesson_index("crowd_swap.yaml"), margin = lesson_index("error_margin.yaml");
  ASSERT_GE(crowd, 0);
  ASSERT_GE(margin, 0);

  ASSERT_EQ(o.app.open_lesson(crowd).message, "");
  o.app.settings().speed = 4.0;
  int stalled = 0;
  for (int k = 0; k < 400 && o.app.simulation().time() < 6.0; ++k) o.frame({});
  ASSERT_GE(o.app.simulation().time(), 6.0);
  for (const sim::AgentRecord& r : o.app.simulation().record().agents) stalled += r.stalled;
  // The first stalled drone selected, so the Safety panel names what cancels its attraction.
  for (int i = 0; i < o.app.simulation().num_agents(); ++i)
    if (o.app.simulation().record().agents[static_cast<std::size_t>(i)].stalled) {
      o.app.select({i});
      break;
    }
  o.app.set_paused(true);
  o.frame({});
  EXPECT_GT(stalled, 3);
  EXPECT_EQ(o.app.violations_seen(), 0u);
  EXPECT_EQ(o.app.screenshot(shot_path("derg_lesson_crowd.png")).message, "");

  ASSERT_EQ(o.app.open_lesson(margin).message, "");
  o.app.set_paused(false);
  o.app.settings().speed = 4.0;
  for (int k = 0; k < 400 && o.app.simulation().time() < 6.0; ++k) o.frame({});
  o.app.set_paused(true);
  o.frame({});
  EXPECT_GT(o.app.violations_seen(), 0u);
  EXPECT_LT(o.app.min_clearance_seen(), 0.0);
  EXPECT_EQ(o.app.screenshot(shot_path("derg_lesson_margin_off.png")).message, "");
  ASSERT_EQ(o.app.apply_lesson_step(1).message, "");
  for (int k = 0; k < 400 && o.app.simulation().time() < 6.0; ++k) o.frame({});
  o.app.set_paused(true);
  o.frame({});
  EXPECT_EQ(o.app.violations_seen(), 0u);
  EXPECT_GT(o.app.min_clearance_seen(), 0.0);
  EXPECT_EQ(o.app.screenshot(shot_path("derg_lesson_margin_on.png")).message, "");
}

// The person and hand-flown lessons at the moment that shows the point: the person among the
// drones (t ≈ 5 s), the pilot through the governed ones (t ≈ 6 s): the drones step aside, nothing
// touches. Written to the temporary folder for a look.
TEST(Lessons, PersonAndHandFlownScreenshotsShowTheDronesSteppingAside) {
  test::Offscreen o;
  ASSERT_TRUE(o.start("")) << o.err;
  for (const auto& [file, t, shot] :
       {std::tuple<const char*, double, const char*>{"person_walk.yaml", 5.0, "derg_lesson_person.png"},
        {"hand_flown.yaml", 6.0, "derg_lesson_hand_flown.png"}}) {
    const int li = lesson_index(file);
    ASSERT_GE(li, 0) << file;
    ASSERT_EQ(o.app.open_lesson(li).message, "");
    o.app.set_paused(false);
    o.app.settings().speed = 4.0;
    for (int k = 0; k < 600 && o.app.simulation().time() < t; ++k) o.frame({});
    ASSERT_GE(o.app.simulation().time(), t) << file;
    o.app.set_paused(true);
    o.frame({});
    const sim::StepRecord& r = o.app.simulation().record();
    EXPECT_FALSE(r.movers.empty()) << file;
    EXPECT_EQ(o.app.violations_seen(), 0u) << file;
    EXPECT_GT(r.min_mover_clearance, 0.0) << file;
    EXPECT_LT(r.min_mover_clearance, 1.0) << file;  // the mover is among the drones at that moment
    EXPECT_EQ(o.app.screenshot(shot_path(shot)).message, "");
  }
}
