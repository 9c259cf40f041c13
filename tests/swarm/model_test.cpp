// Unit tests of src/uvswarm/swarm: the swarming model (model.hpp) and its parameters (params.hpp).
// Paper eqs. (2)-(13); REFERENCE §1.
//
// Expected values are computed by hand in the comments. Most examples use R = 16 m so that
// 1/sqrt(R) = 0.25 exactly, and distances 1, 4 and 0.25 m whose 1/sqrt are 1, 0.5 and 2:
//   kappa(|x| = 4, 16) = 0.5 - 0.25 = 0.25
//   kappa(|x| = 1, 16) = 1 - 0.25 = 0.75
//   kappa(|x| = 0.25, 16) = 2 - 0.25 = 1.75
// Tolerance: 1e-12 for closed-form arithmetic on O(10) values (a few roundings of ~1e-16 each).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "uvswarm/swarm/model.hpp"
#include "uvswarm/swarm/params.hpp"

namespace {

using namespace uvswarm::swarm;  // NOLINT: the module under test.

constexpr double kTol = 1e-12;  // Closed-form arithmetic.

void expect_near(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), tol) << "actual " << actual.transpose();
}

// Unit weights, lambda = 10 Hz, v_m = 2 m/s, R_n = R_o = 16 m (1/sqrt(16) = 0.25).
ModelParams hand_params() {
  ModelParams p;
  p.neighbor_radius_m = 16.0;
  p.obstacle_radius_m = 16.0;
  p.rate_hz = 10.0;
  p.max_speed_mps = 2.0;
  p.cohesion_weight = p.alignment_weight = p.separation_weight = 1.0;
  p.obstacle_weight = p.obstacle_velocity_weight = p.goal_weight = 1.0;
  p.obstacle_circulation_weight = 0.0;  // As printed: no circulation term.
  p.repulsion_profile = RepulsionProfile::kPrinted;
  p.separation_aggregation = SeparationAggregation::kMean;
  p.obstacle_aggregation = ObstacleAggregation::kMean;
  p.goal.speed_mps = 2.0;
  p.goal.slow_radius_m = 0.0;
  return p;
}

// The neighbors of the hand examples.
const Neighbor kA{{4, 0, 0}, {1, 2, 0}};        // |x| = 4, kappa = 0.25
const Neighbor kB{{0, 1, 0}, {0, 0, -1}};       // |x| = 1, kappa = 0.75
const Neighbor kC{{0, 0, -0.25}, {2, 0, 0}};    // |x| = 0.25, kappa = 1.75

// =============================================================================================
// kappa

TEST(Kappa, ZeroAtAndBeyondTheRadius) {
  // |x| = 4 = r: 1/2 - 1/2 = 0.
  EXPECT_EQ(kappa({4, 0, 0}, 4.0), 0.0);
  // |x| = 9 > r = 4: 1/3 - 1/2 < 0, clamped to 0.
  EXPECT_EQ(kappa({0, 9, 0}, 4.0), 0.0);
  EXPECT_EQ(kappa({0, 0, 100}, 4.0), 0.0);
}

TEST(Kappa, BelowTheRadius) {
  // |x| = 1, r = 4: 1/1 - 1/2 = 0.5.
  EXPECT_NEAR(kappa({1, 0, 0}, 4.0), 0.5, kTol);
  // Depends on |x| only: (0, 0.6, 0.8) also has |x| = 1.
  EXPECT_NEAR(kappa({0, 0.6, 0.8}, 4.0), 0.5, kTol);
  // |x| = 0.25, r = 16: 2 - 0.25 = 1.75.
  EXPECT_NEAR(kappa({0, 0, -0.25}, 16.0), 1.75, kTol);
  // |x| = 2, r = 8: 1/sqrt 2 - 1/sqrt 8 = 1/sqrt 2 - 1/(2 sqrt 2) = 1/(2 sqrt 2).
  EXPECT_NEAR(kappa({2, 0, 0}, 8.0), 1.0 / (2.0 * std::sqrt(2.0)), kTol);
}

TEST(Kappa, InfiniteAtZero) {
  const double k = kappa(Vec3::Zero(), 4.0);
  EXPECT_TRUE(std::isinf(k));
  EXPECT_GT(k, 0.0);
}

// =============================================================================================
// repulsion (kappa(x, r) x, with the near-contact profile)

TEST(Repulsion, PrintedProfileIsKappaTimesX) {
  // |x| = 1, r = 16: 0.75 (0,1,0); |x| = 0.25: 1.75 (0,0,-0.25) = (0,0,-0.4375).
  expect_near(repulsion({0, 1, 0}, 16.0, RepulsionProfile::kPrinted), {0, 0.75, 0}, kTol);
  expect_near(repulsion({0, 0, -0.25}, 16.0, RepulsionProfile::kPrinted), {0, 0, -0.4375}, kTol);
  // Magnitude sqrt(d) - d/sqrt(r) falls to 0 at contact: d = 0.01 -> 0.1 - 0.0025 = 0.0975.
  EXPECT_NEAR(repulsion({0.01, 0, 0}, 16.0, RepulsionProfile::kPrinted).norm(), 0.0975, kTol);
}

TEST(Repulsion, ZeroBeyondRadiusAndAtZero) {
  for (RepulsionProfile prof : {RepulsionProfile::kPrinted, RepulsionProfile::kHoldPeak, RepulsionProfile::kUnit}) {
    EXPECT_EQ(repulsion({16, 0, 0}, 16.0, prof), Vec3::Zero()) << to_string(prof);
    EXPECT_EQ(repulsion({0, 20, 0}, 16.0, prof), Vec3::Zero()) << to_string(prof);
    EXPECT_EQ(repulsion(Vec3::Zero(), 16.0, prof), Vec3::Zero()) << to_string(prof);
  }
}

TEST(Repulsion, HoldPeakKeepsThePeakInsideAQuarterRadius) {
  // Peak of sqrt(d) - d/sqrt(r) at d = r/4 = 4 (r = 16): 2 - 1 = 1. Below r/4 it stays 1, along x.
  const RepulsionProfile hold = RepulsionProfile::kHoldPeak;
  expect_near(repulsion({4, 0, 0}, 16.0, hold), {1, 0, 0}, kTol);
  expect_near(repulsion({0, 1, 0}, 16.0, hold), {0, 1, 0}, kTol);
  expect_near(repulsion({0, 0, -0.01}, 16.0, hold), {0, 0, -1}, kTol);
  // Beyond r/4 it is the printed curve: |x| = 9 -> 3 - 9/4 = 0.75.
  expect_near(repulsion({0, 9, 0}, 16.0, hold), {0, 0.75, 0}, kTol);
  expect_near(repulsion({0, 9, 0}, 16.0, RepulsionProfile::kPrinted), {0, 0.75, 0}, kTol);
}

TEST(Repulsion, UnitProfileIsKappaAlongTheDirection) {
  // kappa times the unit vector: |x| = 4 -> 0.25 along x; |x| = 0.25 -> 1.75; |x| = 1 -> 0.75,
  // the same as the printed form at 1 m.
  const RepulsionProfile unit = RepulsionProfile::kUnit;
  expect_near(repulsion({0, 4, 0}, 16.0, unit), {0, 0.25, 0}, kTol);
  expect_near(repulsion({0, 0, -0.25}, 16.0, unit), {0, 0, -1.75}, kTol);
  expect_near(repulsion({1, 0, 0}, 16.0, unit), repulsion({1, 0, 0}, 16.0, RepulsionProfile::kPrinted), kTol);
}

// =============================================================================================
// neighbor_velocity (eq. (2))

