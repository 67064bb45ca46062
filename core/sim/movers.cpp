// People's paths and the checks of mover settings (movers.h, docs/theory.md §15).
#include "core/sim/movers.h"

#include <cmath>
#include <sstream>

namespace derg::sim {

namespace {
std::string num(double x) {
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}
bool in(double x, double lo, double hi) { return std::isfinite(x) && x > lo && x <= hi; }
}  // namespace

Vec3 mover_path_position(const MoverSetup& m, double t) {
  const std::vector<MoverWaypoint>& p = m.path;
  if (p.empty()) return Vec3::Zero();
  if (!(t > p.front().t)) return Vec3(p.front().x, p.front().y, 0.0);
  for (std::size_t k = 1; k < p.size(); ++k)
    if (t < p[k].t) {
      const double s = (t - p[k - 1].t) / (p[k].t - p[k - 1].t);
      return Vec3(p[k - 1].x + s * (p[k].x - p[k - 1].x), p[k - 1].y + s * (p[k].y - p[k - 1].y), 0.0);
    }
  return Vec3(p.back().x, p.back().y, 0.0);
}

Error validate_mover(const MoverSetup& m, int index, double room_height) {
  const std::string f = "movers[" + std::to_string(index) + "].";
  if (!in(m.radius, 0.0, 2.0)) return Error(f + "radius = " + num(m.radius) + " is outside (0, 2] m");
  if (!(std::isfinite(m.height) && m.height > m.radius && m.height <= room_height))
    return Error(f + "height = " + num(m.height) + " is outside (radius = " + num(m.radius) +
                 ", room height = " + num(room_height) + "] m");
  if (!in(m.max_speed, 0.0, 10.0)) return Error(f + "max_speed = " + num(m.max_speed) + " is outside (0, 10] m/s");
  if (m.path.empty()) return Error(f + "path is empty; expected at least one waypoint");
  for (std::size_t k = 0; k < m.path.size(); ++k) {
    const MoverWaypoint& w = m.path[k];
    const std::string g = f + "path[" + std::to_string(k) + "]";
    if (!(std::isfinite(w.t) && w.t >= 0.0)) return Error(g + ".t = " + num(w.t) + " is not a time ≥ 0 s");
    if (!(std::isfinite(w.x) && std::isfinite(w.y))) return Error(g + ".at is not finite");
    if (k > 0 && !(w.t > m.path[k - 1].t))
      return Error(g + ".t = " + num(w.t) + " s does not come after the previous waypoint's " + num(m.path[k - 1].t) +
                   " s");
  }
  return {};
}

Error validate_hand_flown(const HandFlown& h, int agent) {
  if (!h.on) return {};
  const std::string f = "agents[" + std::to_string(agent) + "].hand_flown.";
  if (!in(h.max_speed, 0.0, 10.0)) return Error(f + "max_speed = " + num(h.max_speed) + " is outside (0, 10] m/s");
  if (!in(h.max_accel, 0.0, 50.0)) return Error(f + "max_accel = " + num(h.max_accel) + " is outside (0, 50] m/s²");
  return {};
}

}  // namespace derg::sim
