// The optional collision-avoidance supervisor (REFERENCE §3): conflicts between predicted positions.
#include "uvswarm/agent/collision_supervisor.hpp"

#include <gtest/gtest.h>

namespace uvswarm::agent {
namespace {

// A message of `sender` sent at t_s, flying from p0 at velocity v (point k at t_s + (k + 1) 0.2 s).
PredictionMessage flying(int sender, double t_s, const Vec3& p0, const Vec3& v) {
  PredictionMessage m;
  m.sender = sender;
  m.t_s = t_s;
  for (int k = 0; k < PredictionMessage::kPoints; ++k)
    m.p_W[static_cast<std::size_t>(k)] = p0 + v * ((k + 1) * PredictionMessage::kStep_s);
  return m;
}

TEST(CollisionSupervisor, HeadOnAtOneAltitudeIsAConflictForTheLowerPriorityOnly) {
  const SupervisorParams p;
  const PredictionMessage a = flying(0, 10.0, {0, 0, 5}, {1, 0, 0});
  const PredictionMessage b = flying(1, 10.0, {20, 0, 5.5}, {-1, 0, 0});
  // 20 m apart closing at 2 m/s: within 5 m after 7.5 s, point 37 (7.6 s).
  const Conflict c = find_conflict(b, a, p);
  ASSERT_TRUE(c.found);
  EXPECT_NEAR(c.t_s, 10.0 + 7.6, 1e-9);
  EXPECT_NEAR(c.other_z_m, 5.0, 1e-12);
  EXPECT_FALSE(find_conflict(a, b, p).found);  // 0 has priority over 1.
  EXPECT_FALSE(find_conflict(b, b, p).found);  // Not with itself.
}

TEST(CollisionSupervisor, VerticalSeparationOrDistanceAvoidsTheConflict) {
  const SupervisorParams p;
  const PredictionMessage a = flying(0, 0.0, {0, 0, 5}, {0, 0, 0});
  EXPECT_FALSE(find_conflict(flying(1, 0.0, {1, 0, 8.0}, {0, 0, 0}), a, p).found);   // 3 m above: >= 2.9.
  EXPECT_TRUE(find_conflict(flying(1, 0.0, {1, 0, 7.8}, {0, 0, 0}), a, p).found);    // 2.8 m: not.
  EXPECT_FALSE(find_conflict(flying(1, 0.0, {5.1, 0, 5}, {0, 0, 0}), a, p).found);  // 5.1 m beside.
}

TEST(CollisionSupervisor, PointsAreMatchedByTheirPredictedTimes) {
  // The other's message is 1 s old: its point k is our point k - 5. It stood at x = 10 until t = 0.6
  // and at x = 0 from then on (where we stand): only points predicted for t >= 0.8 conflict.
  const SupervisorParams p;
  PredictionMessage other = flying(0, -1.0, {0, 0, 5}, {0, 0, 0});
  for (int k = 0; k < 8; ++k) other.p_W[static_cast<std::size_t>(k)] = {10, 0, 5};  // t = -0.8 .. 0.6
  const PredictionMessage own = flying(1, 0.0, {0, 0, 5}, {0, 0, 0});
  const Conflict c = find_conflict(own, other, p);
  ASSERT_TRUE(c.found);
  EXPECT_NEAR(c.t_s, 0.8, 1e-9);
  // A message too old to overlap our horizon at all gives nothing.
  EXPECT_FALSE(find_conflict(own, flying(0, -9.0, {0, 0, 5}, {0, 0, 0}), p).found);
}

}  // namespace
}  // namespace uvswarm::agent
