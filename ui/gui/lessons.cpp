#include "ui/gui/lessons.h"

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
       "Three copies of the same flight, one per DSM type, side by side with the same camera. "
       "The same 2 m jump repeats every 6 s; drag the target in any view and all three get it.\n"
       "  Lyapunov (left): the traditional level set, conservative: slowest.\n"
       "  Optimal Lyapunov (middle): a level set aligned with the thrust limit: faster.\n"
       "  Trajectory (right): predicts the closed loop over a horizon: fastest, more computing.\n"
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
      {"7. A hand-flown drone among governed ones", "hand_flown.yaml",
       "Drone 'pilot' is out of the governor: you fly it (drag its target, or the gamepad). Its "
       "reference is limited to 0.8 x its stated bounds, 0.5 m/s and 1 m/s^2.\n\n"
       "It sends no message. The governed drones only see where it is and its speed bound, so "
       "they keep out of everything it can reach within the reaction time (the orange ball) "
       "and step aside as it comes.\n\n"
       "Guaranteed while the pilot keeps the bound and the drones have room to retreat; a "
       "drone cornered against a wall cannot escape. Faster than the bound turns the ball red "
       "and is counted in the Safety panel.",
       false},
      {"8. A person walking through the swarm", "person_walk.yaml",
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
