// Sensor synthesis: what each agent is given of the truth.
#include "uvswarm/sim/perception.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace uvswarm::sim {
namespace {

world::World sample_world() {
  world::World w;
  for (int i = 0; i < 30; ++i)
    w.cylinders.push_back({{std::fmod(i * 7.7, 40.0) - 20.0, std::fmod(i * 5.3, 30.0) - 15.0}, 0.2 + 0.01 * i, 10.0});
  w.walls.push_back({{-5, 20}, {15, 20}, 0.5, 8.0});
  return w;
}

TEST(ObstacleIndex, NearestDistanceMatchesBruteForceWithinRange) {
  const world::World w = sample_world();
  const double range = 14.0;
  const ObstacleIndex index(w, range);
  for (int k = 0; k < 500; ++k) {
    const Vec3 p(std::fmod(k * 3.71, 60.0) - 30.0, std::fmod(k * 2.39, 50.0) - 25.0, std::fmod(k * 0.37, 12.0));
    const double brute = world::nearest_obstacle_distance(w, p);
    const double indexed = index.nearest_distance(p);
    if (brute <= range) EXPECT_DOUBLE_EQ(indexed, brute) << "point " << k;  // Same obstacle, same formula.
    else EXPECT_GE(indexed, brute) << "point " << k;  // Beyond the range the index may see nothing.
  }
}

TEST(SynthesizeObstacles, CirclesAndLinesInTheHeadingFrameAtTheUavsAltitude) {
  world::World w;
  w.cylinders.push_back({{10, 0}, 0.5, 6.0});
  w.walls.push_back({{0, -5}, {0, 5}, 0.4, 6.0});
  const ObstacleIndex index(w, 14.0);
  ObstaclePerception cfg;
  agent::SensorFrame f;
  // UAV at (5, 0, 3) heading +y (yaw 90 deg): the trunk is 5 m to its right (-y in H), the wall's
  // face 4.8 m to its left (-x in W is +y in H).
  synthesize_obstacles(cfg, index, {5, 0, 3}, M_PI / 2, 0.4, f);
  ASSERT_EQ(f.circles.size(), 1u);
  EXPECT_NEAR(f.circles[0].c_H.x(), 0.0, 1e-12);
  EXPECT_NEAR(f.circles[0].c_H.y(), -5.0, 1e-12);
  EXPECT_EQ(f.circles[0].radius_m, 0.5);
  ASSERT_EQ(f.lines.size(), 1u);
  EXPECT_NEAR(f.lines[0].p_nearest_H.y(), 4.8, 1e-12);  // Surface at x = 0.2 in W.
  EXPECT_NEAR(f.lines[0].n_H.y(), -1.0, 1e-12);         // Normal points from the wall to the UAV.
  // Above the tops (+ clearance) nothing is seen; within the clearance it still is.
  f.clear_outputs();
  synthesize_obstacles(cfg, index, {5, 0, 6.5}, 0.0, 0.4, f);
  EXPECT_EQ(f.circles.size() + f.lines.size(), 0u);
  synthesize_obstacles(cfg, index, {5, 0, 6.3}, 0.0, 0.4, f);
  EXPECT_EQ(f.circles.size() + f.lines.size(), 2u);
}

TEST(SynthesizeNeighbors, IdealIsTheTruthWithinRangeAndFieldOfView) {
  const std::vector<Vec3> p = {{0, 0, 5}, {3, 0, 5}, {-3, 0, 5}, {0, 20, 5}};
  const std::vector<double> yaw = {0, 0, 0, 0};
  UniformGrid grid;
  grid.build(p, 15.0);
  NeighborPerception cfg;
  cfg.range_m = 15.0;
  cfg.fov_azimuth_rad = M_PI;  // Forward half only.
  world::Rng rng(1, 0, world::kStreamNeighborNoise);
  std::vector<agent::NeighborDetection> out;
  synthesize_neighbors(cfg, 0, 1.5, p, yaw, grid, rng, out);
  ASSERT_EQ(out.size(), 1u);  // Behind (-3, 0) is outside the field of view, (0, 20) out of range.
  EXPECT_EQ(out[0].id, 1);
  EXPECT_EQ(out[0].p_H, Vec3(3, 0, 0));
  EXPECT_EQ(out[0].t_s, 1.5);
}

TEST(SynthesizeNeighbors, NoisyRangeErrorHasTheConfiguredSpread) {
  const std::vector<Vec3> p = {{0, 0, 5}, {6, 0, 5}};
  const std::vector<double> yaw = {0, 0};
  UniformGrid grid;
  grid.build(p, 15.0);
  NeighborPerception cfg;
  cfg.model = NeighborModel::kNoisy;
  cfg.sigma_r_m = 0.5;
  cfg.dropout = 0.2;
  world::Rng rng(3, 0, world::kStreamNeighborNoise);
  double sum = 0, sum2 = 0;
  int kept = 0;
  const int trials = 20000;
  for (int k = 0; k < trials; ++k) {
    std::vector<agent::NeighborDetection> out;
    synthesize_neighbors(cfg, 0, 0.0, p, yaw, grid, rng, out);
    for (const auto& d : out) {
      const double e = d.p_H.norm() - 6.0;
      sum += e;
      sum2 += e * e;
      ++kept;
    }
  }
  const double mean = sum / kept, sd = std::sqrt(sum2 / kept - mean * mean);
  // 16,000 samples: the standard error of the mean is 0.004 m, of the spread about 0.003 m.
  EXPECT_NEAR(mean, 0.0, 0.02);
  EXPECT_NEAR(sd, 0.5, 0.015);
  EXPECT_NEAR(static_cast<double>(kept) / trials, 0.8, 0.015);  // Dropout 0.2 (sd 0.003).
}

}  // namespace
}  // namespace uvswarm::sim
