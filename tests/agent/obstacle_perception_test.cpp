// Unit tests of src/uvswarm/agent/obstacle_perception: the known level's output kept until replaced,
// the inflation into virtual particles (own radius, braking margin), and the laser's extraction with
// the hold of a garbage scan.
#include "uvswarm/agent/obstacle_perception.hpp"
#include "scan_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace uvswarm::agent {
namespace {


void expect_near(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tol) << "actual " << actual.transpose() << ", expected "
                                                    << expected.transpose();
}

SensorFrame known(double t_s, std::vector<ObstacleCircle> circles, std::vector<ObstacleLine> lines) {
  SensorFrame f;
  f.t_s = t_s;
  f.obstacles_updated = true;
  f.circles = std::move(circles);
  f.lines = std::move(lines);
  return f;
}

const std::vector<swarm::VirtualParticle>& particles(ObstaclePerception& o, const OwnState& own) {
  const Vec3 v_H = geometry::unrotate_yaw(own.yaw_rad, own.v_W);
  return o.particles({.own = own, .v_own_H = v_H});
}

TEST(ObstaclePerception, KnownObstaclesAreKeptUntilTheNextOutput) {
  ObstaclePerception o(ObstaclePerceptionParams{});
  const OwnState own;
  o.update({.frame = known(0.0, {{{4, 0, 0}, 1.0}}, {}), .own = own, .neighbors_H = {}});
  SensorFrame nothing;  // No new output: kept.
  o.update({.frame = nothing, .own = own, .neighbors_H = {}});
  EXPECT_EQ(o.circles().size(), 1u);
  o.update({.frame = known(0.2, {}, {}), .own = own, .neighbors_H = {}});  // An empty output: none.
  EXPECT_TRUE(o.circles().empty());
  EXPECT_TRUE(particles(o, own).empty());
}

TEST(ObstaclePerception, ObstaclesAreInflatedByTheMarginIntoParticles) {
  // Margin 0.5 m, own velocity (1, 2, 0). Circle (4, 0, 0), r 1 -> r' 1.5: x = (2.5, 0, 0),
  // v = (1.5 / 4)(0, 2, 0). Line n (0, 1, 0) at 3 m -> moved 0.5 m toward us: x = (0, -2.5, 0), v = (1, 0, 0) / 2.5.
  ObstaclePerceptionParams p;
  p.margin_m = 0.5;
  ObstaclePerception o(p);
  const OwnState own{{0, 0, 0}, {1, 2, 0}, 0.0};
  o.update({.frame = known(0.0, {{{4, 0, 0}, 1.0}}, {{{0, 1, 0}, {0, -3, 0}}}), .own = own, .neighbors_H = {}});
  const auto& ps = particles(o, own);
  ASSERT_EQ(ps.size(), 2u);
  expect_near(ps[0].x_m, {2.5, 0, 0}, 1e-12);
  expect_near(ps[0].v_mps, {0, 0.75, 0}, 1e-12);
  expect_near(ps[1].x_m, {0, -2.5, 0}, 1e-12);
  expect_near(ps[1].v_mps, {0.4, 0, 0}, 1e-12);
  EXPECT_EQ(o.last_particles().size(), 2u);
  EXPECT_EQ(o.circles()[0].radius_m, 1.0);  // The perception itself is not inflated.
}

TEST(ObstaclePerception, AnObstacleNearerThanItsInflationStillPushesOut) {
  // Centre 0.2 m away, radius 0.5 m: the particle is held 0.05 m in front of us, on the obstacle's side.
  ObstaclePerceptionParams p;
  p.margin_m = 0.3;
  ObstaclePerception o(p);
  const OwnState own;
  o.update({.frame = known(0.0, {{{0.2, 0, 0}, 0.5}}, {{{0, 1, 0}, {0, -0.1, 0}}}), .own = own, .neighbors_H = {}});
  const auto& ps = particles(o, own);
  ASSERT_EQ(ps.size(), 2u);
  expect_near(ps[0].x_m, {0.05, 0, 0}, 1e-12);
  expect_near(ps[1].x_m, {0, -0.05, 0}, 1e-12);  // A line 0.1 m away: moved only up to 0.05 m from us.
}