TEST(NeighborVelocity, BothReadingsOnAHandExample) {
  // Finite difference ((2,1,0) - (1,1,0)) / 0.5 = (2,0,0); v_i[k-1] = (0.5,-1,0).
  const Vec3 now{2, 1, 0}, prev{1, 1, 0}, v_own{0.5, -1, 0};
  // kNeighbor: fd + v_i = (2.5, -1, 0).
  expect_near(neighbor_velocity(now, prev, 0.5, v_own, NeighborVelocity::kNeighbor), {2.5, -1, 0}, kTol);
  // kPrinted: fd - v_i = (1.5, 1, 0).
  expect_near(neighbor_velocity(now, prev, 0.5, v_own, NeighborVelocity::kPrinted), {1.5, 1, 0}, kTol);
}

TEST(NeighborVelocity, NeighborReadingRecoversTheNeighborsVelocity) {
  // i moves at v_i = (1,0,0), j at v_j = (3,0.5,0), for dt = 0.1 s (frame translating with i):
  // x_ij changes by (v_j - v_i) dt = (0.2, 0.05, 0).
  const Vec3 v_i{1, 0, 0}, v_j{3, 0.5, 0};
  const Vec3 prev{2, -1, 0};
  const Vec3 now = prev + (v_j - v_i) * 0.1;
  // kNeighbor: (v_j - v_i) + v_i = v_j. kPrinted: (v_j - v_i) - v_i = v_j - 2 v_i = (1, 0.5, 0).
  // 1e-12: the difference of O(1) positions divided by 0.1 s loses ~1e-15.
  expect_near(neighbor_velocity(now, prev, 0.1, v_i, NeighborVelocity::kNeighbor), v_j, kTol);
  expect_near(neighbor_velocity(now, prev, 0.1, v_i, NeighborVelocity::kPrinted), {1, 0.5, 0}, kTol);
}

// =============================================================================================
// boids_force (eq. (3))

TEST(BoidsForce, EmptyIsZero) {
  const ModelParams p = hand_params();
  EXPECT_EQ(boids_force({}, p), Vec3::Zero());
}

TEST(BoidsForce, OneNeighbor) {
  const ModelParams p = hand_params();
  const std::vector<Neighbor> n{kA};
  // x + v/lambda - kappa x = (4,0,0) + (0.1,0.2,0) - 0.25 (4,0,0) = (3.1, 0.2, 0).
  expect_near(boids_force(n, p), {3.1, 0.2, 0}, kTol);
  // With a single neighbor kSum and kMean coincide.
  ModelParams s = p;
  s.separation_aggregation = SeparationAggregation::kSum;
  expect_near(boids_force(n, s), {3.1, 0.2, 0}, kTol);
}

TEST(BoidsForce, OneNeighborWithWeights) {
  ModelParams p = hand_params();
  p.cohesion_weight = 2.0;
  p.alignment_weight = 3.0;
  p.separation_weight = 4.0;
  const std::vector<Neighbor> n{kA};
  // 2 (4,0,0) + 3 (0.1,0.2,0) - 4 * 0.25 (4,0,0) = (8 + 0.3 - 4, 0.6, 0) = (4.3, 0.6, 0).
  expect_near(boids_force(n, p), {4.3, 0.6, 0}, kTol);
}

TEST(BoidsForce, EachTermAlone) {
  const std::vector<Neighbor> n{kA};
  ModelParams p = hand_params();
  p.cohesion_weight = 1.0;
  p.alignment_weight = 0.0;
  p.separation_weight = 0.0;
  expect_near(boids_force(n, p), {4, 0, 0}, kTol);         // Cohesion: x.
  p.cohesion_weight = 0.0;
  p.alignment_weight = 1.0;
  p.separation_weight = 0.0;
  expect_near(boids_force(n, p), {0.1, 0.2, 0}, kTol);     // Alignment: v / lambda.
  p.cohesion_weight = 0.0;
  p.alignment_weight = 0.0;
  p.separation_weight = 1.0;
  expect_near(boids_force(n, p), {-1, 0, 0}, kTol);        // Separation: -kappa x = -0.25 (4,0,0).
}

TEST(BoidsForce, TwoNeighborsMeanAndSum) {
  ModelParams p = hand_params();
  const std::vector<Neighbor> n{kA, kB};
  // Per neighbor, x + v/lambda - kappa x:
  //   A: (3.1, 0.2, 0)
  //   B: (0,1,0) + (0,0,-0.1) - 0.75 (0,1,0) = (0, 0.25, -0.1)
  // kMean: (A + B)/2 = (3.1, 0.45, -0.1)/2 = (1.55, 0.225, -0.05).
  expect_near(boids_force(n, p), {1.55, 0.225, -0.05}, kTol);
  // kSum: mean of the cohesion + alignment parts, ((4.1,0.2,0) + (0,1,-0.1))/2 = (2.05, 0.6, -0.05),
  // plus the summed separation -(1,0,0) - (0,0.75,0) = (-1, -0.75, 0): (1.05, -0.15, -0.05).
  p.separation_aggregation = SeparationAggregation::kSum;
  expect_near(boids_force(n, p), {1.05, -0.15, -0.05}, kTol);
}

TEST(BoidsForce, ThreeNeighborsWithWeightsMeanAndSum) {
  ModelParams p = hand_params();
  p.cohesion_weight = 0.5;
  p.alignment_weight = 2.0;
  p.separation_weight = 3.0;
  const std::vector<Neighbor> n{kA, kB, kC};
  // w_c x + w_a v/lambda:
  //   A: 0.5 (4,0,0) + 2 (0.1,0.2,0)     = (2.2, 0.4, 0)
  //   B: 0.5 (0,1,0) + 2 (0,0,-0.1)      = (0, 0.5, -0.2)
  //   C: 0.5 (0,0,-0.25) + 2 (0.2,0,0)   = (0.4, 0, -0.125)
  //   sum = (2.6, 0.9, -0.325)
  // Separation -w_s sum kappa x = -3 [0.25 (4,0,0) + 0.75 (0,1,0) + 1.75 (0,0,-0.25)]
  //   = -3 (1, 0.75, -0.4375) = (-3, -2.25, 1.3125)
  // kMean: (sum + sep)/3 = (-0.4, -1.35, 0.9875)/3.
  expect_near(boids_force(n, p), Vec3(-0.4, -1.35, 0.9875) / 3.0, kTol);
  // kSum: sum/3 + sep = ((2.6 - 9), (0.9 - 6.75), (-0.325 + 3.9375))/3 = (-6.4, -5.85, 3.6125)/3.
  p.separation_aggregation = SeparationAggregation::kSum;
  expect_near(boids_force(n, p), Vec3(-6.4, -5.85, 3.6125) / 3.0, kTol);
}

TEST(BoidsForce, ANeighborThatDoesNotFlockOnlySeparates) {
  // B out of the flock (a neighbor landed, or held at the floor): its separation stays, its cohesion
  // and alignment go, and it does not enter kSum's mean.
  ModelParams p = hand_params();
  Neighbor b = kB;
  b.flock = false;
  const std::vector<Neighbor> n{kA, b};
  // kMean: (A's (3.1, 0.2, 0) + B's separation -0.75 (0,1,0)) / 2 = (1.55, -0.275, 0).
  expect_near(boids_force(n, p), {1.55, -0.275, 0}, kTol);
  // kSum: A's cohesion + alignment alone, (4.1, 0.2, 0), plus both separations (-1, -0.75, 0).
  p.separation_aggregation = SeparationAggregation::kSum;
  expect_near(boids_force(n, p), {3.1, -0.55, 0}, kTol);
  const std::vector<Neighbor> only_b{b};
  expect_near(boids_force(only_b, p), {0, -0.75, 0}, kTol);
}

