// Unit tests of src/uvswarm/lidar/scanner: ranges against hand-computed geometry (trunks, walls,
// the ground under a tilted scan plane, trunk tops, other UAVs' bodies), the azimuth culling against
// a brute-force cast, and the noise model's statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "uvswarm/lidar/scanner.hpp"
#include "uvswarm/world/random.hpp"

namespace {

using namespace uvswarm::lidar;  // NOLINT: the module under test.
using uvswarm::geometry::Cylinder;
using uvswarm::geometry::Wall;

constexpr float kInf = std::numeric_limits<float>::infinity();

// Beam index of azimuth a (beam k: a = -pi + k * 2 pi / n).
int beam_at(double a_rad, int n = 1600) { return static_cast<int>(std::lround((a_rad + M_PI) / (2.0 * M_PI / n))) % n; }
double angle_of(int k, int n = 1600) { return -M_PI + k * 2.0 * M_PI / n; }

struct Fixture {
  Scanner scanner{ScannerParams{}};
  LaserScan scan;
  Fixture() { scanner.init_scan(scan); }
};

TEST(Scanner, HeaderFollowsTheRplidarA3) {
  Fixture f;
  EXPECT_EQ(f.scan.ranges_m.size(), 1600u);
  EXPECT_DOUBLE_EQ(f.scan.angle_min_rad, -M_PI);
  EXPECT_DOUBLE_EQ(f.scan.angle_increment_rad, 2.0 * M_PI / 1600);
  EXPECT_EQ(f.scan.range_min_m, 0.15);
  EXPECT_EQ(f.scan.range_max_m, 14.0);
}

TEST(Scanner, CylinderRangesMatchTheRayCircleSolution) {
  // Trunk of radius 0.5 centred 5 m ahead; laser at 1 m height. Beam at azimuth a hits at
  // t = 5 cos a - sqrt(0.25 - 25 sin^2 a) while |sin a| <= 0.1.
  Fixture f;
  auto cast = f.scanner.begin(ScanPose{{0, 0, 1}, 0, 0, 0}, f.scan.ranges_m);
  cast.add(Cylinder{{5, 0}, 0.5, 3.0});
  int hits = 0;
  for (int k = 0; k < 1600; ++k) {
    const double a = angle_of(k), s = std::sin(a);
    const float r = f.scan.ranges_m[k];
    if (std::cos(a) > 0 && std::abs(s) < 0.0999) {
      ASSERT_NEAR(r, 5 * std::cos(a) - std::sqrt(0.25 - 25 * s * s), 1e-5) << "beam " << k;
      ++hits;
    } else if (std::abs(s) > 0.1001 || std::cos(a) < 0) {
      ASSERT_EQ(r, kInf) << "beam " << k;
    }
  }
  EXPECT_NEAR(f.scan.ranges_m[beam_at(0.0)], 4.5, 1e-6);
  EXPECT_NEAR(hits, 2 * std::asin(0.1) / (2 * M_PI / 1600), 2.0);  // ~51 beams
}

TEST(Scanner, WallFaceAndRoundedEnd) {
  // Wall along y at x = 3 (centre line), 0.2 m thick: the face is x = 2.9, so t = 2.9 / cos a.
  Fixture f;
  auto cast = f.scanner.begin(ScanPose{{0, 0, 2}, 0, 0, 0}, f.scan.ranges_m);
  cast.add(Wall{{3, -5}, {3, 5}, 0.2, 4.0});
  for (double a : {0.0, 0.3, -0.6, 1.0}) EXPECT_NEAR(f.scan.ranges_m[beam_at(a)], 2.9 / std::cos(angle_of(beam_at(a))), 1e-5) << a;
  // Past the end (y = 5 at x = 2.9: a = atan(5/2.9) = 1.045 rad), the rounded end, then nothing.
  EXPECT_EQ(f.scan.ranges_m[beam_at(1.2)], kInf);
  EXPECT_EQ(f.scan.ranges_m[beam_at(M_PI)], kInf);
}

TEST(Scanner, HeadingRotatesTheScan) {
  Fixture f;
  auto cast = f.scanner.begin(ScanPose{{0, 0, 1}, M_PI / 2, 0, 0}, f.scan.ranges_m);
  cast.add(Cylinder{{0, 5}, 0.5, 3.0});  // North: straight ahead of a UAV yawed by +90 deg.
  EXPECT_NEAR(f.scan.ranges_m[beam_at(0.0)], 4.5, 1e-6);
  EXPECT_EQ(f.scan.ranges_m[beam_at(M_PI / 2)], kInf);
}

TEST(Scanner, TiltedPlaneHitsTheGround) {
  // Pitch +0.2 rad (nose down, FLU): beam a descends with dz = -sin(0.2) cos a, so from 1 m up the
  // ground is hit at t = 1 / (sin(0.2) cos a) for cos a > 0, within 14 m + the noise margin.
  Fixture f;
  auto cast = f.scanner.begin(ScanPose{{0, 0, 1}, 0.7, 0, 0.2}, f.scan.ranges_m);
  cast.add_ground();
  int ground = 0;
  for (int k = 0; k < 1600; ++k) {
    const double c = std::cos(angle_of(k));
    const double t = c > 0 ? 1.0 / (std::sin(0.2) * c) : INFINITY;
    if (t <= 14.0) {
      ASSERT_NEAR(f.scan.ranges_m[k], t, 1e-4) << k;
      ++ground;
    } else if (t > 14.1) {
      ASSERT_EQ(f.scan.ranges_m[k], kInf) << k;
    }
  }
  EXPECT_GT(ground, 600);  // acos(1/(14 sin 0.2)) = 69 deg either side of ahead: ~610 beams
  EXPECT_NEAR(f.scan.ranges_m[beam_at(0.0)], 1.0 / std::sin(0.2), 1e-4);
  // Rolled instead: the left side (a = +pi/2) descends (Rx(roll): y_L gets z = sin(roll)... up for roll > 0).
  Fixture g;
  auto cast2 = g.scanner.begin(ScanPose{{0, 0, 1}, 0, 0.2, 0}, g.scan.ranges_m);
  cast2.add_ground();
  EXPECT_NEAR(g.scan.ranges_m[beam_at(-M_PI / 2)], 1.0 / std::sin(0.2), 1e-4);
  EXPECT_EQ(g.scan.ranges_m[beam_at(M_PI / 2)], kInf);
  // Level, the ground is never hit.
  Fixture h;
  auto cast3 = h.scanner.begin(ScanPose{{0, 0, 0.5}, 0, 0, 0}, h.scan.ranges_m);
  cast3.add_ground();
  for (float r : h.scan.ranges_m) ASSERT_EQ(r, kInf);
}

TEST(Scanner, TiltOfInvertsAttitudeHL) {
  for (double roll : {-0.4, -0.05, 0.0, 0.2, 0.6})
    for (double pitch : {-0.5, 0.0, 0.1, 0.45}) {
      const Tilt t = tilt_of(attitude_HL(roll, pitch));
      EXPECT_NEAR(t.roll_rad, roll, 1e-12);
      EXPECT_NEAR(t.pitch_rad, pitch, 1e-12);
    }
  const Tilt level = tilt_of(Mat3::Identity());
  EXPECT_TRUE(level.roll_rad == 0.0 && level.pitch_rad == 0.0);  // The extraction's level fast path.
}

TEST(Scanner, ShortTrunkSideTopOrNothing) {
  // A trunk 0.5 m tall, radius 0.5, centre 5 m ahead; the laser 1 m up, pitched down by p.
  const Cylinder c{{5, 0}, 0.5, 0.5};
  auto ahead = [&](double pitch) {
    Fixture f;
    auto cast = f.scanner.begin(ScanPose{{0, 0, 1}, 0, 0, pitch}, f.scan.ranges_m);
    cast.add(c);
    return f.scan.ranges_m[beam_at(0.0)];
  };
  EXPECT_EQ(ahead(0.0), kInf);                                   // Level: passes over it.
  EXPECT_NEAR(ahead(0.15), 4.5 / std::cos(0.15), 1e-5);          // Side (z = 0.32 there).
  EXPECT_NEAR(ahead(0.11), 0.5 / std::sin(0.11), 1e-5);          // Top face (z = 0.5 at x = 4.525).
  EXPECT_EQ(ahead(0.08), kInf);                                  // Over the top (z = 0.5 at x = 6.2).
}

TEST(Scanner, OtherUavBodies) {
  Fixture f;
  auto cast = f.scanner.begin(ScanPose{{0, 0, 1}, 0, 0, 0}, f.scan.ranges_m);
  cast.add_body({3, 0, 1}, 0.4, 0.25);   // In the plane: hit at 2.6 m.
  cast.add_body({0, 3, 1.3}, 0.4, 0.25); // 0.3 m above: its bottom (1.175 m) is above the plane.
  EXPECT_NEAR(f.scan.ranges_m[beam_at(0.0)], 2.6, 1e-6);
  EXPECT_EQ(f.scan.ranges_m[beam_at(M_PI / 2)], kInf);
}

TEST(Scanner, InsideATrunkEveryBeamIsTooClose) {
  Fixture f;
  auto cast = f.scanner.begin(ScanPose{{5, 0, 1}, 0, 0, 0}, f.scan.ranges_m);
  cast.add(Cylinder{{5, 0}, 0.5, 3.0});
  uvswarm::world::Rng rng(1, 0, uvswarm::world::kStreamObstacleNoise);
  ScannerParams p;
  p.dropout = 0.0;
  measure(p, rng, f.scan.ranges_m);
  for (float r : f.scan.ranges_m) ASSERT_EQ(r, -kInf);
}

TEST(Scanner, AzimuthCullingMissesNoBeam) {
  // Random trunks around the laser, level and tilted: every beam equals the brute-force minimum.
  uvswarm::world::Rng rng(7, 0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Cylinder> trunks;
    for (int i = 0; i < 25; ++i)
      trunks.push_back({{-12 + 24 * rng.uniform(), -12 + 24 * rng.uniform()}, 0.1 + 0.4 * rng.uniform(), 20.0});
    const ScanPose pose{{0.3, -0.2, 2.0}, 6.28 * rng.uniform(), 0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5)};
    Fixture f;
    auto cast = f.scanner.begin(pose, f.scan.ranges_m);
    for (const auto& t : trunks) cast.add(t);
    const Mat3 R = uvswarm::geometry::yaw_matrix(pose.yaw_rad) * attitude_HL(pose.roll_rad, pose.pitch_rad);
    for (int k = 0; k < 1600; ++k) {
      const Vec3 d = R * Vec3(std::cos(angle_of(k)), std::sin(angle_of(k)), 0);
      double best = INFINITY;
      for (const auto& t : trunks) {
        // Ray-cylinder (infinite height) in 2D, the trunks being tall enough.
        const Vec2 o = pose.p_W.head<2>() - t.center_W, dd = d.head<2>();
        const double a = dd.squaredNorm(), b = 2 * o.dot(dd), c = o.squaredNorm() - t.radius_m * t.radius_m;
        const double disc = b * b - 4 * a * c;
        if (disc < 0) continue;
        const double t0 = (-b - std::sqrt(disc)) / (2 * a), t1 = (-b + std::sqrt(disc)) / (2 * a);
        if (t0 >= 0) best = std::min(best, t0);
        else if (t1 >= 0) best = 0.0;  // The laser is inside this trunk.
      }
      if (best <= 14.0) {
        ASSERT_NEAR(f.scan.ranges_m[k], best, 1e-4) << "trial " << trial << " beam " << k;
      } else if (best > 14.1) {
        ASSERT_EQ(f.scan.ranges_m[k], kInf) << "trial " << trial << " beam " << k;
      }
    }
  }
}

