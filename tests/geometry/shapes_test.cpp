// Unit tests of src/uvswarm/geometry: shapes.hpp (segment projection, signed distances) and
// types.hpp (yaw rotations, spherical coordinates, angle wrapping).
//
// Tolerances: 1e-12 for closed-form arithmetic on O(10) values (a handful of roundings of
// ~1e-16 relative each); 1e-15 where cos(pi/2) ~ 6e-17 is the only error.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "uvswarm/geometry/shapes.hpp"
#include "uvswarm/geometry/types.hpp"

namespace {

using uvswarm::geometry::closest_point_on_segment;
using uvswarm::geometry::Cylinder;
using uvswarm::geometry::from_spherical;
using uvswarm::geometry::rotate_yaw;
using uvswarm::geometry::solid_distance;
using uvswarm::geometry::Spherical;
using uvswarm::geometry::surface_distance;
using uvswarm::geometry::to_spherical;
using uvswarm::geometry::unrotate_yaw;
using uvswarm::geometry::Vec2;
using uvswarm::geometry::Vec3;
using uvswarm::geometry::Wall;
using uvswarm::geometry::wrap_angle;

constexpr double kTol = 1e-12;  // Closed-form arithmetic on O(10) values.
constexpr double kPi = std::numbers::pi;

void expect_near(const Vec2& actual, const Vec2& expected, double tol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol);
  EXPECT_NEAR(actual.y(), expected.y(), tol);
}

void expect_near(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol);
  EXPECT_NEAR(actual.y(), expected.y(), tol);
  EXPECT_NEAR(actual.z(), expected.z(), tol);
}

// ---------------------------------------------------------------------------------------------
// closest_point_on_segment

TEST(ClosestPointOnSegment, InsideProjectsPerpendicularly) {
  // a = (0,0), b = (4,0), p = (1,3): the foot of the perpendicular is (1,0).
  expect_near(closest_point_on_segment({0, 0}, {4, 0}, {1, 3}), {1, 0}, kTol);
  // Oblique: a = (0,0), b = (2,2), p = (2,0): t = (p-a).(b-a)/|b-a|^2 = 4/8 = 0.5 -> (1,1).
  expect_near(closest_point_on_segment({0, 0}, {2, 2}, {2, 0}), {1, 1}, kTol);
}

TEST(ClosestPointOnSegment, BeyondEndsClampsToEndPoints) {
  // p = (-2,1): t = -2/16 < 0 -> a. p = (7,-1): t = 28/16 > 1 -> b.
  expect_near(closest_point_on_segment({0, 0}, {4, 0}, {-2, 1}), {0, 0}, kTol);
  expect_near(closest_point_on_segment({0, 0}, {4, 0}, {7, -1}), {4, 0}, kTol);
}

TEST(ClosestPointOnSegment, DegenerateSegmentReturnsItsPoint) {
  // a == b: the segment is a point; no division by |b-a|^2 = 0 (no NaN).
  const Vec2 q = closest_point_on_segment({1, 2}, {1, 2}, {5, -3});
  EXPECT_TRUE(q.allFinite());
  expect_near(q, {1, 2}, 0.0);
}

// ---------------------------------------------------------------------------------------------
// surface_distance (horizontal, signed)

TEST(SurfaceDistance, CylinderIsSignedDistanceToTheCircle) {
  const Cylinder c{{1, 1}, 0.5, 2.0};
  // Outside: |(4,5) - (1,1)| = |(3,4)| = 5, minus r = 0.5 -> 4.5.
  EXPECT_NEAR(surface_distance(c, Vec2{4, 5}), 4.5, kTol);
  // On the surface: |(1.5,1) - (1,1)| = 0.5 -> 0.
  EXPECT_NEAR(surface_distance(c, Vec2{1.5, 1}), 0.0, kTol);
  // Inside: 0.2 - 0.5 = -0.3 (negative inside).
  EXPECT_NEAR(surface_distance(c, Vec2{1.2, 1}), -0.3, kTol);
  // At the axis: -r.
  EXPECT_NEAR(surface_distance(c, Vec2{1, 1}), -0.5, kTol);
}