TEST(BoidsForce, NeighborsBeyondTheRadiusAreIgnored) {
  const ModelParams p = hand_params();  // R_n = 16.
  // D at 20 m and E exactly at R_n = 16 m are outside; they must not enter the 1/|N| mean either:
  // the result is A's alone, (3.1, 0.2, 0), not (3.1, 0.2, 0)/3 + their cohesion.
  const Neighbor d{{20, 0, 0}, {5, 5, 5}};
  const Neighbor e{{0, -16, 0}, {1, 1, 1}};
  const std::vector<Neighbor> n{d, kA, e};
  expect_near(boids_force(n, p), {3.1, 0.2, 0}, kTol);
  const std::vector<Neighbor> only_far{d, e};
  EXPECT_EQ(boids_force(only_far, p), Vec3::Zero());
}

TEST(BoidsForce, CoincidentNeighborIsSkippedNotNaN) {
  // kappa is infinite at |x| = 0 and x has no direction: the neighbor is skipped.
  const ModelParams p = hand_params();
  const std::vector<Neighbor> n{{Vec3::Zero(), {1, 0, 0}}, kA};
  const Vec3 f = boids_force(n, p);
  EXPECT_TRUE(f.allFinite());
  expect_near(f, {3.1, 0.2, 0}, kTol);
}

// =============================================================================================
// Virtual particles (eqs. (10)-(13))

TEST(CircleParticle, HandExample) {
  // c = (4,0,0), r = 1, v_i = (1,2,0): x = (1 - 1/4) c = (3,0,0);
  // mu = (1,0,0), (I - mu mu^T) v = (0,2,0), times r/|c| = 1/4 -> (0, 0.5, 0).
  const VirtualParticle vp = circle_particle({4, 0, 0}, 1.0, {1, 2, 0});
  expect_near(vp.x_m, {3, 0, 0}, kTol);
  expect_near(vp.v_mps, {0, 0.5, 0}, kTol);
}

TEST(CircleParticle, ObliqueExample) {
  // c = (3,4,0), |c| = 5, r = 2, v_i = (1,0,0): x = 0.6 c = (1.8, 2.4, 0).
  // mu = (0.6, 0.8, 0), mu.v = 0.6, v - 0.6 mu = (0.64, -0.48, 0), times 0.4 -> (0.256, -0.192, 0).
  const VirtualParticle vp = circle_particle({3, 4, 0}, 2.0, {1, 0, 0});
  expect_near(vp.x_m, {1.8, 2.4, 0}, kTol);
  expect_near(vp.v_mps, {0.256, -0.192, 0}, kTol);
  // The particle sits on the surface (|x| = |c| - r = 3) and moves tangentially.
  EXPECT_NEAR(vp.x_m.norm(), 3.0, kTol);
  EXPECT_NEAR(vp.v_mps.dot(vp.x_m), 0.0, kTol);
}

TEST(LineParticle, HandExample) {
  // Wall along y = -4 with normal n = (0,1,0) toward i; p_hat = (3,-4,0), |p_hat| = 5.
  // x = n n^T p_hat = (0,-4,0); v = (1/5)(I - n n^T)(1,2,0) = (1,0,0)/5 = (0.2, 0, 0).
  const VirtualParticle vp = line_particle(Vec3{0, 1, 0}, Vec3{3, -4, 0}, Vec3{1, 2, 0});
  expect_near(vp.x_m, {0, -4, 0}, kTol);
  expect_near(vp.v_mps, {0.2, 0, 0}, kTol);
}

TEST(LineParticle, ObliqueNormal) {
  // n = (0.6, 0.8, 0); p_hat = -5 n + 2 t with the tangent t = (-0.8, 0.6, 0):
  // p_hat = (-3 - 1.6, -4 + 1.2, 0) = (-4.6, -2.8, 0), |p_hat| = sqrt(21.16 + 7.84) = sqrt 29.
  // x = (n.p_hat) n = -5 n = (-3, -4, 0). v_i = (1,0,0): (I - n n^T) v = (1,0,0) - 0.6 n =
  // (0.64, -0.48, 0), over sqrt 29.
  const VirtualParticle vp = line_particle(Vec3{0.6, 0.8, 0}, Vec3{-4.6, -2.8, 0}, Vec3{1, 0, 0});
  expect_near(vp.x_m, {-3, -4, 0}, kTol);
  expect_near(vp.v_mps, Vec3(0.64, -0.48, 0) / std::sqrt(29.0), kTol);
}

TEST(LineParticle, PointSetPicksTheNearestPoint) {
  // All three points are on the wall y = -4; the nearest to i is (1,-4,0), |p| = sqrt 17.
  // x is the same for every point of the line, (0,-4,0); the 1/|p_hat| factor tells which was
  // picked: v = (1,0,0)/sqrt 17 (not /5 or /sqrt 20).
  const std::vector<Vec3> pts{{3, -4, 0}, {1, -4, 0}, {-2, -4, 0}};
  const VirtualParticle vp = line_particle(Vec3{0, 1, 0}, std::span<const Vec3>(pts), Vec3{1, 2, 0});
  expect_near(vp.x_m, {0, -4, 0}, kTol);
  expect_near(vp.v_mps, Vec3(1, 0, 0) / std::sqrt(17.0), kTol);
  // Same as the single-point overload with that point.
  const VirtualParticle single = line_particle(Vec3{0, 1, 0}, Vec3{1, -4, 0}, Vec3{1, 2, 0});
  expect_near(vp.v_mps, single.v_mps, 0.0);
}

// =============================================================================================
// obstacle_force (eq. (5) without the goal)

TEST(ObstacleForce, EmptyIsZeroForEveryAggregation) {
  ModelParams p = hand_params();
  for (ObstacleAggregation a : {ObstacleAggregation::kMean, ObstacleAggregation::kSum, ObstacleAggregation::kNearest}) {
    p.obstacle_aggregation = a;
    EXPECT_EQ(obstacle_force({}, p), Vec3::Zero()) << to_string(a);
    // Only particles beyond R_o = 16 m: also zero.
    const std::vector<VirtualParticle> far{{{20, 0, 0}, {1, 0, 0}}, {{0, 16, 0}, {1, 0, 0}}};
    EXPECT_EQ(obstacle_force(far, p), Vec3::Zero()) << to_string(a);
  }
}

TEST(ObstacleForce, MeanSumAndNearestDiffer) {
  ModelParams p = hand_params();  // R_o = 16, lambda = 10.
  p.obstacle_weight = 2.0;
  p.obstacle_velocity_weight = 3.0;
  // P3 (first, so kNearest cannot just take the first) is beyond R_o and ignored.
  const VirtualParticle p1{{1, 0, 0}, {0, 2, 0}};    // kappa(1, 16) = 0.75
  const VirtualParticle p2{{0, 4, 0}, {1, 0, 0}};    // kappa(4, 16) = 0.25
  const VirtualParticle p3{{20, 0, 0}, {9, 9, 9}};   // outside R_o
  const std::vector<VirtualParticle> vps{p3, p2, p1};
  // Per particle w_v v/lambda - w_o kappa x:
  //   P1: 3 (0,0.2,0) - 2 * 0.75 (1,0,0) = (-1.5, 0.6, 0)
  //   P2: 3 (0.1,0,0) - 2 * 0.25 (0,4,0) = (0.3, -2, 0)
  p.obstacle_aggregation = ObstacleAggregation::kSum;      // P1 + P2
  expect_near(obstacle_force(vps, p), {-1.2, -1.4, 0}, kTol);
  p.obstacle_aggregation = ObstacleAggregation::kMean;     // (P1 + P2)/2; P3 not counted
  expect_near(obstacle_force(vps, p), {-0.6, -0.7, 0}, kTol);
  p.obstacle_aggregation = ObstacleAggregation::kNearest;  // P1 only (|x| = 1 < 4)
  expect_near(obstacle_force(vps, p), {-1.5, 0.6, 0}, kTol);
}