TEST(ObstaclePerception, TheBrakingMarginGrowsWithTheSquareOfTheSpeed) {
  // Factor 1, 2 m/s^2: at 2 m/s horizontally, v^2 / (2 a) = 1 m more; the vertical speed does not count.
  ObstaclePerceptionParams p;
  p.braking_margin_factor = 1.0;
  p.braking_decel_mps2 = 2.0;
  ObstaclePerception o(p);
  const SensorFrame f = known(0.0, {{{6, 0, 0}, 1.0}}, {});
  o.update({.frame = f, .own = OwnState{}, .neighbors_H = {}});
  EXPECT_NEAR(particles(o, OwnState{}).at(0).x_m.x(), 5.0, 1e-12);  // At rest: r' = 1.
  const OwnState fast{{0, 0, 0}, {0, 2, 3}, 0.0};
  EXPECT_NEAR(particles(o, fast).at(0).x_m.x(), 4.0, 1e-12);  // r' = 2.
}

using fixtures::scan_of_circle;

TEST(ObstaclePerception, AGarbageScanHoldsTheLastObstaclesForTheHoldThenDropsThem) {
  ObstaclePerceptionParams p;
  p.lidar = std::make_shared<const lidar::ExtractorParams>();
  p.lidar_hold_s = 0.25;
  ObstaclePerception o(p);
  const OwnState own{{0, 0, 3}, {0, 0, 0}, 0.0};
  SensorFrame f;
  f.scan = scan_of_circle(0.0, {2.0, 0.0, 0.0}, 0.3);
  ASSERT_TRUE(o.extracts(f));
  o.update({.frame = f, .own = own, .neighbors_H = {}});
  ASSERT_EQ(o.circles().size(), 1u);
  EXPECT_NEAR(o.circles()[0].c_H.x(), 2.0, 0.05);
  f.scan.ranges_m.assign(1600, std::numeric_limits<float>::quiet_NaN());
  f.t_s = f.scan.t_s = 0.2;
  o.update({.frame = f, .own = own, .neighbors_H = {}});
  EXPECT_EQ(o.circles().size(), 1u) << "0.2 s after the last usable scan: held";
  f.t_s = f.scan.t_s = 0.3;
  o.update({.frame = f, .own = own, .neighbors_H = {}});
  EXPECT_TRUE(o.circles().empty()) << "0.3 s > lidar_hold_s: dropped";
  EXPECT_EQ(o.lidar_counts().scans, 3);
  EXPECT_EQ(o.lidar_counts().garbage_scans, 2);
  EXPECT_EQ(o.lidar_counts().circles, 1);
  // A scan that is not fresh is not extracted; the known level's fields are ignored with a laser.
  f.scan.fresh = false;
  f.obstacles_updated = true;
  f.circles = {{{4, 0, 0}, 1.0}};
  EXPECT_FALSE(o.extracts(f));
  o.update({.frame = f, .own = own, .neighbors_H = {}});
  EXPECT_TRUE(o.circles().empty());
  EXPECT_EQ(o.lidar_counts().scans, 3);
}

TEST(ObstaclePerception, TheLasersReturnsFromANeighborAreNotObstacles) {
  ObstaclePerceptionParams p;
  p.lidar = std::make_shared<const lidar::ExtractorParams>();
  ObstaclePerception o(p);
  SensorFrame f;
  f.scan = scan_of_circle(0.0, {3.0, 0.0, 0.0}, 0.3);
  const std::vector<Vec3> neighbor_H{{3.2, 0.3, 0.0}};  // A noisy estimate of the UAV whose body that is.
  o.update({.frame = f, .own = OwnState{{0, 0, 3}, {0, 0, 0}, 0.0}, .neighbors_H = neighbor_H});
  EXPECT_TRUE(o.circles().empty());
  EXPECT_EQ(o.lidar_counts().neighbor_groups, 1);
}

}  // namespace
}  // namespace uvswarm::agent
