// Unit tests of src/uvswarm/agent/neighbor_tracker: per-neighbor alpha-beta tracks in the
// observer's odometry frame W.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "uvswarm/agent/neighbor_tracker.hpp"

namespace {

using uvswarm::agent::NeighborDetection;
using uvswarm::agent::NeighborTracker;
using uvswarm::agent::OwnState;
using uvswarm::agent::Track;
using uvswarm::agent::TrackerParams;
using uvswarm::agent::Vec3;
using uvswarm::geometry::rotate_yaw;
using uvswarm::geometry::unrotate_yaw;

void expect_near(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), tol) << "actual " << actual.transpose();
}

// The detection an observer in state `own` makes of a neighbor at `p_nb_W` (ideal, no noise).
NeighborDetection detect(int id, const Vec3& p_nb_W, const OwnState& own, double t_s) {
  return {id, unrotate_yaw(own.yaw_rad, p_nb_W - own.p_W), t_s};
}

const Track* find(const NeighborTracker& tr, int id) {
  for (const Track& t : tr.tracks())
    if (t.id == id) return &t;
  return nullptr;
}

TEST(NeighborTracker, FirstSightingHasZeroVelocity) {
  NeighborTracker tr(TrackerParams{});
  const OwnState own{{1, 2, 0}, {0, 0, 0}, 0.0};
  tr.update({7, {3, 0, 0}, 0.5}, own);
  ASSERT_EQ(tr.tracks().size(), 1u);
  const Track& t = tr.tracks()[0];
  EXPECT_EQ(t.id, 7);
  expect_near(t.p_W, {4, 2, 0}, 1e-12);  // own + p_H = (1,2,0) + (3,0,0).
  EXPECT_EQ(t.v_W, Vec3::Zero());
  EXPECT_EQ(t.t_s, 0.5);
  EXPECT_EQ(t.hits, 1);
}

TEST(NeighborTracker, UnitGainsReproduceTheFiniteDifference) {
  // alpha = beta = 1: p = z_k and v = (z_k - z_{k-1}) / (t_k - t_{k-1}) after every update, for
  // any trajectory (here an accelerating, non-uniformly sampled one).
  TrackerParams params;
  params.alpha = 1.0;
  params.beta = 1.0;
  params.max_speed_mps = 100.0;  // Keep the clamp out of the way.
  NeighborTracker tr(params);
  const OwnState own{};  // Observer at rest at the origin, yaw 0: z_W = p_H.
  const std::vector<double> ts{0.0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.9};
  std::vector<Vec3> zs;
  for (double t : ts) zs.push_back({3.0 + 2.0 * t * t, std::sin(3.0 * t), 1.0 - 0.5 * t});
  for (std::size_t k = 0; k < ts.size(); ++k) {
    tr.update({1, zs[k], ts[k]}, own);
    const Track* t = find(tr, 1);
    ASSERT_NE(t, nullptr);
    // 1e-12: O(10) m positions rounded at ~1e-15, divided by dt >= 0.05 s.
    expect_near(t->p_W, zs[k], 1e-12);
    if (k > 0) expect_near(t->v_W, (zs[k] - zs[k - 1]) / (ts[k] - ts[k - 1]), 1e-12);
  }
}

TEST(NeighborTracker, ConstantVelocityNeighborTrackedWithDefaultGains) {
  // Default gains (alpha 0.5, beta 0.1). The first sample is off by (0.3, -0.2, 0.1) m, so the
  // initial finite difference is wrong by 10x that (3 m/s, below the 10 m/s clamp); the filter
  // must pull the estimate onto the true velocity.
  NeighborTracker tr(TrackerParams{});
  const Vec3 p0{5, -2, 1}, v{1.5, -0.5, 0.2};
  const OwnState own{};
  const double dt = 0.1;
  for (int k = 0; k <= 300; ++k) {
    const double t = k * dt;
    Vec3 z = p0 + v * t;
    if (k == 0) z += Vec3(0.3, -0.2, 0.1);
    tr.update({2, z, t}, own);
  }
  const Track* t = find(tr, 2);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->hits, 301);
  // The alpha-beta error dynamics for (0.5, 0.1) have spectral radius sqrt(1 - alpha) ~ 0.84 per step
  // (|eigenvalue|^2 = 1 - alpha = 0.5, eigenvalues complex): after 300 steps the initial error of
  // 3 m/s is far below 1e-9 m/s; only rounding remains.
  expect_near(t->v_W, v, 1e-9);
  expect_near(t->p_W, p0 + v * 30.0, 1e-9);
}