TEST(ObstacleForce, MeanDilutesANearObstacleWithFarOnes) {
  // REFERENCE §1: the 1/|O| mean dilutes a near trunk with far ones; kSum and kNearest do not.
  ModelParams p = hand_params();
  p.obstacle_velocity_weight = 0.0;
  const VirtualParticle near{{1, 0, 0}, Vec3::Zero()};   // -0.75 (1,0,0)
  const VirtualParticle far1{{0, 15, 0}, Vec3::Zero()};  // kappa(15, 16) > 0, small
  const VirtualParticle far2{{0, -15, 0}, Vec3::Zero()}; // mirror image: the two cancel in y
  const std::vector<VirtualParticle> vps{near, far1, far2};
  p.obstacle_aggregation = ObstacleAggregation::kMean;
  expect_near(obstacle_force(vps, p), {-0.25, 0, 0}, kTol);  // -0.75/3
  p.obstacle_aggregation = ObstacleAggregation::kSum;
  expect_near(obstacle_force(vps, p), {-0.75, 0, 0}, kTol);
  p.obstacle_aggregation = ObstacleAggregation::kNearest;
  expect_near(obstacle_force(vps, p), {-0.75, 0, 0}, kTol);
}

// =============================================================================================
// Circulation extension (circulation_force, circulation_side)

TEST(CirculationForce, HandExample) {
  // R_o = 16: the printed repulsion peaks at d = 4 with |.| = 2 - 1 = 1, so proximity = |repulsion|/1.
  //   A at (4,0,0): proximity 1, toward (1,0,0), ccw tangent z x (-toward) = (0,-1,0).
  //   B at (0,9,0): |repulsion| = 3 - 9/4 = 0.75 -> proximity 0.75, toward (0,1,0), tangent (1,0,0).
  // Goal force g = (0.1, 0.2, 0): pushes into A by g.toward = 0.1, into B by 0.2.
  // Weight 3, sign +1: 3 * 1 * 0.1 (0,-1,0) + 3 * 0.75 * 0.2 (1,0,0) = (0.45, -0.3, 0).
  ModelParams p = hand_params();
  p.obstacle_circulation_weight = 3.0;
  const std::vector<VirtualParticle> vps{{{4, 0, 0}, Vec3::Zero()}, {{0, 9, 0}, Vec3::Zero()}};
  expect_near(circulation_force(vps, {0.1, 0.2, 0}, 1, p), {0.45, -0.3, 0}, kTol);
  expect_near(circulation_force(vps, {0.1, 0.2, 0}, -1, p), {-0.45, 0.3, 0}, kTol);  // Clockwise.
}

TEST(CirculationForce, ZeroWhenOffOrNotBlocked) {
  ModelParams p = hand_params();
  p.obstacle_circulation_weight = 3.0;
  const std::vector<VirtualParticle> a{{{4, 0, 0}, Vec3::Zero()}};
  EXPECT_EQ(circulation_force(a, {0.2, 0, 0}, 0, p), Vec3::Zero());    // Sign 0: none.
  EXPECT_EQ(circulation_force(a, {-0.2, 0, 0}, 1, p), Vec3::Zero());   // Goal away from it.
  EXPECT_EQ(circulation_force(a, {0, 0.2, 0}, 1, p), Vec3::Zero());    // Goal beside it.
  const std::vector<VirtualParticle> far{{{20, 0, 0}, Vec3::Zero()}};
  EXPECT_EQ(circulation_force(far, {0.2, 0, 0}, 1, p), Vec3::Zero());  // Outside R_o.
  p.obstacle_circulation_weight = 0.0;
  EXPECT_EQ(circulation_force(a, {0.2, 0, 0}, 1, p), Vec3::Zero());    // Weight 0 (as printed).
}

TEST(CirculationForce, StepAddsItOnlyWithAGoal) {
  // Particle A at (4,0,0) at rest: obstacle term -0.25 (4,0,0) = (-1,0,0). Goal (10,0,0): goal force
  // (0.2,0,0); circulation 2 * 1 * 0.2 (0,-1,0) = (0,-0.4,0). f_n = (-0.8, -0.4, 0).
  ModelParams p = hand_params();
  p.obstacle_circulation_weight = 2.0;
  const std::vector<VirtualParticle> a{{{4, 0, 0}, Vec3::Zero()}};
  expect_near(step({}, a, {10, 0, 0}, true, p, 1).f_n, {-0.8, -0.4, 0}, kTol);
  expect_near(step({}, a, {10, 0, 0}, false, p, 1).f_n, {-1, 0, 0}, kTol);
}

TEST(CirculationSide, ChoosesAndHoldsASide) {
  ModelParams p = hand_params();
  const std::vector<VirtualParticle> a{{{4, 0, 0}, Vec3::Zero()}};  // ccw tangent (0,-1,0)
  const std::vector<VirtualParticle> far{{{20, 0, 0}, Vec3::Zero()}};
  // Nothing inside R_o: 0, whatever the mode.
  p.circulation_side = CirculationSide::kGoal;
  EXPECT_EQ(circulation_side(1, far, {10, 5, 0}, true, p), 0);
  EXPECT_EQ(circulation_side(0, {}, {10, 5, 0}, true, p), 0);
  // kGoal, first contact: sine of the goal against the ccw tangent.
  //   goal (10,-5,0): (0,-1,0).g/|g| = 5/sqrt 125 = 0.447 -> ccw, +1.
  //   goal (10, 5,0): -0.447 < -0.25 -> clockwise, -1.
  //   goal (10, 1,0): -0.0995, not clearly clockwise -> +1 (ties go ccw).
  EXPECT_EQ(circulation_side(0, a, {10, -5, 0}, true, p), 1);
  EXPECT_EQ(circulation_side(0, a, {10, 5, 0}, true, p), -1);
  EXPECT_EQ(circulation_side(0, a, {10, 1, 0}, true, p), 1);
  EXPECT_EQ(circulation_side(0, a, {10, 5, 0}, false, p), 1);  // No goal: ccw.
  // Held while an obstacle stays inside R_o.
  EXPECT_EQ(circulation_side(-1, a, {10, -5, 0}, true, p), -1);
  EXPECT_EQ(circulation_side(1, a, {10, 5, 0}, true, p), 1);
  // kCounterClockwise: always +1 near an obstacle.
  p.circulation_side = CirculationSide::kCounterClockwise;
  EXPECT_EQ(circulation_side(-1, a, {10, 5, 0}, true, p), 1);
  EXPECT_EQ(circulation_side(0, a, {10, 5, 0}, true, p), 1);
}

