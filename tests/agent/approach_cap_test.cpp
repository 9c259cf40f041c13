// agent::cap_approach: the full flight level's approach-speed cap, checked against hand values and
// against the case that put a UAV into a trunk (forest_9, UVDAR + lidar, seed 9: a wrong UVDAR track
// rushing at the UAV pushed it past v_m straight at a thin trunk the cap knew about).
#include "uvswarm/agent/approach_cap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace uvswarm::agent {
namespace {

using geometry::Vec3;

ApproachCap cap_params() {
  ApproachCap c;
  c.decel_mps2 = 1.0;
  c.latency_s = 0.3;
  c.clearance_m = 0.8;
  c.neighbor_clearance_m = 1.6;
  c.max_speed_mps = 2.0;
  return c;
}

TEST(ApproachCap, StoppingSpeedCoversLatencyThenBraking) {
  const ApproachCap c = cap_params();
  // s t + s^2/(2a) = room: room 2 m, t 0.3 s, a 1: s = -0.3 + sqrt(0.09 + 4) = 1.7224...
  EXPECT_NEAR(stopping_speed(2.0, c), -0.3 + std::sqrt(0.09 + 4.0), 1e-12);
  const double s = stopping_speed(2.0, c);
  EXPECT_NEAR(s * c.latency_s + s * s / (2.0 * c.decel_mps2), 2.0, 1e-12);
  EXPECT_EQ(stopping_speed(0.0, c), 0.0);
  EXPECT_EQ(stopping_speed(-1.0, c), 0.0);  // Inside the clearance: no approach at all.
}

TEST(ApproachCap, OnlyTheApproachIsCapped) {
  const ApproachCap c = cap_params();
  // A trunk of radius 0.5 m whose centre is 2.3 m ahead: surface 1.8 m, room 1.0 m,
  // s_max = -0.3 + sqrt(0.09 + 2) = 1.1457. Moving (2, 1, 0): x capped to s_max, y untouched.
  const std::vector<ObstacleCircle> trunk{{{2.3, 0, 0}, 0.5}};
  const Vec3 v = cap_approach({1.5, 1.0, 0}, Vec3::Zero(), trunk, {}, {}, c);
  EXPECT_NEAR(v.x(), -0.3 + std::sqrt(0.09 + 2.0), 1e-12);
  EXPECT_NEAR(v.y(), 1.0, 1e-12);
  // Moving away or sideways: unchanged.
  EXPECT_EQ(cap_approach({-1.0, 1.0, 0}, Vec3::Zero(), trunk, {}, {}, c), Vec3(-1.0, 1.0, 0));
  // A wall 1.0 m to the left (nearest point (0, 1)): room 0.2 m; sliding along it is free.
  const std::vector<ObstacleLine> wall{{{0, -1, 0}, {0, 1.0, 0}}};
  const Vec3 w = cap_approach({1.5, 1.0, 0}, Vec3::Zero(), {}, wall, {}, c);
  EXPECT_NEAR(w.x(), 1.5, 1e-12);
  EXPECT_NEAR(w.y(), stopping_speed(0.2, c), 1e-12);
}

TEST(ApproachCap, TwoApproachingNeighborsEachShedHalfOfTheExcess) {
  const ApproachCap c = cap_params();
  const double s_max = stopping_speed(2.0, c);  // Neighbor 3.6 m ahead: room 2 m, s_max 1.7224.
  // Both at 2 m/s: each keeps to its half, s_max / 2; the second pass, against the same neighbor,
  // sheds half of what the neighbor's unchanged 2 m/s still leaves in excess.
  const std::vector<swarm::Neighbor> both{{{3.6, 0, 0}, {-2.0, 0, 0}}};
  const double half = 0.5 * s_max;
  EXPECT_NEAR(cap_approach({2.0, 0, 0}, Vec3::Zero(), {}, {}, both, c).x(),
              half - 0.5 * (half + 2.0 - s_max), 1e-12);
  // The neighbor faster (2.5 m/s) than we (1 m/s): the reciprocal half makes us give way more.
  const std::vector<swarm::Neighbor> fast{{{3.6, 0, 0}, {-2.5, 0, 0}}};
  const double pass1 = 1.0 - 0.5 * (1.0 + 2.5 - s_max);
  EXPECT_NEAR(cap_approach({1.0, 0, 0}, Vec3::Zero(), {}, {}, fast, c).x(),
              pass1 - 0.5 * (pass1 + 2.5 - s_max), 1e-12);
  ApproachCap off = c;
  off.neighbor_clearance_m = 0.0;
  EXPECT_EQ(cap_approach({2.0, 0, 0}, Vec3::Zero(), {}, {}, both, off), Vec3(2.0, 0, 0));
}

TEST(ApproachCap, AStillNeighborLeavesUsTheWholeExcess) {
  const ApproachCap c = cap_params();
  // The neighbor 3.6 m ahead is still (pinned against a trunk, say): its half would never be shed,
  // so we alone keep to s_max. (The reciprocal half alone gave 2 - 3/4 (2 - s_max) = 1.79 > s_max.)
  const std::vector<swarm::Neighbor> nb{{{3.6, 0, 0}, Vec3::Zero()}};
  const Vec3 v = cap_approach({2.0, 0.5, 0}, Vec3::Zero(), {}, {}, nb, c);
  EXPECT_NEAR(v.x(), stopping_speed(2.0, c), 1e-12);
  EXPECT_NEAR(v.y(), 0.5, 1e-12);  // Sideways untouched.
}

TEST(ApproachCap, ANeighborsRetreatIsNoRoomToCloseIn) {
  const ApproachCap c = cap_params();
  // forest_9 with UVDAR, seed 2, at 54.0 s: UAV 4 2.27 m from UAV 0 (room 0.67 m, s_max 0.896),
  // UAV 0 backing away at 0.43 m/s toward a trunk, where its obstacle cap stopped it half a second
  // later. Counting the retreat as room let UAV 4 come on at 1.3 m/s (closing 0.87 < s_max); the pair
  // then closed to 1.29 m. Now UAV 4 keeps to what it alone could stop from.
  const std::vector<swarm::Neighbor> nb{{{2.27, 0, 0}, {0.43, 0, 0}}};
  const Vec3 v = cap_approach({1.3, 0, 0}, Vec3::Zero(), {}, {}, nb, c);
  const double s_max = stopping_speed(2.27 - c.neighbor_clearance_m, c);
  EXPECT_NEAR(s_max, 0.896, 1e-3);
  EXPECT_NEAR(v.x(), s_max, 1e-12);
  // Within what we alone could stop from: unchanged, whatever the neighbor does.
  EXPECT_EQ(cap_approach({0.8, 0, 0}, Vec3::Zero(), {}, {}, nb, c), Vec3(0.8, 0, 0));
}

TEST(ApproachCap, AWrongTrackRushingAtUsNeverPushesUsIntoATrunkNorPastVmax) {
  const ApproachCap c = cap_params();
  // The seed-9 case in numbers (onboard trace at 42.5 s): the model asked (-0.86, 1.81); a trunk of
  // radius 0.21 m at (0.61, -0.58), its surface 0.63 m away; the phantom neighbor 1.3 m away at
  // (-0.9, 0.95), "closing" at 10 m/s. Before: the neighbor cap ran last and gave (2.26, -0.46).
  const std::vector<ObstacleCircle> trunk{{{0.61, -0.58, 0}, 0.21}};
  const Vec3 n = Vec3(-0.9, 0.95, 0).normalized();
  const std::vector<swarm::Neighbor> phantom{{Vec3(-0.9, 0.95, 0), Vec3(-10.0 * n)}};
  const Vec3 v = cap_approach({-0.86, 1.81, 0}, Vec3::Zero(), trunk, {}, phantom, c);
  EXPECT_LE(v.norm(), c.max_speed_mps + 1e-12);
  const Vec3 toward_trunk = Vec3(0.61, -0.58, 0).normalized();
  EXPECT_LE(v.dot(toward_trunk), 1e-12) << v.transpose();  // Inside the clearance: no approach at all.
  // Giving way to the phantom would be toward the trunk (they lie on the same side): the trunk wins
  // and the UAV nearly stops.
}

}  // namespace
}  // namespace uvswarm::agent
