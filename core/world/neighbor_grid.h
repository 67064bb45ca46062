// Uniform-grid neighbour search in O(N): points are binned into cubic cells of edge `cell`
// (the largest interaction distance); a query visits the 27 cells around a point. Built by a
// counting sort, so results (and their order) are deterministic. Cells hash into a table of
// size ≥ N, so the memory is O(N) whatever the extent of the swarm.
#pragma once

#include "core/common/types.h"

#include <cstdint>
#include <vector>

namespace derg::world {

class NeighborGrid {
 public:
  // Rebuilds the grid over `points` with cell edge `cell` (m, > 0).
  void build(const std::vector<Vec3>& points, double cell);
  // Calls fn(j) for every point j != i with ‖p_j − p_i‖ ≤ radius (radius ≤ cell), in a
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
  std::vector<int> start_;   // bucket -> first index in order_ (size buckets+1)
  std::vector<int> order_;   // point indices sorted by bucket, then by index
  std::vector<std::uint64_t> bucket_;  // bucket of each point
  std::vector<int> fill_;              // scratch for the counting sort
  std::vector<Cell> cell_of_;          // cell of each point
  std::vector<Cell> sorted_cell_;      // cell of each entry of order_
};

template <class Fn>
void NeighborGrid::for_each_within(int i, double radius, Fn&& fn) const {
  const Vec3& pi = (*pts_)[i];
  const std::int64_t cx = coord(pi.x()), cy = coord(pi.y()), cz = coord(pi.z());
  const double r2 = radius * radius;
  for (std::int64_t dx = -1; dx <= 1; ++dx)
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        const Cell c{cx + dx, cy + dy, cz + dz};
        const std::uint64_t b = bucket_of(c.x, c.y, c.z);
        // A bucket may hold points of other cells (hash collisions): keep this cell's only, so
        // that no point is visited twice.
        for (int s = start_[b]; s < start_[b + 1]; ++s) {
          if (!(sorted_cell_[s] == c)) continue;
          const int j = order_[s];
          if (j == i) continue;
          if (((*pts_)[j] - pi).squaredNorm() <= r2) fn(j);
        }
      }
}

}  // namespace derg::world