TEST(CirculationSide, WallsKeepTheSideOutOfReachAndTurnToTheGoal) {
  ModelParams p = hand_params();
  p.obstacle_radius_m = 5.0;
  p.circulation_side = CirculationSide::kGoal;
  p.circulation_release_radius_m = 8.0;
  auto wall = [](double x) { return std::vector<VirtualParticle>{{{x, 0, 0}, Vec3::Zero(), true}}; };
  auto trunk = [](double x) { return std::vector<VirtualParticle>{{{x, 0, 0}, Vec3::Zero(), false}}; };
  // A wall 6 m away (out of R_o, inside the release radius) with the goal behind it: held.
  //   goal (10,1,0): cosine to the wall's direction 0.995 > 0.5.
  EXPECT_EQ(circulation_side(-1, wall(6), {10, 1, 0}, true, p), -1);
  EXPECT_EQ(circulation_side(1, wall(6), {10, 1, 0}, true, p), 1);
  EXPECT_EQ(circulation_side(0, wall(6), {10, 1, 0}, true, p), 0);  // Nothing held: nothing chosen out of R_o.
  // The goal no longer behind the wall (cosine 0), or the wall beyond the release radius: released.
  EXPECT_EQ(circulation_side(-1, wall(6), {0, 10, 0}, true, p), 0);
  EXPECT_EQ(circulation_side(-1, wall(9), {10, 1, 0}, true, p), 0);
  EXPECT_EQ(circulation_side(-1, wall(6), {10, 1, 0}, false, p), 0);  // No goal.
  // A wall's end seen as a circle, nearer than the wall's line: the line still holds the side.
  const std::vector<VirtualParticle> wall_end{{{6, 0.2, 0}, Vec3::Zero(), true}, {{5.5, 0.1, 0}, Vec3::Zero(), false}};
  EXPECT_EQ(circulation_side(-1, wall_end, {10, 1, 0}, true, p), -1);
  EXPECT_EQ(circulation_side(-1, wall_end, {0, 10, 0}, true, p), 0);  // the goal no longer behind it
  // A trunk out of R_o releases at once, as a wall does with the release radius 0 (as printed).
  EXPECT_EQ(circulation_side(-1, trunk(6), {10, 1, 0}, true, p), 0);
  p.circulation_release_radius_m = 0.0;
  EXPECT_EQ(circulation_side(-1, wall(6), {10, 1, 0}, true, p), 0);
  // Inside R_o a wall's held side turns over when the goal lies clearly on the other side:
  //   ccw tangent (0,-1,0); goal (10,5,0): sine -0.447, below -0.4 against +1: turns to -1;
  //   goal (10,3,0): sine -3/sqrt(109) = -0.287, not clearly: held. A trunk keeps its side.
  EXPECT_EQ(circulation_side(1, wall(4), {10, 5, 0}, true, p), -1);
  EXPECT_EQ(circulation_side(-1, wall(4), {10, -5, 0}, true, p), 1);
  EXPECT_EQ(circulation_side(1, wall(4), {10, 3, 0}, true, p), 1);
  EXPECT_EQ(circulation_side(1, trunk(4), {10, 5, 0}, true, p), 1);
  // kCounterClockwise ignores both rules.
  p.circulation_side = CirculationSide::kCounterClockwise;
  p.circulation_release_radius_m = 8.0;
  EXPECT_EQ(circulation_side(1, wall(6), {10, 1, 0}, true, p), 0);
  EXPECT_EQ(circulation_side(1, wall(4), {10, 5, 0}, true, p), 1);
}

// Sliding along a wall, the cohesion that pulls back against the chosen side is dropped.
TEST(CirculationSide, CohesionAgainstTheSideAlongAWallIsDropped) {
  ModelParams p = hand_params();
  p.obstacle_radius_m = 5.0;
  p.neighbor_radius_m = 8.0;
  p.cohesion_weight = 0.5;
  const std::vector<VirtualParticle> wall{{{1.5, 0, 0}, Vec3::Zero(), true}};
  const std::vector<VirtualParticle> trunk{{{1.5, 0, 0}, Vec3::Zero(), false}};
  const std::vector<VirtualParticle> far_wall{{{6, 0, 0}, Vec3::Zero(), true}};
  // Wall ahead (+x); side +1 slides along (0,-1,0), side -1 along (0,1,0).
  // One neighbor 6 m to +y, one 4 m ahead-left (through the wall): cohesion 0.5 (2, 6, 0)/2 = (0.5, 1.5, 0).
  const std::vector<Neighbor> nbs{{{0, 6, 0}, Vec3::Zero()}, {{4, 0, 0}, Vec3::Zero()}};
  // Side +1: the +y part (1.5) pulls back: returned (0, 1.5, 0).
  expect_near(cohesion_against_circulation(nbs, wall, 1, p), {0, 1.5, 0}, kTol);
  // Side -1: the cohesion pulls the way the UAV slides: nothing.
  expect_near(cohesion_against_circulation(nbs, wall, -1, p), {0, 0, 0}, kTol);
  // No side, a trunk (not a line), a wall out of R_o, no neighbor within R_n: nothing.
  expect_near(cohesion_against_circulation(nbs, wall, 0, p), {0, 0, 0}, kTol);
  expect_near(cohesion_against_circulation(nbs, trunk, 1, p), {0, 0, 0}, kTol);
  expect_near(cohesion_against_circulation(nbs, far_wall, 1, p), {0, 0, 0}, kTol);
  const std::vector<Neighbor> beyond{{{0, 9, 0}, Vec3::Zero()}};
  expect_near(cohesion_against_circulation(beyond, wall, 1, p), {0, 0, 0}, kTol);

  // In step(): f_b loses exactly that part when the flag is set and there is a goal.
  const Vec3 goal(10, 0, 0);
  p.circulation_yields_cohesion = false;
  const StepOutput plain = step(nbs, wall, goal, true, p, 1);
  p.circulation_yields_cohesion = true;
  const StepOutput yielding = step(nbs, wall, goal, true, p, 1);
  expect_near(plain.f_b - yielding.f_b, {0, 1.5, 0}, kTol);
  expect_near(plain.f_n, yielding.f_n, kTol);
  expect_near(step(nbs, wall, goal, false, p, 1).f_b, step(nbs, wall, goal, false, p, 0).f_b, kTol);  // no goal: kept
  expect_near(step(nbs, wall, goal, false, p, 1).f_b, plain.f_b, kTol);
}

// A side held without progress turns over; progress, a new side, or the rule off keep it.
TEST(CirculationSide, AStalledSideTurnsOver) {
  ModelParams p = hand_params();
  p.circulation_stall_time_s = 15.0;
  p.circulation_stall_distance_m = 2.0;
  CirculationStall m;
  EXPECT_EQ(circulation_after_stall(1, 0.0, {0, 0, 5}, m, p), 1);  // the watch starts
  EXPECT_EQ(circulation_after_stall(1, 14.9, {0.5, 0.5, 5}, m, p), 1);  // not yet
  // 15 s on, 1.2 m away horizontally (the 3 m climb does not count): stalled, turns over.
  EXPECT_EQ(circulation_after_stall(1, 15.0, {0.7, 1.0, 8}, m, p), -1);
  EXPECT_EQ(m.sign, -1);
  EXPECT_EQ(circulation_after_stall(-1, 20.0, {0.7, 1.0, 8}, m, p), -1);  // the new side's watch runs from 15 s
  // Progress: 3 m in the next 15 s keeps the side.
  EXPECT_EQ(circulation_after_stall(-1, 30.0, {0.7, 4.0, 8}, m, p), -1);
  // A side change (here to 0 and back) restarts the watch.
  EXPECT_EQ(circulation_after_stall(0, 31.0, {0.7, 4.0, 8}, m, p), 0);
  EXPECT_EQ(circulation_after_stall(-1, 32.0, {0.7, 4.0, 8}, m, p), -1);
  EXPECT_EQ(circulation_after_stall(-1, 46.9, {0.7, 4.0, 8}, m, p), -1);
  EXPECT_EQ(circulation_after_stall(-1, 47.0, {0.7, 4.0, 8}, m, p), 1);
  // Off (as printed): never turns.
  p.circulation_stall_time_s = 0.0;
  CirculationStall off;
  EXPECT_EQ(circulation_after_stall(1, 0.0, {0, 0, 0}, off, p), 1);
  EXPECT_EQ(circulation_after_stall(1, 100.0, {0, 0, 0}, off, p), 1);
  EXPECT_EQ(ModelParams::printed().circulation_stall_time_s, 0.0);
  EXPECT_GT(ModelParams::tuned().circulation_stall_time_s, 0.0);
}