TEST(Scanner, NoiseAndDropoutsHaveTheirStatistics) {
  // A wall 4 m ahead, 200 scans: errors against the exact ranges have mean ~0 and std sigma;
  // a fraction `dropout` of the returns is NaN.
  ScannerParams p;
  p.sigma_m = 0.01;
  p.dropout = 0.05;
  Scanner scanner(p);
  LaserScan exact, noisy;
  scanner.init_scan(exact);
  scanner.init_scan(noisy);
  const ScanPose pose{{0, 0, 1}, 0, 0, 0};
  scanner.begin(pose, exact.ranges_m).add(Wall{{4, -6}, {4, 6}, 0.2, 5.0});
  uvswarm::world::Rng rng(3, 0, uvswarm::world::kStreamObstacleNoise);
  double sum = 0, sum2 = 0;
  long n = 0, nan = 0, returns = 0;
  for (int s = 0; s < 200; ++s) {
    scanner.begin(pose, noisy.ranges_m).add(Wall{{4, -6}, {4, 6}, 0.2, 5.0});
    measure(p, rng, noisy.ranges_m);
    for (int k = 0; k < 1600; ++k) {
      if (exact.ranges_m[k] == kInf) { ASSERT_EQ(noisy.ranges_m[k], kInf); continue; }
      if (exact.ranges_m[k] > 13.9) continue;
      ++returns;
      if (std::isnan(noisy.ranges_m[k])) { ++nan; continue; }
      const double e = noisy.ranges_m[k] - exact.ranges_m[k];
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 3e-4);  // sigma / sqrt(~1e5) = 3e-5; float rounding of ~1e-6
  EXPECT_NEAR(sd, 0.01, 2e-4);
  EXPECT_NEAR(static_cast<double>(nan) / returns, 0.05, 0.005);
}

}  // namespace
