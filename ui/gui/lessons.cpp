#include "ui/gui/lessons.h"

#include "core/governor/governor_config.h"

#include <unistd.h>
#include <cstdlib>
#include <filesystem>

namespace derg::gui {

const std::vector<Lesson>& lessons() {
  static const std::vector<Lesson> kLessons = {
      {"1. One drone and one wall", "one_wall.yaml",
       "The target jumps 1 m INTO the +x wall.\n\n"
       "Watch the applied reference v (small ball): it moves towards the target at most at "
       "kappa m/s, slows down as it enters the wall's influence margin zeta_w, and stops "
       "delta_w short of the wall, where the wall repulsion cancels the attraction.\n\n"
       "The 'walls' DSM bar shrinks as v gets close; in the phase plane the state stays "
       "inside the level set V <= Gamma, so the drone can never reach the wall.",
       false},
      {"2. An infeasible target", "infeasible_target.yaml",
       "The target jumps 4 m across the room, then above the ceiling.\n\n"
       "A jump of the reference would demand more thrust than the motors have. The thrust "
       "DSM (Delta_thrust) is small right after the jump, so v moves slowly at first and "
       "faster as the error shrinks: the phase-plane state stays inside its ellipse.\n\n"
       "Above the ceiling the target is unreachable; v stops below the ceiling.",
       false},
      {"3. Two drones head-on", "head_on.yaml",
       "Each drone's target is the other drone's start: the straight lines collide.\n\n"
       "Each drone keeps its position inside a sphere S around its reference; the reference "
       "spheres repel each other (agent term of the navigation field) and the circulation "
       "term turns both the same way, so they pass each other instead of stalling face to "
       "face. Watch the 'agents' / 'own set' DSM bars and the minimum-separation plot.",
       false},
      {"4. The DSM types compared", "dsm_compare.yaml",
       "Four copies of the same flight, one per DSM type, in a 2 x 2 grid with the same camera. "
       "The same 2 m jump repeats every 6 s; drag the target in any view and all four get it.\n"
       "  Lyapunov (top left): the traditional level set, conservative: slowest.\n"
       "  Optimal Lyapunov (top right): a level set aligned with the thrust limit: faster.\n"
       "  Trajectory (bottom left): predicts the closed loop over a horizon: fast, more computing.\n"
       "  Invariance (bottom right): invariant polygons found offline, larger than the level sets "
       "and as cheap to evaluate; its tube is the polygon's capsule.\n"
       "The reference moves at most at Delta = kappa x the smallest DSM term; each view shows "
       "its Delta and the arrival time (all drones within 5 cm of the target).",
       false, true},
      {"5. The four-drone room", "",
       "The default scenario: four Crazyflies in a 4 x 4 x 2.5 m room. The scripted targets "
       "are deliberately infeasible: diagonal swaps through the centre, into the walls and "
       "the ceiling, all onto one point, far corners in one jump.\n\n"
       "Drag any target with the mouse (Shift-drag or the wheel for altitude), into walls or "
       "other drones: the governor keeps the flight safe and the bars show which constraint "
       "is active.",
       false},
      {"6. The governor switched off", "governor_off.yaml",
       "DIRECT MODE: the controller tracks the operator target itself, nothing filters it.\n\n"
       "The crossing targets make drones collide and one flies into the wall: the violation "
       "counter goes up and the spheres turn red.\n\n"
       "Press G to switch the governor on, Backspace to reset, and watch the same targets "
       "flown safely.",
       true},
      // Numbers: `derg run` of the lesson's scenario with each protocol, the last arrival as the
      // last settling time in summary.json (docs/theory.md §14); tests/gui/test_gui_lessons.cpp.
      {"7. A crowd: spheres wait, tubes get through",
       "crowd_swap.yaml",
       "27 drones in a 3 x 3 x 3 cube, 0.6 m apart, turn it inside out at t = 1 s: every straight "
       "path crosses the centre at once.\n\n"
       "SPHERES (the start): each drone stays inside a ball around its reference, sized for the "
       "largest error it may have, and the references keep these balls apart. In the middle the "
       "balls block each other: a drone whose attraction is cancelled by the agents' repulsion, "
       "or removed at a delta layer, gets no nearer to its target and after 1 s is marked "
       "'stalled'. Click one: the Safety panel "
       "names the term that cancels (View > Navigation field draws the arrows).\n\n"
       "TUBES: each drone sends the capsule its predicted path stays in, thin across its motion, "
       "so pairs pass closer (0.39 m between centres, 0.40 m with spheres) and fewer wait.\n\n"
       "The sliding agent field (default) turns a blocked drone's attraction along the neighbour "
       "in its way instead of letting the repulsion cancel it, so it goes round.\n\n"
       "Press Spheres or Tubes (each restarts the run) and compare the arrival: measured 22.1 s "
       "with spheres (up to 21 drones stalled at once) and 12.6 s with tubes (14), no violation. "
       "With the plain repulsive field (agent_field: repulsive): 24.8 s and 16.4 s.",
       false,
       false,
       {{"Spheres", [](governor::GovernorConfig& g) { g.protocol = governor::Protocol::Spheres; }},
        {"Tubes", [](governor::GovernorConfig& g) { g.protocol = governor::Protocol::Tubes; }}}},
      {"8. What a measurement-error margin costs",
       "error_margin.yaml",
       "Every drone's measured position and velocity are off by the bound, 0.06 m and 0.1 m/s, "
       "in the worst direction at every step (noise mode adversarial): pushed away from the "
       "nearest wall or drone, so the controller carries the body towards it. 'wall' is dragged "
       "into the +x wall, 'mover' onto 'holder', 'traveller' flies 3 m.\n\n"
       "The model-gap cover is off in this lesson (model_margin_auto: false), so that the "
       "measurement error's margin is all that differs.\n\n"
       "MARGIN OFF (the start): the governor trusts the measurement. The wall drone's reference "
       "stops where it does without error (a body there would keep 7.5 cm clear), but the body "
       "sits 12 cm beyond it: it "
       "enters the wall by 4.6 cm, and mover and holder touch (0.09 m between centres, 0.2 m is "
       "contact). The violation counter climbs, the spheres turn red.\n\n"
       "MARGIN ON: error_position = 0.06 m, error_velocity = 0.1 m/s (also the governor panel's "
       "sliders). Walls, own spheres and pair radii are tightened by the margin mu_p (about "
       "0.19 m here), the thrust budget by mu_a. The wall drone's reference stops 19 cm farther "
       "back and its body keeps 14.7 cm clear; the pair stays 0.48 m apart; no violation. The "
       "cost: everyone stands farther off, and the traveller takes 9.2 s instead of 5.4 s to "
       "come within 0.2 m of its target.",
       false,
       false,
       {{"Margin off",
         [](governor::GovernorConfig& g) {
           g.error_position = 0.0;
           g.error_velocity = 0.0;
         }},
        {"Margin on",
         [](governor::GovernorConfig& g) {
           g.error_position = 0.06;
           g.error_velocity = 0.1;
         }}}},
      {"9. A hand-flown drone among governed ones", "hand_flown.yaml",
       "Drone 'pilot' is out of the governor: you fly it (drag its target, or the gamepad). Its "
       "reference is limited to 0.8 x its stated bounds, 0.5 m/s and 1 m/s^2.\n\n"
       "It sends no message. The governed drones only see where it is and its speed bound, so "
       "they keep out of everything it can reach within the reaction time (the orange ball) "
       "and step aside as it comes.\n\n"
       "Guaranteed while the pilot keeps the bound and the drones have room to retreat; a "
       "drone cornered against a wall cannot escape. Faster than the bound turns the ball red "
       "and is counted in the Safety panel.",
       false},
      {"10. A person walking through the swarm", "person_walk.yaml",
       "A person (a capsule 1.8 m tall, speed bound 0.5 m/s) walks through six hovering drones "
       "and back.\n\n"
       "Each drone keeps out of the person grown by 0.5 m/s x the reaction time (the orange "
       "rings), is pushed aside and circulates round it, then returns to its target. Watch the "
       "'obstacles' DSM bar and the clearance to the person in the Safety panel.",
       false},
  };
  return kLessons;
}

std::string find_asset(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("DERG_ASSETS"); env && *env) {
    const fs::path p = fs::path(env) / relative;
    if (fs::exists(p, ec)) return p.string();
  }
#ifdef DERG_ASSETS_DIR
  {
    const fs::path p = fs::path(DERG_ASSETS_DIR) / relative;
    if (fs::exists(p, ec)) return p.string();
  }
#endif
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    exe[n] = '\0';
    const fs::path p = fs::path(exe).parent_path().parent_path() / "share/derg/assets" / relative;
    if (fs::exists(p, ec)) return p.string();
  }
  return {};
}

}  // namespace derg::gui
