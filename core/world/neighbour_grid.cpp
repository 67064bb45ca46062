// Uniform hashed grid, built by a counting sort (deterministic order).
#include "core/world/neighbour_grid.h"

#include <algorithm>
#include <cmath>

namespace derg::world {

std::int64_t NeighbourGrid::coord(double x) const {
  // Non-finite or far-away coordinates share one clamped cell instead of overflowing the cast.
  const double c = std::floor(x / cell_);
  if (!(c > -1e15 && c < 1e15)) return c > 0 ? 1000000000000000 : -1000000000000000;
  return static_cast<std::int64_t>(c);
}

std::uint64_t NeighbourGrid::bucket_of(std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
  // Large primes (Teschner et al. 2003 spatial hashing), masked to the table size.
  const std::uint64_t h = static_cast<std::uint64_t>(cx) * 73856093ull ^ static_cast<std::uint64_t>(cy) * 19349663ull ^
                          static_cast<std::uint64_t>(cz) * 83492791ull;
  return h & mask_;
}

void NeighbourGrid::build(const std::vector<Vec3>& points, double cell) {
  pts_ = &points;
  cell_ = cell > 0.0 && std::isfinite(cell) ? cell : 1.0;
  const std::size_t n = points.size();
  std::size_t buckets = 64;
  while (buckets < 2 * n) buckets <<= 1;
  mask_ = buckets - 1;
  start_.assign(buckets + 1, 0);
  bucket_.resize(n);
  order_.resize(n);
  cell_of_.resize(n);
  sorted_cell_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = points[i];
    const Cell c{coord(p.x()), coord(p.y()), coord(p.z())};
    const std::uint64_t b = bucket_of(c.x, c.y, c.z);
    cell_of_[i] = c;
    bucket_[i] = b;
    ++start_[b + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const int s = fill_[bucket_[i]]++;
    order_[s] = static_cast<int>(i);
    sorted_cell_[s] = cell_of_[i];
  }
}

void NeighbourGrid::query(int i, double radius, std::vector<int>& out) const {
  out.clear();
  for_each_within(i, radius, [&](int j) { out.push_back(j); });
  std::sort(out.begin(), out.end());
}

}  // namespace derg::world