TEST(SurfaceDistance, WallIsSignedDistanceToTheStadium) {
  const Wall w{{0, 0}, {10, 0}, 0.4, 3.0};  // Half thickness 0.2.
  // Beside the middle: 3 - 0.2 = 2.8.
  EXPECT_NEAR(surface_distance(w, Vec2{5, 3}), 2.8, kTol);
  // Inside the slab: 0.1 - 0.2 = -0.1; on the centre line: -0.2.
  EXPECT_NEAR(surface_distance(w, Vec2{5, 0.1}), -0.1, kTol);
  EXPECT_NEAR(surface_distance(w, Vec2{5, 0}), -0.2, kTol);
  // Beyond the end b = (10,0): rounded cap, |(13,4) - (10,0)| = 5 -> 4.8.
  EXPECT_NEAR(surface_distance(w, Vec2{13, 4}), 4.8, kTol);
  // Beyond a = (0,0) on the line's extension: 2 - 0.2 = 1.8.
  EXPECT_NEAR(surface_distance(w, Vec2{-2, 0}), 1.8, kTol);
}

// ---------------------------------------------------------------------------------------------
// solid_distance (3D)

TEST(SolidDistance, WithinHeightEqualsHorizontalDistance) {
  const Cylinder c{{1, 1}, 0.5, 2.0};
  EXPECT_NEAR(solid_distance(c, Vec3{4, 5, 1.0}), 4.5, kTol);
  EXPECT_NEAR(solid_distance(c, Vec3{4, 5, 2.0}), 4.5, kTol);  // Exactly at the top: still 4.5.
  EXPECT_NEAR(solid_distance(c, Vec3{1.2, 1, 1.0}), -0.3, kTol);
}

TEST(SolidDistance, AboveTheTopOfACylinder) {
  const Cylinder c{{0, 0}, 1.0, 2.0};
  // Outside the footprint and above: horizontal 4 - 1 = 3, vertical 6 - 2 = 4 -> hypot = 5.
  EXPECT_NEAR(solid_distance(c, Vec3{4, 0, 6}), 5.0, kTol);
  // Above the footprint (horizontal -0.5): the distance to the top face, 3.5 - 2 = 1.5.
  EXPECT_NEAR(solid_distance(c, Vec3{0.5, 0, 3.5}), 1.5, kTol);
  // Right above the axis: 10 - 2 = 8.
  EXPECT_NEAR(solid_distance(c, Vec3{0, 0, 10}), 8.0, kTol);
}

TEST(SolidDistance, AboveTheTopOfAWall) {
  const Wall w{{0, 0}, {10, 0}, 2.0, 3.0};  // Half thickness 1.
  // Horizontal 4 - 1 = 3, vertical 7 - 3 = 4 -> 5.
  EXPECT_NEAR(solid_distance(w, Vec3{5, 4, 7}), 5.0, kTol);
  // Above the slab: 4.5 - 3 = 1.5.
  EXPECT_NEAR(solid_distance(w, Vec3{5, 0.5, 4.5}), 1.5, kTol);
  // Beside it, below the top: the horizontal distance 3.
  EXPECT_NEAR(solid_distance(w, Vec3{5, 4, 1}), 3.0, kTol);
}

// ---------------------------------------------------------------------------------------------
// types.hpp

TEST(Yaw, RotateByQuarterTurn) {
  // RotZ(pi/2) (1,0,3) = (0,1,3); RotZ(pi/2)^T (1,0,3) = (0,-1,3). The z component is untouched.
  // 1e-15: cos(pi/2) evaluates to ~6e-17, not 0.
  expect_near(rotate_yaw(kPi / 2, {1, 0, 3}), {0, 1, 3}, 1e-15);
  expect_near(unrotate_yaw(kPi / 2, {1, 0, 3}), {0, -1, 3}, 1e-15);
  // RotZ(pi) (1,2,0) = (-1,-2,0).
  expect_near(rotate_yaw(kPi, {1, 2, 0}), {-1, -2, 0}, 1e-15);
}