TEST(VirtualParticles, LineParticlesAreMarkedAsLines) {
  const Vec3 n(-1, 0, 0);
  EXPECT_TRUE(line_particle(n, Vec3(3, 1, 0), Vec3::Zero()).line);
  EXPECT_FALSE(circle_particle(Vec3(3, 0, 0), 0.5, Vec3::Zero()).line);
}

// =============================================================================================
// goal_velocity (v_n)

TEST(GoalVelocity, ConstantSpeedFarAway) {
  ModelParams p = hand_params();
  p.goal.speed_mps = 2.0;
  p.goal.slow_radius_m = 4.0;
  // |g| = 50 > 4: 2 (30,40,0)/50 = (1.2, 1.6, 0).
  expect_near(goal_velocity({30, 40, 0}, p), {1.2, 1.6, 0}, kTol);
  // At the slow radius exactly: full speed.
  expect_near(goal_velocity({4, 0, 0}, p), {2, 0, 0}, kTol);
}

TEST(GoalVelocity, LinearSlowDownInsideSlowRadius) {
  ModelParams p = hand_params();
  p.goal.speed_mps = 2.0;
  p.goal.slow_radius_m = 4.0;
  // |g| = 2: speed 2 * 2/4 = 1 -> (0,1,0). |g| = 1: 0.5 -> (0,0,0.5). |g| = 0.4: 0.2.
  expect_near(goal_velocity({0, 2, 0}, p), {0, 1, 0}, kTol);
  expect_near(goal_velocity({0, 0, 1}, p), {0, 0, 0.5}, kTol);
  expect_near(goal_velocity({-0.4, 0, 0}, p), {-0.2, 0, 0}, kTol);
}

TEST(GoalVelocity, ZeroAtTheGoal) {
  ModelParams p = hand_params();
  p.goal.slow_radius_m = 4.0;
  EXPECT_EQ(goal_velocity(Vec3::Zero(), p), Vec3::Zero());
  p.goal.slow_radius_m = 0.0;  // Even without slow-down: no direction, no NaN.
  EXPECT_EQ(goal_velocity(Vec3::Zero(), p), Vec3::Zero());
}

TEST(GoalVelocity, NoSlowRadiusMeansConstantSpeed) {
  ModelParams p = hand_params();
  p.goal.speed_mps = 2.0;
  p.goal.slow_radius_m = 0.0;
  expect_near(goal_velocity({0.01, 0, 0}, p), {2, 0, 0}, kTol);
}

// =============================================================================================
// swarming_velocity (gamma, eqs. (6)-(7))

TEST(SwarmingVelocity, BelowSaturationIsLambdaF) {
  const ModelParams p = hand_params();  // lambda = 10, v_m = 2.
  // |f| = 0.05: lambda |f| = 0.5 < 2 -> v = 10 f = (0.3, 0.4, 0).
  expect_near(swarming_velocity({0.03, 0.04, 0}, p), {0.3, 0.4, 0}, kTol);
  // Exactly at saturation: lambda |f| = 2 -> (2, 0, 0).
  expect_near(swarming_velocity({0.2, 0, 0}, p), {2, 0, 0}, kTol);
}

TEST(SwarmingVelocity, AboveSaturationKeepsDirection) {
  const ModelParams p = hand_params();
  // |f| = 5: lambda |f| = 50 > 2 -> |v| = 2 along (0.6, 0.8, 0) -> (1.2, 1.6, 0).
  const Vec3 v = swarming_velocity({3, 4, 0}, p);
  expect_near(v, {1.2, 1.6, 0}, kTol);
  EXPECT_NEAR(v.norm(), p.max_speed_mps, kTol);
}

TEST(SwarmingVelocity, ZeroForceGivesZero) {
  const ModelParams p = hand_params();
  EXPECT_EQ(swarming_velocity(Vec3::Zero(), p), Vec3::Zero());
  // A NaN force must not turn into a NaN command.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(swarming_velocity({nan, 0, 0}, p), Vec3::Zero());
}

// =============================================================================================
// step

TEST(Step, CombinesTheTerms) {
  const ModelParams p = hand_params();
  const std::vector<Neighbor> n{kA};
  const std::vector<VirtualParticle> o{{{1, 0, 0}, {0, 2, 0}}};
  // f_b = (3.1, 0.2, 0) (BoidsForce.OneNeighbor).
  // Obstacle: (0,0.2,0) - 0.75 (1,0,0) = (-0.75, 0.2, 0). Goal (0,0,10): v_n = (0,0,2), /10.
  // f_n = (-0.75, 0.2, 0.2); f = (2.35, 0.4, 0.2), |f| = sqrt(5.7225) -> saturated at 2.
  const StepOutput out = step(n, o, {0, 0, 10}, true, p);
  expect_near(out.f_b, {3.1, 0.2, 0}, kTol);
  expect_near(out.f_n, {-0.75, 0.2, 0.2}, kTol);
  expect_near(out.f, {2.35, 0.4, 0.2}, kTol);
  expect_near(out.f, out.f_b + out.f_n, 0.0);
  expect_near(out.v_mps, 2.0 * Vec3(2.35, 0.4, 0.2) / std::sqrt(5.7225), kTol);
  expect_near(out.r_d_m, out.v_mps / p.rate_hz, kTol);
}

TEST(Step, NoGoalDropsTheGoalTerm) {
  const ModelParams p = hand_params();
  const std::vector<Neighbor> n{kA};
  const std::vector<VirtualParticle> o{{{1, 0, 0}, {0, 2, 0}}};
  // Same as above with has_goal = false: the goal vector is ignored, f_n = obstacles only.
  const StepOutput out = step(n, o, {0, 0, 10}, false, p);
  expect_near(out.f_n, {-0.75, 0.2, 0}, kTol);
  expect_near(out.f, {2.35, 0.4, 0}, kTol);
  // Nothing at all: everything zero.
  const StepOutput none = step({}, {}, {0, 0, 10}, false, p);
  EXPECT_EQ(none.f, Vec3::Zero());
  EXPECT_EQ(none.v_mps, Vec3::Zero());
  EXPECT_EQ(none.r_d_m, Vec3::Zero());
}

TEST(Step, UnsaturatedGoalOnly) {
  ModelParams p = hand_params();
  p.goal_weight = 0.1;
  // f_n = 0.1 (0,0,2)/10 = (0,0,0.02); v = 10 f = (0,0,0.2) (< v_m); r_d = v/10 = (0,0,0.02) = f.
  const StepOutput out = step({}, {}, {0, 0, 10}, true, p);
  expect_near(out.f, {0, 0, 0.02}, kTol);
  expect_near(out.v_mps, {0, 0, 0.2}, kTol);
  expect_near(out.r_d_m, {0, 0, 0.02}, kTol);
}

// =============================================================================================
// Parameters