TEST(NeighborTracker, ObserverMotionIsCompensated) {
  // The observer moves at (1, 0.5, 0) m/s and turns at 0.3 rad/s; the neighbor stands still at
  // (5, 3, 1). The tracked velocity must be ~0 and the position the true one, although the
  // relative position in the observer's frame changes quickly.
  NeighborTracker tr(TrackerParams{});
  const Vec3 p_nb{5, 3, 1};
  const double dt = 0.1;
  Vec3 last_p_H = Vec3::Zero();
  double max_rel_speed = 0.0;
  for (int k = 0; k <= 20; ++k) {
    const double t = k * dt;
    const OwnState own{{1.0 * t, 0.5 * t, 0}, {1, 0.5, 0}, 0.3 * t};
    const NeighborDetection det = detect(3, p_nb, own, t);
    if (k > 0) max_rel_speed = std::max(max_rel_speed, ((det.p_H - last_p_H) / dt).norm());
    last_p_H = det.p_H;
    tr.update(det, own);
  }
  // Without compensation the finite difference in H would be more than 1 m/s.
  EXPECT_GT(max_rel_speed, 1.0);
  const Track* t = find(tr, 3);
  ASSERT_NE(t, nullptr);
  // 1e-12: each z_W = p_o + RotZ(yaw) p_H reproduces p_nb to ~1e-15; over dt = 0.1 s, ~1e-14.
  expect_near(t->v_W, Vec3::Zero(), 1e-12);
  expect_near(t->p_W, p_nb, 1e-12);
}

TEST(NeighborTracker, MovingObserverAndNeighborGivesNeighborsOwnVelocity) {
  // Both move, the observer turning: the track holds the neighbor's velocity in W, not the relative one.
  TrackerParams params;
  params.alpha = 1.0;
  params.beta = 1.0;
  NeighborTracker tr(params);
  const Vec3 v_nb{-1, 2, 0};
  for (int k = 0; k <= 5; ++k) {
    const double t = k * 0.1;
    const OwnState own{{2.0 * t, -t, 0.5}, {2, -1, 0}, -0.7 * t};
    tr.update(detect(4, Vec3(3, 3, 0) + v_nb * t, own, t), own);
  }
  expect_near(tr.tracks().at(0).v_W, v_nb, 1e-12);
}

TEST(NeighborTracker, PruneDropsOldTracks) {
  TrackerParams params;
  params.timeout_s = 1.0;
  NeighborTracker tr(params);
  const OwnState own{};
  tr.update({1, {1, 0, 0}, 0.0}, own);
  tr.update({2, {0, 1, 0}, 0.8}, own);
  tr.prune(1.0);  // Ages 1.0 and 0.2: not more than the timeout, both kept.
  EXPECT_EQ(tr.tracks().size(), 2u);
  tr.prune(1.5);  // Ages 1.5 and 0.7: track 1 goes.
  ASSERT_EQ(tr.tracks().size(), 1u);
  EXPECT_EQ(tr.tracks()[0].id, 2);
  tr.prune(2.0);  // Age 1.2: track 2 goes.
  EXPECT_TRUE(tr.tracks().empty());
  // A track that is refreshed survives.
  tr.update({5, {1, 1, 0}, 3.0}, own);
  tr.update({5, {1, 1, 0}, 3.9}, own);
  tr.prune(4.5);
  EXPECT_EQ(tr.tracks().size(), 1u);
}

TEST(NeighborTracker, OutOfOrderAndDuplicateSamplesIgnored) {
  NeighborTracker tr(TrackerParams{});
  const OwnState own{};
  tr.update({1, {1, 0, 0}, 0.2}, own);
  tr.update({1, {9, 9, 9}, 0.1}, own);  // Older than the track: ignored.
  tr.update({1, {9, 9, 9}, 0.2}, own);  // Same time: ignored (dt = 0).
  const Track& t = tr.tracks().at(0);
  EXPECT_EQ(t.hits, 1);
  expect_near(t.p_W, {1, 0, 0}, 0.0);
  EXPECT_EQ(t.v_W, Vec3::Zero());
}

TEST(NeighborTracker, VelocityIsClampedToMaxSpeed) {
  TrackerParams params;
  params.alpha = 1.0;
  params.beta = 1.0;
  params.max_speed_mps = 5.0;
  NeighborTracker tr(params);
  const OwnState own{};
  tr.update({1, {0, 0, 0}, 0.0}, own);
  tr.update({1, {0.6, 0.8, 0}, 0.1}, own);  // 1 m in 0.1 s = 10 m/s along (0.6, 0.8, 0) -> 5 m/s.
  expect_near(tr.tracks().at(0).v_W, {3, 4, 0}, 1e-12);
}

TEST(NeighborTracker, TracksAreKeptPerId) {
  NeighborTracker tr(TrackerParams{});
  const OwnState own{};
  tr.update({1, {1, 0, 0}, 0.0}, own);
  tr.update({2, {0, 5, 0}, 0.0}, own);
  tr.update({1, {1.1, 0, 0}, 0.1}, own);  // First update of track 1: whole finite difference, 1 m/s.
  ASSERT_EQ(tr.tracks().size(), 2u);
  expect_near(find(tr, 1)->v_W, {1, 0, 0}, 1e-12);
  EXPECT_EQ(find(tr, 2)->v_W, Vec3::Zero());
  EXPECT_EQ(find(tr, 2)->hits, 1);
}

}  // namespace
