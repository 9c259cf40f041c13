// The per-neighbor Kalman filter: velocity from positions, confirmation, timeout, gating.
#include <gtest/gtest.h>

#include <cmath>

#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::uvdar {
namespace {

TEST(NeighborFilter, EstimatesTheVelocityOfAConstantVelocityNeighbor) {
  NeighborFilter f;
  world::Rng rng(1, 0, 0);
  const Vec3 v(1.0, -0.5, 0.2);
  const Mat3 R = Mat3::Identity() * 0.04;  // 0.2 m noise
  for (int k = 0; k < 100; ++k) {
    const double t = 0.1 * k;
    const Vec3 z = Vec3(3, 2, 5) + v * t + 0.2 * Vec3(rng.normal(), rng.normal(), rng.normal());
    f.update(7, z, R, t);
  }
  ASSERT_EQ(f.tracks().size(), 1u);
  const NeighborTrack& tr = f.tracks()[0];
  EXPECT_EQ(tr.id, 7);
  EXPECT_TRUE(f.is_confirmed(tr));
  // Within three of the filter's own standard deviations, and that is tight enough for eq. (2).
  const double sigma_v = std::sqrt(tr.P.bottomRightCorner<3, 3>().trace());
  EXPECT_LT((tr.v_W - v).norm(), 3.0 * sigma_v);
  EXPECT_LT(sigma_v, 1.0);
  EXPECT_LT((tr.p_W - (Vec3(3, 2, 5) + v * 9.9)).norm(), 0.2);
}

TEST(NeighborFilter, ConfirmsAfterThreeFixesAndDropsAfterTheTimeout) {
  NeighborFilter f;
  f.update(1, Vec3(1, 0, 0), Mat3::Identity() * 0.01, 0.0);
  f.update(1, Vec3(1, 0, 0), Mat3::Identity() * 0.01, 0.1);
  EXPECT_FALSE(f.is_confirmed(f.tracks()[0]));
  f.update(1, Vec3(1, 0, 0), Mat3::Identity() * 0.01, 0.2);
  EXPECT_TRUE(f.is_confirmed(f.tracks()[0]));
  const double timeout = f.params().timeout_s;
  f.prune(0.2 + timeout - 0.05);
  EXPECT_EQ(f.tracks().size(), 1u);
  f.prune(0.2 + timeout + 0.05);
  EXPECT_TRUE(f.tracks().empty());
}

TEST(NeighborFilter, AFixFarOutsideTheGateIsRejectedThenRestartsTheTrack) {
  NeighborFilter f;
  for (int k = 0; k < 5; ++k) f.update(2, Vec3(5, 0, 0), Mat3::Identity() * 0.01, 0.1 * k);
  f.update(2, Vec3(15, 0, 0), Mat3::Identity() * 0.01, 0.5);  // Rejected.
  EXPECT_NEAR(f.tracks()[0].p_W.x(), 5.0, 0.1);
  f.update(2, Vec3(15, 0, 0), Mat3::Identity() * 0.01, 0.6);
  f.update(2, Vec3(15, 0, 0), Mat3::Identity() * 0.01, 0.7);  // Third in a row: restart there.
  EXPECT_NEAR(f.tracks()[0].p_W.x(), 15.0, 1e-9);
  // Still confirmed: the neighbor does not vanish from the model while the new track builds up.
  EXPECT_EQ(f.tracks()[0].hits, 5);
  EXPECT_TRUE(f.is_confirmed(f.tracks()[0]));
  // A track not yet confirmed restarts unconfirmed.
  NeighborFilter g;
  g.update(3, Vec3(5, 0, 0), Mat3::Identity() * 0.01, 0.0);
  for (int k = 1; k <= 3; ++k) g.update(3, Vec3(15, 0, 0), Mat3::Identity() * 0.01, 0.1 * k);
  EXPECT_NEAR(g.tracks()[0].p_W.x(), 15.0, 1e-9);
  EXPECT_FALSE(g.is_confirmed(g.tracks()[0]));
}

TEST(NeighborFilter, ARejectedDecisiveFixRestartsTheTrackAtOnceWhenEnabled) {
  for (bool enabled : {false, true}) {
    FilterParams params;
    params.decisive_reset = enabled;
    NeighborFilter f(params);
    for (int k = 0; k < 5; ++k) f.update(2, Vec3(5, 0, 0), Mat3::Identity() * 0.01, 0.1 * k);
    f.update(2, Vec3(8, 0, 0), Mat3::Identity() * 0.01, 0.5, /*decisive=*/true);
    ASSERT_EQ(f.tracks().size(), 1u);
    if (enabled) {
      EXPECT_NEAR(f.tracks()[0].p_W.x(), 8.0, 1e-9);
      EXPECT_TRUE(f.is_confirmed(f.tracks()[0])) << "the neighbor stays a neighbor";
    } else {
      EXPECT_NEAR(f.tracks()[0].p_W.x(), 5.0, 0.1) << "rejected like any other fix";
    }
    // A fix that is not decisive is only rejected, either way.
    NeighborFilter g(params);
    for (int k = 0; k < 5; ++k) g.update(2, Vec3(5, 0, 0), Mat3::Identity() * 0.01, 0.1 * k);
    g.update(2, Vec3(8, 0, 0), Mat3::Identity() * 0.01, 0.5, /*decisive=*/false);
    EXPECT_NEAR(g.tracks()[0].p_W.x(), 5.0, 0.1);
  }
}

TEST(NeighborFilter, BearingOnlyFixesMoveATrackAcrossTheirRayNotAlongIt) {
  // A neighbor 3 m away along x, then one marker only for 2 s: the bearing fixes carry the ranging's
  // prior range (8 m, std 5 m) every time. Taken as range measurements they would drag the track out
  // toward 8 m; bearing-only, the track keeps its range and follows the bearing.
  for (bool bearing : {false, true}) {
    NeighborFilter f;
    for (int k = 0; k < 10; ++k) f.update(4, Vec3(3, 0, 0), Mat3::Identity() * 0.01, 0.1 * k);
    const Vec3 ray = Vec3(1, 0.1, 0).normalized();  // The neighbor moved 0.3 m sideways, seen on this ray.
    Mat3 R = 25.0 * ray * ray.transpose() + 0.3 * 0.3 * (Mat3::Identity() - ray * ray.transpose());
    for (int k = 10; k < 30; ++k) f.update(4, 8.0 * ray, R, 0.1 * k, false, bearing ? ray : Vec3::Zero());
    const NeighborTrack& t = f.tracks()[0];
    const double range = t.p_W.norm();
    const double off_ray = (t.p_W - t.p_W.dot(ray) * ray).norm();
    if (bearing) {
      EXPECT_NEAR(range, 3.0, 0.2) << "the track keeps its range";
      EXPECT_LT(off_ray, 0.1) << "and follows the bearing";
    } else {
      EXPECT_GT(range, 4.0) << "the prior range, repeated, drags the track out";
    }
  }
}

TEST(NeighborFilter, RejectedBearingOnlyFixesNeverRestartATrack) {
  // A confirmed track 3 m away; then one-marker fixes on a ray 30 deg off it, their range the prior
  // (8 m): outside the gate until the track, unfed, has grown uncertain enough across the ray.
  // Restarted after three rejections, the neighbor would jump 8 m out on that ray.
  NeighborFilter f;
  for (int k = 0; k < 10; ++k) f.update(4, Vec3(3, 0, 0), Mat3::Identity() * 0.01, 0.1 * k);
  const Vec3 ray(std::cos(0.5236), std::sin(0.5236), 0.0);
  const Mat3 R = 25.0 * ray * ray.transpose() + 0.01 * (Mat3::Identity() - ray * ray.transpose());
  for (int k = 10; k < 13; ++k) {
    f.update(4, 8.0 * ray, R, 0.1 * k, false, ray);
    ASSERT_EQ(f.tracks().size(), 1u);
    EXPECT_NEAR(f.tracks()[0].p_W.x(), 3.0, 1e-12) << "rejected, not restarted";
    EXPECT_EQ(f.tracks()[0].rejections, 0) << "nor counted toward a restart";
  }
  for (int k = 13; k < 30; ++k) {
    f.update(4, 8.0 * ray, R, 0.1 * k, false, ray);
    EXPECT_LT(f.tracks()[0].p_W.norm(), 3.1) << "never out at the prior range, k " << k;
  }
  const Vec3 p = f.tracks()[0].p_W;
  EXPECT_LT((p - p.dot(ray) * ray).norm(), 0.1) << "once admitted, the bearings pull the track onto their ray";
  // The same fixes with their range (not bearing-only) restart it after three.
  NeighborFilter g;
  for (int k = 0; k < 10; ++k) g.update(4, Vec3(3, 0, 0), Mat3::Identity() * 0.01, 0.1 * k);
  for (int k = 10; k < 13; ++k) g.update(4, 8.0 * ray, Mat3::Identity() * 0.01, 0.1 * k);
  EXPECT_NEAR(g.tracks()[0].p_W.x(), 8.0 * ray.x(), 1e-9);
}

TEST(NeighborFilter, NonFiniteFixesAreIgnored) {
  NeighborFilter f;
  f.update(3, Vec3(std::nan(""), 0, 0), Mat3::Identity(), 0.0);
  EXPECT_TRUE(f.tracks().empty());
}

}  // namespace
}  // namespace uvswarm::uvdar