TEST(Params, PrintedIsTheModelAsPrinted) {
  const ModelParams p = ModelParams::printed();
  EXPECT_EQ(p.cohesion_weight, 1.0);
  EXPECT_EQ(p.alignment_weight, 1.0);
  EXPECT_EQ(p.separation_weight, 1.0);
  EXPECT_EQ(p.obstacle_weight, 1.0);
  EXPECT_EQ(p.obstacle_velocity_weight, 1.0);
  EXPECT_EQ(p.goal_weight, 1.0);
  EXPECT_EQ(p.neighbor_velocity, NeighborVelocity::kPrinted);
  EXPECT_EQ(p.obstacle_aggregation, ObstacleAggregation::kMean);
  EXPECT_EQ(p.separation_aggregation, SeparationAggregation::kMean);
  EXPECT_EQ(p.repulsion_profile, RepulsionProfile::kPrinted);
  EXPECT_EQ(p.obstacle_circulation_weight, 0.0);
  EXPECT_EQ(p.circulation_release_radius_m, 0.0);
  EXPECT_FALSE(p.circulation_yields_cohesion);
  // v_n = v_m toward the goal, never slowing.
  EXPECT_EQ(p.goal.speed_mps, p.max_speed_mps);
  EXPECT_EQ(p.goal.slow_radius_m, 0.0);
}

TEST(Params, PairEquilibriumOfThePrintedModel) {
  // REFERENCE §1: d* = 1/(1 + 1/sqrt(8))^2 ~ 0.546 m for unit weights and R_n = 8 m.
  const ModelParams p = ModelParams::printed();
  ASSERT_EQ(p.neighbor_radius_m, 8.0);
  const double expected = 1.0 / std::pow(1.0 + 1.0 / std::sqrt(8.0), 2);
  EXPECT_NEAR(pair_equilibrium_spacing_m(p), expected, kTol);
  EXPECT_NEAR(pair_equilibrium_spacing_m(p), 0.5458, 1e-4);  // The number the reference quotes, ~0.55.
}

TEST(Params, SpacingAndSeparationWeightAreInverse) {
  for (double w_c : {0.5, 1.0, 2.0}) {
    for (double d : {0.8, 2.0, 3.0, 5.0}) {
      ModelParams p;
      p.neighbor_radius_m = 8.0;
      p.cohesion_weight = w_c;
      p.separation_weight = separation_weight_for_spacing(d, p.neighbor_radius_m, w_c);
      EXPECT_NEAR(pair_equilibrium_spacing_m(p), d, kTol) << "w_c " << w_c << " d " << d;
    }
  }
  // The other direction: w_s = 5, R_n = 8 -> d* = 1/(0.2 + 1/sqrt 8)^2 ~ 3.26 m -> back to 5.
  ModelParams p;
  p.neighbor_radius_m = 8.0;
  p.cohesion_weight = 1.0;
  p.separation_weight = 5.0;
  const double d = pair_equilibrium_spacing_m(p);
  EXPECT_NEAR(d, 1.0 / std::pow(0.2 + 1.0 / std::sqrt(8.0), 2), kTol);
  EXPECT_NEAR(separation_weight_for_spacing(d, 8.0, 1.0), 5.0, kTol);
}

TEST(Params, PairEquilibriumIsWhereTheBoidsForceVanishes) {
  // Tie the formula to the model: a resting neighbor at d* gives f_b = 0 (cohesion balances
  // separation), closer it pushes away, farther it pulls.
  ModelParams p = hand_params();
  p.neighbor_radius_m = 8.0;
  p.separation_weight = separation_weight_for_spacing(3.0, 8.0, p.cohesion_weight);
  const double d = pair_equilibrium_spacing_m(p);
  ASSERT_NEAR(d, 3.0, kTol);
  const std::vector<Neighbor> at{{{d, 0, 0}, Vec3::Zero()}};
  const std::vector<Neighbor> closer{{{0.9 * d, 0, 0}, Vec3::Zero()}};
  const std::vector<Neighbor> farther{{{1.1 * d, 0, 0}, Vec3::Zero()}};
  EXPECT_NEAR(boids_force(at, p).norm(), 0.0, kTol);
  EXPECT_LT(boids_force(closer, p).x(), 0.0);
  EXPECT_GT(boids_force(farther, p).x(), 0.0);
}

TEST(Params, UnitProfileSpacingAndWeightAreInverse) {
  // kUnit: w_c d = w_s kappa(d) (1 m), solved by bisection; w_s = w_c d / kappa(d).
  for (double d : {0.8, 2.0, 4.0, 6.0}) {
    ModelParams p;
    p.neighbor_radius_m = 8.0;
    p.cohesion_weight = 0.5;
    p.repulsion_profile = RepulsionProfile::kUnit;
    p.separation_weight = separation_weight_for_spacing(d, 8.0, 0.5, RepulsionProfile::kUnit);
    // Hand: d = 4 -> kappa = 0.5 - 1/sqrt 8 = 0.14645, w_s = 0.5 * 4 / 0.14645 = 13.657.
    if (d == 4.0) {
      EXPECT_NEAR(p.separation_weight, 2.0 / (0.5 - 1.0 / std::sqrt(8.0)), kTol);
    }
    // 1e-9: 200 bisection halvings of (0, 8] reach double resolution; allow for the rounding of g(d).
    EXPECT_NEAR(pair_equilibrium_spacing_m(p), d, 1e-9) << "d " << d;
  }
}

TEST(Params, PairEquilibriumIsWhereTheBoidsForceVanishesForEveryProfile) {
  // d* = 3 m with R_n = 8 (>= R_n/4 = 2, so kHoldPeak follows the printed curve there).
  for (RepulsionProfile prof : {RepulsionProfile::kPrinted, RepulsionProfile::kHoldPeak, RepulsionProfile::kUnit}) {
    ModelParams p = hand_params();
    p.neighbor_radius_m = 8.0;
    p.repulsion_profile = prof;
    p.separation_weight = separation_weight_for_spacing(3.0, 8.0, p.cohesion_weight, prof);
    const double d = pair_equilibrium_spacing_m(p);
    EXPECT_NEAR(d, 3.0, 1e-9) << to_string(prof);
    const std::vector<Neighbor> at{{{d, 0, 0}, Vec3::Zero()}};
    EXPECT_NEAR(boids_force(at, p).norm(), 0.0, 1e-9) << to_string(prof);
  }
}

TEST(Params, TunedIsSelfConsistent) {
  // Whatever the tuned numbers are, they use the neighbor reading of eq. (2), and the separation
  // weight is the one separation_weight_for_spacing gives for the tuned pair spacing.
  const ModelParams p = ModelParams::tuned();
  EXPECT_EQ(p.neighbor_velocity, NeighborVelocity::kNeighbor);
  const double d = pair_equilibrium_spacing_m(p);
  EXPECT_GT(d, 0.0);
  EXPECT_LT(d, p.neighbor_radius_m);
  EXPECT_NEAR(separation_weight_for_spacing(d, p.neighbor_radius_m, p.cohesion_weight, p.repulsion_profile),
              p.separation_weight, 1e-9 * p.separation_weight);
}

TEST(Params, ToString) {
  EXPECT_EQ(to_string(NeighborVelocity::kPrinted), "printed");
  EXPECT_EQ(to_string(NeighborVelocity::kNeighbor), "neighbor");
  EXPECT_EQ(to_string(SeparationAggregation::kMean), "mean");
  EXPECT_EQ(to_string(SeparationAggregation::kSum), "sum");
  EXPECT_EQ(to_string(ObstacleAggregation::kMean), "mean");
  EXPECT_EQ(to_string(ObstacleAggregation::kSum), "sum");
  EXPECT_EQ(to_string(ObstacleAggregation::kNearest), "nearest");
  EXPECT_EQ(to_string(RepulsionProfile::kPrinted), "printed");
  EXPECT_EQ(to_string(RepulsionProfile::kHoldPeak), "hold_peak");
  EXPECT_EQ(to_string(RepulsionProfile::kUnit), "unit");
  EXPECT_EQ(to_string(CirculationSide::kGoal), "goal");
  EXPECT_EQ(to_string(CirculationSide::kCounterClockwise), "ccw");
}

