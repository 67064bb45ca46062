// Neighbour (Verlet) lists over a set of points, shared by the simulation's pair search and the
// radio channel's delivery.
#pragma once

#include "core/common/types.h"
#include "core/world/neighbour_grid.h"

#include <cstdint>
#include <vector>

namespace derg::sim {

// Below this many agents the loops run on one thread (a parallel region costs more than it saves).
inline constexpr int kParallelMin = 32;

// For each point the others within `radius` of it at the points `at` of the build, by increasing
// index (idx[start[i] .. start[i+1])). Serves every query of radius r ≤ radius − 2·(largest
// displacement since); ensure() rebuilds it through the grid when that fails.
struct NeighbourList {
  std::vector<int> start, idx;
  std::vector<Vec3> at;
  double radius = -1.0;      // m (< 0: not built)
  std::uint64_t builds = 0;  // rebuilds since construction
  void ensure(const std::vector<Vec3>& pts, double r, world::NeighbourGrid& grid);
};

// Calls fn(j) for every point j != i with ‖p_j − p_i‖ ≤ radius, in increasing j: from the
// neighbour list (list_start/list, valid for this radius), or with the naive O(N²) loop
// (benchmarks compare the two).
template <class Fn>
void for_each_neighbour(bool brute, const std::vector<int>& list_start, const std::vector<int>& list,
                        const std::vector<Vec3>& pts, int i, double radius, Fn&& fn) {
  const double r2 = radius * radius;
  const Vec3& pi = pts[i];
  if (!brute) {
    for (int s = list_start[i]; s < list_start[i + 1]; ++s) {
      const int j = list[s];
      if ((pts[j] - pi).squaredNorm() <= r2) fn(j);
    }
    return;
  }
  const int n = static_cast<int>(pts.size());
  for (int j = 0; j < n; ++j)
    if (j != i && (pts[j] - pi).squaredNorm() <= r2) fn(j);
}

}  // namespace derg::sim
