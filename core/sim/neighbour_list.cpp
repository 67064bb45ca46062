#include "core/sim/neighbour_list.h"

#include <algorithm>
#include <cmath>

namespace derg::sim {

namespace {
// Extra reach of the neighbour list beyond the radius asked for, m: a list built with radius
// r + skin stays valid until agents have moved (skin)/2 (about 25 steps at 2 m/s).
double list_skin(double r) { return 0.1 + 0.1 * r; }
}  // namespace

void NeighbourList::ensure(const std::vector<Vec3>& pts, double r, world::NeighbourGrid& grid) {
  const int n = static_cast<int>(pts.size());
  // Valid while r + 2·(largest displacement since the build) ≤ radius: a pair within r now was
  // within radius at the build. Non-finite points force a rebuild.
  bool valid = radius >= 0.0 && static_cast<int>(at.size()) == n;
  double d2_max = 0.0;
  int bad = 0;
  if (valid) {
#pragma omp parallel for schedule(static) reduction(max : d2_max) reduction(+ : bad) if (n > kParallelMin)
    for (int i = 0; i < n; ++i) {
      const double d2 = (pts[i] - at[i]).squaredNorm();
      bad += !(d2 <= 1e300);
      d2_max = std::max(d2_max, d2);
    }
  }
  valid = valid && bad == 0;
  if (valid && r + 2.0 * std::sqrt(d2_max) + 1e-9 <= radius) return;
  // Rebuild through the grid: each point's neighbours within radius, sorted by index.
  ++builds;
  radius = r + list_skin(r);
  at = pts;
  grid.build(pts, 2.0 * radius);  // queries of radius ≤ cell/2 visit 8 cells
  start.assign(n + 1, 0);
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int c = 0;
    grid.for_each_within(i, radius, [&](int) { ++c; });
    start[i + 1] = c;
  }
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  idx.resize(static_cast<std::size_t>(start[n]));
#pragma omp parallel for schedule(static) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int k = start[i];
    grid.for_each_within(i, radius, [&](int j) { idx[k++] = j; });
    std::sort(idx.begin() + start[i], idx.begin() + start[i + 1]);
  }
}

}  // namespace derg::sim