// =============================================================================================
// Why the printed sign of eq. (2) oscillates.
//
// Agent i follows a neighbor j that moves at a constant velocity v_j. A small discrete-time loop
// at the model rate lambda (dt = 1/lambda): both move for dt, i measures x_ij, forms v_ij with
// neighbor_velocity() from the last two measurements and its own last velocity, and takes the
// swarming velocity of step(). No simulator, no noise: the finite difference is exact.
//
// Alignment only (w_c = w_s = 0) and unsaturated, v_i[k] = lambda * v_ij/lambda = v_ij, so:
//   kNeighbor: v_i[k] = (v_j - v_i[k-1]) + v_i[k-1] = v_j                -> settles in one step.
//   kPrinted:  v_i[k] = (v_j - v_i[k-1]) - v_i[k-1] = v_j - 2 v_i[k-1]    -> multiplier -2:
//              the error e = v_i - v_j/3 flips sign and doubles every step until gamma saturates
//              it at v_m; then it flips between +v_m and -v_m forever.
// With v_j = (1,0,0), v_m = 2, v_i[0] = 0, the printed x-velocity runs 1, -1, 3->2, -3->-2, 5->2, ...

struct FollowResult {
  std::vector<double> err_x;  // v_i.x - v_j.x after each step
  std::vector<double> vx;     // v_i.x after each step
  double final_distance_m = 0.0;
};

FollowResult follow(const ModelParams& p, int steps, const Vec3& x0_m) {
  const double dt = 1.0 / p.rate_hz;
  const Vec3 v_j{1, 0, 0};
  Vec3 p_i = Vec3::Zero(), p_j = x0_m, v_i = Vec3::Zero();
  Vec3 x_prev = p_j - p_i;
  FollowResult r;
  for (int k = 0; k < steps; ++k) {
    p_i += v_i * dt;
    p_j += v_j * dt;
    const Vec3 x_now = p_j - p_i;  // Heading frame = world frame (no yaw), translating with i.
    const Vec3 v_ij = neighbor_velocity(x_now, x_prev, dt, v_i, p.neighbor_velocity);
    const std::vector<Neighbor> n{{x_now, v_ij}};
    v_i = step(n, {}, Vec3::Zero(), false, p).v_mps;
    x_prev = x_now;
    r.err_x.push_back(v_i.x() - v_j.x());
    r.vx.push_back(v_i.x());
  }
  r.final_distance_m = (p_j - p_i).norm();
  return r;
}

// Sign changes of xs[from..], ignoring values within 1e-6 of zero (rounding noise of a settled
// error is not a flip).
int sign_changes(const std::vector<double>& xs, std::size_t from) {
  int n = 0, last = 0;
  for (std::size_t k = from; k < xs.size(); ++k) {
    const int s = xs[k] > 1e-6 ? 1 : (xs[k] < -1e-6 ? -1 : 0);
    if (s == 0) continue;
    if (last != 0 && s != last) ++n;
    last = s;
  }
  return n;
}

ModelParams alignment_only(NeighborVelocity reading) {
  ModelParams p = ModelParams::printed();  // lambda = 10 Hz, v_m = 2 m/s, unit weights.
  p.cohesion_weight = 0.0;
  p.separation_weight = 0.0;
  p.neighbor_radius_m = 100.0;  // Keep j in view however i oscillates (j drifts away at ~1 m/s).
  p.neighbor_velocity = reading;
  return p;
}

TEST(PrintedEq2, AlignmentOnlyPrintedSignOscillates) {
  const FollowResult r = follow(alignment_only(NeighborVelocity::kPrinted), 40, {2, 0, 0});
  // The hand-computed start: 1, -1, then saturated at +-2 with alternating signs.
  EXPECT_NEAR(r.vx[0], 1.0, 1e-9);  // 1e-9: finite differences of O(10) m positions over 0.1 s.
  EXPECT_NEAR(r.vx[1], -1.0, 1e-9);
  for (std::size_t k = 2; k < r.vx.size(); ++k)
    EXPECT_NEAR(std::abs(r.vx[k]), 2.0, 1e-9) << "step " << k;
  // The velocity flips sign on every step and never settles on v_j: |v_i - v_j| >= 1 throughout.
  EXPECT_EQ(sign_changes(r.vx, 0), static_cast<int>(r.vx.size()) - 1);
  for (std::size_t k = 1; k < r.err_x.size(); ++k) EXPECT_GE(std::abs(r.err_x[k]), 1.0 - 1e-9);
}

TEST(PrintedEq2, AlignmentOnlyNeighborReadingConverges) {
  const FollowResult r = follow(alignment_only(NeighborVelocity::kNeighbor), 40, {2, 0, 0});
  // v_i = v_j from the first step on; no sign change at all.
  for (std::size_t k = 0; k < r.err_x.size(); ++k) EXPECT_NEAR(r.err_x[k], 0.0, 1e-9) << "step " << k;
  EXPECT_EQ(sign_changes(r.vx, 0), 0);
  // Following rigidly: i stood still during the first dt while j moved 0.1 m, then matched v_j.
  EXPECT_NEAR(r.final_distance_m, 2.1, 1e-9);
}

TEST(PrintedEq2, FullPrintedModelOnlySettlesWithTheNeighborReading) {
  // The whole printed model (cohesion + alignment + separation, unit weights, R_n = 8 m), the
  // follower starting 3 m behind. With kNeighbor it settles: v_i -> v_j and the spacing -> the
  // pair equilibrium d* (relative dynamics x[k+1] = kappa(x[k]) x[k] once unsaturated, a
  // contraction near d* since d(kappa(d) d)/dd = 1/(2 sqrt d*) - 1/sqrt 8 ~ 0.32 < 1).
  // With kPrinted the velocity keeps flipping: in this run it ends in a period-2 cycle, v_i.x
  // alternating 0 and v_m = 2 around v_j = 1 (error -1, +1, -1, ...), the pair ~1.04 m apart.
  ModelParams neighbor = ModelParams::printed();
  neighbor.neighbor_velocity = NeighborVelocity::kNeighbor;
  const FollowResult good = follow(neighbor, 300, {3, 0, 0});
  double late_max_good = 0.0;
  for (std::size_t k = 250; k < good.err_x.size(); ++k) late_max_good = std::max(late_max_good, std::abs(good.err_x[k]));
  EXPECT_LT(late_max_good, 1e-6);
  EXPECT_NEAR(good.final_distance_m, pair_equilibrium_spacing_m(neighbor), 1e-6);
  EXPECT_EQ(sign_changes(good.err_x, 250), 0);

  const FollowResult bad = follow(ModelParams::printed(), 300, {3, 0, 0});
  double late_max_bad = 0.0;
  for (std::size_t k = 250; k < bad.err_x.size(); ++k) late_max_bad = std::max(late_max_bad, std::abs(bad.err_x[k]));
  EXPECT_GT(late_max_bad, 0.5);             // Never settles on the neighbor's velocity ...
  EXPECT_GE(sign_changes(bad.err_x, 250), 20);  // ... and keeps flipping around it.
  EXPECT_GT(std::abs(bad.final_distance_m - pair_equilibrium_spacing_m(neighbor)), 0.1);  // Not at d*.
}

}  // namespace
