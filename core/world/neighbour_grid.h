// Uniform-grid neighbour search in O(N): points are binned into cubic cells of edge `cell`
// (the largest interaction distance); a query visits the 27 cells around a point. Built by a
// counting sort, so results (and their order) are deterministic. Cells hash into a table of
// size ≥ N, so the memory is O(N) whatever the extent of the swarm.
#pragma once

#include "core/common/types.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace derg::world {

class NeighbourGrid {
 public:
  // Rebuilds the grid over `points` with cell edge `cell` (m, > 0).
  void build(const std::vector<Vec3>& points, double cell);
  // Calls fn(j) for every point j != i with ‖p_j − p_i‖ ≤ radius (radius ≤ cell; fastest with
  // radius ≤ cell/2, which visits 8 cells instead of 27), in a
  // deterministic order (by cell, then index); query() returns them sorted.
  template <class Fn>
  void for_each_within(int i, double radius, Fn&& fn) const;
  // Indices j != i within radius, increasing, appended to out (cleared first).
  void query(int i, double radius, std::vector<int>& out) const;
  double cell() const { return cell_; }
  int size() const { return static_cast<int>(pts_ ? pts_->size() : 0); }

 private:
  struct Cell {
    std::int64_t x, y, z;
    bool operator==(const Cell&) const = default;
  };
  std::uint64_t bucket_of(std::int64_t cx, std::int64_t cy, std::int64_t cz) const;
  std::int64_t coord(double x) const;
  const std::vector<Vec3>* pts_ = nullptr;
  double cell_ = 1.0;
  std::uint64_t mask_ = 0;
  std::vector<int> start_;             // bucket -> first index in order_ (size buckets+1)
  std::vector<int> order_;             // point indices sorted by bucket, then by index
  std::vector<std::uint64_t> bucket_;  // bucket of each point
  std::vector<int> fill_;              // scratch for the counting sort
  std::vector<Cell> cell_of_;          // cell of each point
  std::vector<Cell> sorted_cell_;      // cell of each entry of order_
};

template <class Fn>
void NeighbourGrid::for_each_within(int i, double radius, Fn&& fn) const {
  const Vec3& pi = (*pts_)[i];
  const std::int64_t c[3] = {coord(pi.x()), coord(pi.y()), coord(pi.z())};
  // A ball of radius ≤ cell/2 touches at most 2 cells per axis: the point's own and the one on
  // the side of the nearer face (8 cells instead of 27). Larger radii visit all 27 neighbours.
  std::int64_t lo[3], hi[3];
  const bool octant = 2.0 * radius <= cell_;
  for (int a = 0; a < 3; ++a) {
    if (octant) {
      const double f = pi[a] / cell_ - std::floor(pi[a] / cell_);
      lo[a] = f < 0.5 ? c[a] - 1 : c[a];
      hi[a] = lo[a] + 1;
    } else {
      lo[a] = c[a] - 1;
      hi[a] = c[a] + 1;
    }
  }
  const double r2 = radius * radius;
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const Cell cc{x, y, z};
        const std::uint64_t b = bucket_of(x, y, z);
        // A bucket may hold points of other cells (hash collisions): keep this cell's only, so
        // that no point is visited twice.
        for (int s = start_[b]; s < start_[b + 1]; ++s) {
          if (!(sorted_cell_[s] == cc)) continue;
          const int j = order_[s];
          if (j == i) continue;
          if (((*pts_)[j] - pi).squaredNorm() <= r2) fn(j);
        }
      }
}

}  // namespace derg::world
