#include "core/common/rng.h"
#include "core/world/neighbour_grid.h"

#include <gtest/gtest.h>

using namespace derg;

TEST(NeighbourGrid, MatchesBruteForce) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 2000; ++i) {
    pts.emplace_back(8.0 * u01(hash_u64(1, i, 0)) - 4.0, 8.0 * u01(hash_u64(1, i, 1)) - 4.0,
                     3.0 * u01(hash_u64(1, i, 2)));
  }
  pts.emplace_back(pts[5]);  // a coincident point
  world::NeighbourGrid g;
  g.build(pts, 0.5);
  std::vector<int> got;
  for (int i = 0; i < static_cast<int>(pts.size()); i += 7) {
    for (double r : {0.2, 0.5}) {
      g.query(i, r, got);
      std::vector<int> want;
      for (int j = 0; j < static_cast<int>(pts.size()); ++j)
        if (j != i && (pts[j] - pts[i]).norm() <= r) want.push_back(j);
      ASSERT_EQ(got, want) << "point " << i << " radius " << r;
    }
  }
}

TEST(NeighbourGrid, SurvivesNonFiniteAndFarPoints) {
  std::vector<Vec3> pts{Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(1e300, 0, 0), Vec3(std::nan(""), 0, 0)};
  world::NeighbourGrid g;
  g.build(pts, 0.5);
  std::vector<int> got;
  g.query(0, 0.5, got);
  EXPECT_EQ(got, std::vector<int>{1});
}
