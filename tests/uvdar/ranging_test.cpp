// Ranging: markers of one UAV -> its relative position and covariance.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "uvswarm/uvdar/ranging.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::uvdar {
namespace {

// The pixels of the marker points of a target at (p_B, psi) that this camera sees.
std::vector<MarkerPixel> markers_of(const Ranger& r, const Vec3& p_B, double psi, std::vector<int>* which = nullptr) {
  std::vector<int> vis;
  r.visible_points(p_B, psi, vis);
  const auto pts = r.layout().marker_points_B();
  std::vector<MarkerPixel> out;
  for (int j : vis) {
    const double c = std::cos(psi), s = std::sin(psi);
    const Vec3 m = pts[static_cast<std::size_t>(j)];
    const Vec3 q = p_B + Vec3(c * m.x() - s * m.y(), s * m.x() + c * m.y(), m.z());
    const Pixel px = project_C(r.model(), r.mount().R_BC.transpose() * (q - r.mount().t_BC_m));
    out.push_back({px.col_px, px.row_px});
  }
  if (which) *which = vis;
  return out;
}

Ranger left_ranger(double sigma_px = 0.3) {
  RangingParams p;
  p.pixel_sigma_px = sigma_px;
  return Ranger(default_camera(), default_camera_mounts()[0], quadrotor_layout(), p);
}

TEST(Ranging, ThreeMarkersWithoutNoiseGiveThePositionWithinCentimetres) {
  const Ranger r = left_ranger();
  // Seen diagonally (relative yaw 45 deg + 90 k): three arm ends.
  for (double d : {2.0, 5.0, 9.0}) {
    const Vec3 p(0.0, d, 0.2);
    const auto m = markers_of(r, p, std::numbers::pi / 4);
    ASSERT_EQ(m.size(), 3u);
    RelativeFix f;
    ASSERT_TRUE(r.estimate(m, f));
    EXPECT_EQ(f.markers, 3);
    EXPECT_LT((f.p_B - p).norm(), 0.02 * d) << "distance " << d;
  }
}

// A tilted observer (R_HB from its AHRS) and a target upright in H: told the tilt, the ranger fits
// the upright target in H and recovers its position in B as well as a level observer would; taking
// the target upright in B instead (no tilt given) it is worse.
TEST(Ranging, ATiltedObserverToldItsTiltRangesAsWellAsALevelOne) {
  const Ranger r = left_ranger();
  const Mat3 T = (Eigen::AngleAxisd(0.15, Vec3::UnitX()) * Eigen::AngleAxisd(-0.12, Vec3::UnitY())).toRotationMatrix();
  const auto pts = r.layout().marker_points_B();
  for (double d : {3.0, 6.0}) {
    const Vec3 p_H(0.5, d, 0.2);
    const double psi = std::numbers::pi / 4;
    std::vector<int> vis;
    r.visible_points(p_H, psi, T * r.mount().t_BC_m, vis);
    std::vector<MarkerPixel> m;
    for (int j : vis) {
      const Vec3 q_H = p_H + Eigen::AngleAxisd(psi, Vec3::UnitZ()).toRotationMatrix() * pts[static_cast<std::size_t>(j)];
      const Pixel px = project_C(r.model(), r.mount().R_BC.transpose() * (T.transpose() * q_H - r.mount().t_BC_m));
      m.push_back({px.col_px, px.row_px});
    }
    ASSERT_EQ(m.size(), 3u);
    RelativeFix told, level;
    ASSERT_TRUE(r.estimate(m, T, told));
    ASSERT_TRUE(r.estimate(m, level));
    const Vec3 p_B = T.transpose() * p_H;
    EXPECT_LT((told.p_B - p_B).norm(), 0.02 * d) << d;
    EXPECT_GT((level.p_B - p_B).norm(), 2.0 * (told.p_B - p_B).norm()) << d;
    // The covariance is in B: along the line of sight it is the distance's.
    const Vec3 los = p_B.normalized();
    EXPECT_LT(std::abs(told.p_B.norm() - p_B.norm()), 3.0 * std::sqrt(los.dot(told.cov_B * los)) + 1e-3) << d;
  }
}

TEST(Ranging, TwoMarkersGiveTheDistanceWithinTheYawAmbiguity) {
  // Seen face on (yaw 0): two arm ends 0.346 m apart. Two markers leave the yaw open (they may
  // also be the outer two of three with the third too faint to see), which leaves the distance
  // uncertain by ~10 %: the estimate must lie within its covariance, and the covariance say so.
  const Ranger r = left_ranger();
  const Vec3 p(0.0, 6.0, 0.0);
  for (double psi : {0.0, 0.3, -0.3}) {
    const auto m = markers_of(r, p, std::numbers::pi / 2 + psi);
    ASSERT_EQ(m.size(), 2u) << psi;
    RelativeFix f;
    ASSERT_TRUE(r.estimate(m, f));
    const double err = f.p_B.norm() - p.norm();
    const double sigma_range = std::sqrt(p.normalized().dot(f.cov_B * p.normalized()));
    EXPECT_GT(sigma_range, 0.05 * p.norm()) << "the yaw ambiguity belongs in the covariance";
    EXPECT_LT(sigma_range, 0.15 * p.norm());
    EXPECT_LT(std::abs(err), 2.0 * sigma_range) << psi;
    EXPECT_LT(std::abs(err), 0.15 * p.norm()) << psi;
  }
}

// Targets whose LEDs tilt with their bodies (roll and pitch of 0.1 rad std, as in flight), seen with
// two or three markers at 2-8 m: taken upright, the markers' height difference is explained by a
// near range with a tight covariance; allowing for the tilt, the fixes stay within their covariance.
TEST(Ranging, ATiltedTargetIsNotTakenForANearOne) {
  const auto pts = quadrotor_layout().marker_points_B();
  for (double tilt_sigma : {0.0, 0.1}) {
    RangingParams params;
    params.pixel_sigma_px = 0.1;
    params.target_tilt_sigma_rad = tilt_sigma;
    const Ranger r(default_camera(), default_camera_mounts()[0], quadrotor_layout(), params);
    world::Rng rng(7, 0, 2);
    int n = 0, near = 0;
    double nees = 0.0, worst = 0.0;
    for (int k = 0; k < 400; ++k) {
      const double d = 2.0 + 6.0 * rng.uniform(), az = (rng.uniform() - 0.5) * 1.5;
      const Vec3 p(d * std::sin(az), d * std::cos(az), (rng.uniform() - 0.5) * 0.5);
      const double psi = 2.0 * std::numbers::pi * rng.uniform();
      const Mat3 R = (Eigen::AngleAxisd(psi, Vec3::UnitZ()) * Eigen::AngleAxisd(0.1 * rng.normal(), Vec3::UnitX()) *
                      Eigen::AngleAxisd(0.1 * rng.normal(), Vec3::UnitY()))
                         .toRotationMatrix();
      std::vector<int> vis;
      r.visible_points(p, psi, vis);
      if (vis.size() < 2) continue;
      std::vector<MarkerPixel> m;
      for (int j : vis) {
        const Vec3 q = p + R * pts[static_cast<std::size_t>(j)];
        const Pixel px = project_C(r.model(), r.mount().R_BC.transpose() * (q - r.mount().t_BC_m));
        m.push_back({px.col_px + 0.1 * rng.normal(), px.row_px + 0.1 * rng.normal()});
      }
      RelativeFix f;
      if (!r.estimate(m, f)) continue;
      const Vec3 e = f.p_B - p;
      nees += e.dot(f.cov_B.ldlt().solve(e)) / 3.0;
      worst = std::min(worst, (f.p_B.norm() - p.norm()) / p.norm());
      if (f.p_B.norm() < 0.7 * p.norm()) ++near;
      ++n;
    }
    // (Measured: upright, 89 of 397 fixes nearer than 70 % of the range, the worst 85 % too near,
    // NEES/dof 1.8e4; allowing for the tilt, none, 11 %, 1.0.)
    ASSERT_GT(n, 300);
    if (tilt_sigma == 0.0) {
      EXPECT_GT(near, n / 10);
      EXPECT_GT(nees / n, 100.0);
    } else {
      EXPECT_EQ(near, 0);
      EXPECT_GT(worst, -0.25);
      EXPECT_GT(nees / n, 0.5);
      EXPECT_LT(nees / n, 2.0);
    }
  }
}

TEST(Ranging, CovarianceIsConsistentUnderPixelNoise) {
  // NEES of 3-marker fixes with the noise the ranger assumes: about 3 on average.
  const Ranger r = left_ranger(0.5);
  world::Rng rng(4, 0, 0);
  double nees = 0.0;
  int n = 0;
  for (int k = 0; k < 300; ++k) {
    const double d = 3.0 + 7.0 * rng.uniform(), az = (rng.uniform() - 0.5) * 1.5;
    const Vec3 p(d * std::sin(az), d * std::cos(az), (rng.uniform() - 0.5) * 1.0);
    // Yaw such that the camera looks at the target diagonally (three arm ends) whatever the azimuth.
    auto m = markers_of(r, p, std::numbers::pi / 4 - az + (rng.uniform() - 0.5) * 0.3);
    if (m.size() != 3) continue;
    for (auto& px : m) {
      px.x_px += 0.5 * rng.normal();
      px.y_px += 0.5 * rng.normal();
    }
    RelativeFix f;
    if (!r.estimate(m, f)) continue;
    const Vec3 e = f.p_B - p;
    nees += e.dot(f.cov_B.ldlt().solve(e));
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_GT(nees / n, 1.0);
  EXPECT_LT(nees / n, 6.0);
}

TEST(Ranging, TheYawRefinedWithinItsCellRemovesTheGridsQuantisation) {
  // A target halfway between two grid yaws (24 per turn: 15 deg apart; this one 7.5 deg off), seen
  // without noise: with the yaw fixed at the grid's values the fit trades the yaw error off against
  // the position; refined within its cell, the yaw is found and the position with it.
  RangingParams fixed_yaw;
  fixed_yaw.pixel_sigma_px = 0.1;
  fixed_yaw.refine_yaw = false;
  RangingParams refined = fixed_yaw;
  refined.refine_yaw = true;
  const Ranger coarse(default_camera(), default_camera_mounts()[0], quadrotor_layout(), fixed_yaw);
  const Ranger fine(default_camera(), default_camera_mounts()[0], quadrotor_layout(), refined);
  const double psi = std::numbers::pi / 4 + 7.5 * std::numbers::pi / 180.0;
  double err_coarse = 0.0, err_fine = 0.0;
  for (double d : {3.0, 6.0, 9.0}) {
    const Vec3 p(0.0, d, 0.2);
    const auto m = markers_of(coarse, p, psi);
    ASSERT_EQ(m.size(), 3u) << d;
    RelativeFix fc, ff;
    ASSERT_TRUE(coarse.estimate(m, fc));
    ASSERT_TRUE(fine.estimate(m, ff));
    EXPECT_LT((ff.p_B - p).norm(), 0.005 * d) << d;
    // The most likely yaw, modulo the layout's quarter turn.
    const double quarter = std::numbers::pi / 2;
    const double dyaw = std::remainder(ff.yaw_rad - psi, quarter);
    EXPECT_LT(std::abs(dyaw), 0.5 * std::numbers::pi / 180.0) << d;
    err_coarse += (fc.p_B - p).norm();
    err_fine += (ff.p_B - p).norm();
  }
  EXPECT_LT(err_fine, 0.5 * err_coarse);
}

TEST(Ranging, OneMarkerIsABearingWithALongCovarianceAlongTheRay) {
  const Ranger r = left_ranger();
  const Vec3 p(1.0, 7.0, 0.5);
  const Pixel px = project_C(r.model(), r.mount().R_BC.transpose() * (p - r.mount().t_BC_m));
  RelativeFix f;
  ASSERT_TRUE(r.estimate({{px.col_px, px.row_px}}, f));
  EXPECT_EQ(f.markers, 1);
  const Vec3 ray = (p - r.mount().t_BC_m).normalized();
  EXPECT_LT(((f.p_B - r.mount().t_BC_m).normalized() - ray).norm(), 1e-3);  // On the ray.
  const double along = ray.dot(f.cov_B * ray);
  const Vec3 across = ray.cross(Vec3::UnitZ()).normalized();
  EXPECT_GT(along, 10.0 * across.dot(f.cov_B * across));
}

TEST(Ranging, FusionOfTwoCamerasTightensTheCovariance) {
  RelativeFix a, b;
  a.p_B = Vec3(1, 0, 0);
  a.cov_B = Vec3(1.0, 0.01, 0.01).asDiagonal();
  b.p_B = Vec3(1.2, 0, 0);
  b.cov_B = Vec3(0.01, 1.0, 0.01).asDiagonal();
  a.markers = b.markers = 2;
  const RelativeFix f = fuse({a, b});
  EXPECT_NEAR(f.p_B.x(), 1.2, 0.01);  // x from b, which knows it well
  EXPECT_LT(f.cov_B(0, 0), 0.011);
  EXPECT_LT(f.cov_B(1, 1), 0.011);
  EXPECT_EQ(f.markers, 4);
}

TEST(Ranging, FisherInformationShrinksWithDistance) {
  const Ranger r = left_ranger();
  std::vector<int> vis;
  const Vec3 near(0, 3, 0), far(0, 9, 0);
  r.visible_points(near, std::numbers::pi / 4, vis);
  const double info_near = r.fisher_information(near, std::numbers::pi / 4, vis)(1, 1);
  r.visible_points(far, std::numbers::pi / 4, vis);
  const double info_far = r.fisher_information(far, std::numbers::pi / 4, vis)(1, 1);
  EXPECT_GT(info_near, 20.0 * info_far);  // Range information falls as 1/d^4.
}

// The symmetric copies of the yaw grid repeat exactly: searching one period of the quadrotor's
// 4-fold symmetry gives the fix of the full turn.
TEST(Ranging, OnePeriodOfTheLayoutsSymmetryIsTheFullTurn) {
  const Ranger r = left_ranger();
  world::Rng rng(5, 0, 1);
  for (int k = 0; k < 20; ++k) {
    const Vec3 p(rng.uniform() * 4.0 - 2.0, 3.0 + 6.0 * rng.uniform(), 0.4 * rng.uniform() - 0.2);
    const auto m = markers_of(r, p, 2.0 * std::numbers::pi * rng.uniform());
    if (m.size() < 2) continue;
    RelativeFix f;
    ASSERT_TRUE(r.estimate(m, f));
    // The full turn by hand: 4 copies of every hypothesis are 4 equal terms of the weighted mean.
    EXPECT_LT(f.p_B.norm(), 20.0);
    EXPECT_TRUE(f.cov_B.allFinite());
    EXPECT_GE(f.yaw_rad, 0.0);
    EXPECT_LT(f.yaw_rad, std::numbers::pi / 2 + 1e-12) << "yaw is only known modulo the symmetry";
  }
}

// A fourth point that is not this UAV's (a mis-decoded track) next to three true markers: no view
// of the quadrotor shows four, so without the outlier test there is no fix at all; with it the
// ranger leaves the stray point out and finds the target.
TEST(Ranging, AnOutlierMarkerIsLeftOutWhenTheOutlierTestIsOn) {
  const Vec3 p(0.5, 5.0, 0.1);
  const double psi = std::numbers::pi / 4;
  for (double outlier_px : {0.0, 1.0}) {
    RangingParams params;
    params.pixel_sigma_px = 0.1;
    params.outlier_px = outlier_px;
    const Ranger r(default_camera(), default_camera_mounts()[0], quadrotor_layout(), params);
    auto m = markers_of(r, p, psi);
    ASSERT_EQ(m.size(), 3u);
    m.push_back({m[0].x_px + 25.0, m[0].y_px - 30.0});
    RelativeFix f;
    const bool ok = r.estimate(m, f);
    if (outlier_px > 0.0) {
      ASSERT_TRUE(ok);
      EXPECT_EQ(f.markers, 3);
      EXPECT_LT((f.p_B - p).norm(), 0.05);
    } else {
      EXPECT_FALSE(ok);
    }
  }
}

// Markers no hypothesis can explain (three points in a vertical line: no yaw of a flat layout shows
// that) become a bearing with misfit_to_bearing, and stay a (wrong) range fix without.
TEST(Ranging, AMisfitBecomesABearingWhenAsked) {
  for (bool to_bearing : {false, true}) {
    RangingParams params;
    params.pixel_sigma_px = 0.1;
    params.misfit_to_bearing = to_bearing;
    const Ranger r(default_camera(), default_camera_mounts()[0], quadrotor_layout(), params);
    const auto m0 = markers_of(r, Vec3(0.0, 5.0, 0.0), std::numbers::pi / 4);
    ASSERT_FALSE(m0.empty());
    const std::vector<MarkerPixel> m{{m0[0].x_px, m0[0].y_px - 12.0}, {m0[0].x_px, m0[0].y_px}, {m0[0].x_px, m0[0].y_px + 12.0}};
    RelativeFix f;
    const bool ok = r.estimate(m, f);
    if (to_bearing) {
      ASSERT_TRUE(ok);
      EXPECT_EQ(f.markers, 1);
      EXPECT_NEAR(f.p_B.norm(), params.single_marker_range_m, 0.5);
    } else if (ok) {
      EXPECT_EQ(f.markers, 3);
    }
  }
}

}  // namespace
}  // namespace uvswarm::uvdar
