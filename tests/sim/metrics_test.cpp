// Swarm metrics (REFERENCE §5) on configurations whose values are known by hand.
#include "uvswarm/sim/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace uvswarm::sim::metrics {
namespace {

constexpr double kTol = 1e-12;  // Closed-form arithmetic on a few numbers.

UniformGrid grid_on(const std::vector<Vec3>& p, double cell) {
  UniformGrid g;
  g.build(p, cell);
  return g;
}

TEST(PairDistances, ThreeOnALine) {
  const std::vector<Vec3> p = {{0, 0, 0}, {3, 0, 0}, {7, 0, 0}};
  const PairStats s = pair_distances(p);
  EXPECT_NEAR(s.min_m, 3.0, kTol);
  EXPECT_NEAR(s.mean_m, (3.0 + 7.0 + 4.0) / 3.0, kTol);
}

TEST(PairDistances, SingleUavHasNoPair) {
  EXPECT_TRUE(std::isinf(pair_distances({{1, 2, 3}}).min_m));
}

TEST(Order, AlignedIsOneOpposedIsMinusOne) {
  const std::vector<Vec3> p = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  const auto g = grid_on(p, 5.0);
  EXPECT_NEAR(order(p, {{1, 0, 0}, {2, 0, 0}, {0.5, 0, 0}}, 5.0, g), 1.0, kTol);
  const std::vector<Vec3> two = {{0, 0, 0}, {2, 0, 0}};
  EXPECT_NEAR(order(two, {{1, 0, 0}, {-1, 0, 0}}, 5.0, grid_on(two, 5.0)), -1.0, kTol);
  // Perpendicular velocities: 0.
  EXPECT_NEAR(order(two, {{1, 0, 0}, {0, 3, 0}}, 5.0, grid_on(two, 5.0)), 0.0, kTol);
}

TEST(Order, NeighborsOutsideTheRadiusDoNotCount) {
  const std::vector<Vec3> p = {{0, 0, 0}, {10, 0, 0}};
  EXPECT_EQ(order(p, {{1, 0, 0}, {-1, 0, 0}}, 5.0, grid_on(p, 10.0)), 0.0);
}

TEST(DeviationEnergy, PerfectLatticeIsZeroAndStretchIsCounted) {
  // Equilateral triangle of side d: every edge at d.
  const double d = 3.0;
  const std::vector<Vec3> tri = {{0, 0, 0}, {d, 0, 0}, {d / 2, d * std::sqrt(3.0) / 2, 0}};
  EXPECT_NEAR(deviation_energy(tri, d, grid_on(tri, 1.2 * d)), 0.0, 1e-12);
  // Two UAVs at 1.1 d: one edge, counted from both ends: E = 2 (0.1 d)^2 / (1 + 1) / d^2 = 0.01.
  const std::vector<Vec3> pair = {{0, 0, 0}, {1.1 * d, 0, 0}};
  EXPECT_NEAR(deviation_energy(pair, d, grid_on(pair, 1.2 * d)), 0.01, 1e-12);
}

TEST(Components, UnionAndConnectivity) {
  // A path of three UAVs 4 m apart with radius 5: connected; Laplacian eigenvalues 0, 1, 3.
  const std::vector<Vec3> path = {{0, 0, 0}, {4, 0, 0}, {8, 0, 0}};
  const auto g = grid_on(path, 5.0);
  const int c = components(path, 5.0, g);
  EXPECT_EQ(c, 1);
  EXPECT_NEAR(union_metric(3, c), 1.0, kTol);
  EXPECT_NEAR(connectivity(path, 5.0, g, c), 1.0 / 3.0, 1e-9);  // Eigen solver accuracy.
  // Pull the last one away: two components, union 1/2, connectivity 0.
  const std::vector<Vec3> split = {{0, 0, 0}, {4, 0, 0}, {20, 0, 0}};
  const auto g2 = grid_on(split, 5.0);
  const int c2 = components(split, 5.0, g2);
  EXPECT_EQ(c2, 2);
  EXPECT_NEAR(union_metric(3, c2), 0.5, kTol);
  EXPECT_EQ(connectivity(split, 5.0, g2, c2), 0.0);
}

TEST(Components, SparseConnectivityMatchesDense) {
  // A random geometric graph of 300 UAVs: the shift-and-invert path agrees with the dense one.
  std::vector<Vec3> p;
  for (int i = 0; i < 300; ++i)
    p.emplace_back(std::fmod(i * 7.31, 30.0), std::fmod(i * 3.17, 30.0), std::fmod(i * 1.37, 6.0));
  const auto g = grid_on(p, 8.0);
  const int c = components(p, 8.0, g);
  ASSERT_EQ(c, 1);
  const double dense = connectivity(p, 8.0, g, c, 1000), sparse = connectivity(p, 8.0, g, c, 2);
  EXPECT_GT(dense, 0.0);
  EXPECT_NEAR(sparse, dense, 1e-8 * dense + 1e-12);  // Both converge to ~1e-10 relative.
}

TEST(UniformGrid, FindsExactlyThePointsWithinTheRadius) {
  std::vector<Vec3> p;
  for (int i = 0; i < 200; ++i) p.emplace_back(std::fmod(i * 7.31, 40.0), std::fmod(i * 3.17, 25.0), std::fmod(i * 1.3, 6.0));
  UniformGrid g;
  g.build(p, 4.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::vector<int> found;
    g.for_each_within(p[i], 4.0, [&](int j) { found.push_back(j); });
    std::vector<int> brute;
    for (std::size_t j = 0; j < p.size(); ++j)
      if ((p[j] - p[i]).norm() <= 4.0) brute.push_back(static_cast<int>(j));
    std::sort(found.begin(), found.end());
    EXPECT_EQ(found, brute) << "point " << i;
  }
}

}  // namespace
}  // namespace uvswarm::sim::metrics
