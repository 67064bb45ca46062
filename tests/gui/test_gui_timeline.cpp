// The GUI's timeline (ui/gui/timeline.h, panel_timeline.cpp, docs/history.md), offscreen through
// EGL with injected input events: Left scrubs back (paused; every layer draws the restored past),
// Right steps forward, a drag resumes from the instant shown, and the recorded inputs then replay
// the flight finally flown bit for bit.
#include "core/scenario/history.h"
#include "core/scenario/session.h"
#include "tests/gui/offscreen.h"
#include "tests/sim/record_bytes.h"
#include "ui/gui/gui_app.h"
#include "ui/gui/timeline.h"
#include "ui/render/egl_context.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace derg;

namespace {

using test::kH;
using test::kW;
using test::Offscreen;

teleop::InputEvents key(int k) {
  teleop::InputEvents ev;
  ev.presses.push_back({k, false});
  return ev;
}

teleop::InputEvents mouse(const scene::Vec2& p, bool down) {
  teleop::InputEvents ev;
  ev.mouse_x = p.x();
  ev.mouse_y = p.y();
  ev.mouse_down[teleop::kMouseLeft] = down;
  return ev;
}

// Drags agent `a`'s target from where it is to `goal` over 8 frames.
void drag(Offscreen& o, int a, const Vec3& goal) {
  const Vec3 p0 = o.app.simulation().states()[static_cast<std::size_t>(a)].p;
  o.frame(mouse(o.px(p0), false));
  o.frame(mouse(o.px(p0), true));
  for (int k = 1; k <= 8; ++k) o.frame(mouse(o.px(p0 + (goal - p0) * (k / 8.0)), true));
  o.frame(mouse(o.px(goal), false));
}

}  // namespace

TEST(GuiTimeline, ScrubShowsThePastAndResumingReplaysTheFinalFlightBitForBit) {
  const auto path = std::filesystem::temp_directory_path() / "derg_gui_timeline.yaml";
  std::ofstream(path) << "version: 1\nname: timeline-test\nduration: 60\n"
                         "room: {min: [-2.0, -2.0, 0.0], max: [2.0, 2.0, 2.5]}\n"
                         "governor: {enabled: true, dsm: lyapunov, protocol: tubes}\n"
                         "channel: {loss: 0.2}\n"
                         "agents:\n"
                         "  - {name: a, position: [-0.6, 0.0, 1.0]}\n"
                         "  - {name: b, position: [0.6, 0.0, 1.0]}\n"
                         "targets:\n"
                         "  - agent: b\n"
                         "    waypoints:\n"
                         "      - {t: 0.5, p: [0.6, 0.8, 1.2]}\n";
  Offscreen o;
  ASSERT_TRUE(o.start(path.string())) << o.err;
  o.app.settings().speed = 2.0;
  o.frame({});
  drag(o, 0, Vec3(1.2, 0.3, 1.3));
  for (int i = 0; i < 40; ++i) o.frame({});
  // A second drag: the future that is scrubbed away (0.8 s back is before it).
  drag(o, 0, Vec3(-1.0, 0.9, 1.5));
  for (int i = 0; i < 10; ++i) o.frame({});
  auto count_of = [&](int agent) {
    int c = 0;
    for (const auto& x : o.app.recorded_inputs()) c += x.agent == agent && x.kind == scenario::CommandKind::Target;
    return c;
  };
  const int a_inputs = count_of(0);
  const std::uint64_t live_steps = o.app.simulation().step_count();
  const std::size_t live_inputs = o.app.recorded_inputs().size();
  ASSERT_GT(live_steps, 500u);
  ASSERT_GT(live_inputs, 3u);
  const gui::Timeline& tl = o.app.timeline();
  ASSERT_NE(tl.history(), nullptr);
  EXPECT_FALSE(tl.scrubbing());

  // Left 40 times: 40 entries back, paused; the live simulation does not move.
  for (int i = 0; i < 40; ++i) o.frame(key(teleop::kKeyLeft));
  ASSERT_TRUE(tl.scrubbing());
  EXPECT_TRUE(o.app.paused());
  for (int i = 0; i < 10; ++i) o.frame({});
  EXPECT_EQ(o.app.simulation().step_count(), live_steps);
  const scenario::History& h = *tl.history();
  const std::size_t k = tl.shown();
  EXPECT_EQ(k + 41, h.size());
  // The view drawn is the past instant's restored state: its record is the entry's.
  EXPECT_EQ(o.app.shown().step_count(), h.step(k));
  EXPECT_EQ(test::record_bytes(o.app.shown().record()), test::record_bytes(h.record(k)));
  EXPECT_LT(o.app.shown().time(), o.app.simulation().time());
  EXPECT_NE(o.app.shown().states()[0].p, o.app.simulation().states()[0].p);
  // Right: one entry forward; Home: the oldest (time 0).
  o.frame(key(teleop::kKeyRight));
  EXPECT_EQ(tl.shown(), k + 1);
  o.frame(key(teleop::kKeyHome));
  EXPECT_EQ(tl.shown(), 0u);
  EXPECT_EQ(o.app.shown().step_count(), 0u);
  o.app.scrub_to(h.time(k));
  ASSERT_EQ(tl.shown(), k);
  const std::uint64_t t0_step = h.step(k);
  const double t0 = h.time(k);

  // A drag while the past is shown resumes from it: the later inputs are gone.
  drag(o, 1, Vec3(-0.8, -0.6, 0.9));
  EXPECT_FALSE(tl.scrubbing());
  EXPECT_EQ(o.app.simulation().step_count(), t0_step);  // still paused, at the instant resumed from
  o.app.set_paused(false);
  for (const auto& c : o.app.recorded_inputs()) {
    if (c.t > t0 + 1e-9) {
      EXPECT_EQ(c.agent, 1) << "an input of the discarded future is left at t = " << c.t;
    }
  }
  for (int i = 0; i < 40; ++i) o.frame({});
  ASSERT_GT(o.app.simulation().step_count(), t0_step + 100);

  // The recorded inputs replay the flight finally flown (as `derg run --inputs` replays them).
  scenario::Session rep(o.app.scenario(), scenario::SessionOptions{true, o.app.recorded_inputs()});
  const sim::Simulation& live = o.app.simulation();
  while (rep.sim().step_count() < live.step_count()) rep.step();
  EXPECT_EQ(test::record_bytes(rep.sim().record()), test::record_bytes(live.record()));
  // The second drag of agent a was discarded, the first kept.
  EXPECT_LT(count_of(0), a_inputs);
  EXPECT_GT(count_of(0), 0);
  EXPECT_GT(count_of(1), 0);
}