TEST(Yaw, UnrotateIsTheInverseOfRotate) {
  const Vec3 vs[] = {{1, 0, 0}, {0.3, -2.5, 1.7}, {-4, 7, -0.5}};
  const double yaws[] = {0.0, 0.4, -1.3, 3.0, 10.0};
  for (const Vec3& v : vs) {
    for (double yaw : yaws) {
      expect_near(unrotate_yaw(yaw, rotate_yaw(yaw, v)), v, kTol);
      expect_near(rotate_yaw(yaw, unrotate_yaw(yaw, v)), v, kTol);
      // Rotations keep the norm and compose additively.
      EXPECT_NEAR(rotate_yaw(yaw, v).norm(), v.norm(), kTol);
      expect_near(rotate_yaw(0.25, rotate_yaw(yaw, v)), rotate_yaw(yaw + 0.25, v), kTol);
    }
  }
}

TEST(Spherical, KnownValues) {
  // (1, 1, sqrt 2): range sqrt(1 + 1 + 2) = 2, azimuth atan2(1,1) = pi/4,
  // elevation asin(sqrt2 / 2) = pi/4.
  const Spherical s = to_spherical({1, 1, std::sqrt(2.0)});
  EXPECT_NEAR(s.range_m, 2.0, kTol);
  EXPECT_NEAR(s.azimuth_rad, kPi / 4, kTol);
  EXPECT_NEAR(s.elevation_rad, kPi / 4, kTol);
  // Behind and below: (-3, 0, -4): range 5, azimuth pi, elevation asin(-0.8).
  const Spherical b = to_spherical({-3, 0, -4});
  EXPECT_NEAR(b.range_m, 5.0, kTol);
  EXPECT_NEAR(b.azimuth_rad, kPi, kTol);
  EXPECT_NEAR(b.elevation_rad, std::asin(-0.8), kTol);
  // The origin: range 0 and a defined (zero) elevation, no NaN.
  const Spherical o = to_spherical(Vec3::Zero());
  EXPECT_EQ(o.range_m, 0.0);
  EXPECT_EQ(o.elevation_rad, 0.0);
  EXPECT_FALSE(std::isnan(o.azimuth_rad));
}

TEST(Spherical, RoundTrip) {
  const Vec3 ps[] = {{1, 0, 0}, {0.3, -2.5, 1.7}, {-4, 7, -0.5}, {0, 0, 3}, {-1, -1e-3, 0}, {2, 0, -9}};
  for (const Vec3& p : ps) {
    const Spherical s = to_spherical(p);
    EXPECT_GE(s.range_m, 0.0);
    EXPECT_GT(s.azimuth_rad, -kPi - kTol);
    EXPECT_LE(s.azimuth_rad, kPi);
    EXPECT_GE(s.elevation_rad, -kPi / 2);
    EXPECT_LE(s.elevation_rad, kPi / 2);
    expect_near(from_spherical(s), p, kTol);
  }
  // And the other way, for angles inside the canonical ranges.
  const Spherical s{3.0, -2.0, 0.7};
  const Spherical back = to_spherical(from_spherical(s));
  EXPECT_NEAR(back.range_m, s.range_m, kTol);
  EXPECT_NEAR(back.azimuth_rad, s.azimuth_rad, kTol);
  EXPECT_NEAR(back.elevation_rad, s.elevation_rad, kTol);
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(0.0), 0.0, kTol);
  EXPECT_NEAR(wrap_angle(1.0), 1.0, kTol);
  EXPECT_NEAR(wrap_angle(1.5 * kPi), -0.5 * kPi, kTol);   // 3pi/2 - 2pi
  EXPECT_NEAR(wrap_angle(-1.5 * kPi), 0.5 * kPi, kTol);   // -3pi/2 + 2pi
  EXPECT_NEAR(wrap_angle(2.0 * kPi), 0.0, kTol);
  EXPECT_NEAR(wrap_angle(4.0 * kPi + 0.1), 0.1, kTol);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2.0 * kPi, kTol);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2.0 * kPi, kTol);
  // The interval is (-pi, pi]: both pi and -pi map to +pi.
  EXPECT_EQ(wrap_angle(kPi), kPi);
  EXPECT_EQ(wrap_angle(-kPi), kPi);
  for (double a = -20.0; a <= 20.0; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    // Same angle: differs from a by a multiple of 2 pi.
    const double turns = (a - w) / (2.0 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-12);
  }
}

}  // namespace
