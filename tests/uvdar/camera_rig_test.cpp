// The camera rig: the default mounts (proper rotations, the optical axes along +-y_B, image "up" is
// up), the airframe occlusion rule ray by ray, and the own-body mask of the real calibration (body
// at the bottom, upper half free, left and right masks equal by symmetry, out-of-field pixels masked).
#include "uvswarm/uvdar/camera_rig.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>  // determinant()

#include <cmath>
#include <cstdint>
#include <vector>

namespace uvswarm::uvdar {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A unit direction from an azimuth (about z_B, from x_B) and an elevation (up from the x-y plane).
Vec3 dir(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * kDeg, e = elevation_deg * kDeg;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

std::uint8_t at(const std::vector<std::uint8_t>& mask, const OcamModel& m, int row, int col) {
  return mask[static_cast<std::size_t>(row) * static_cast<std::size_t>(m.width_px) + static_cast<std::size_t>(col)];
}

TEST(CameraRig, DefaultMountsLookLeftAndRight) {
  const auto mounts = default_camera_mounts();
  ASSERT_EQ(mounts.size(), 2u);
  const CameraMount& left = mounts[0];
  const CameraMount& right = mounts[1];
  EXPECT_EQ(left.name, "left");
  EXPECT_EQ(right.name, "right");
  for (const CameraMount& m : mounts) {
    EXPECT_LT((m.R_BC.transpose() * m.R_BC - Mat3::Identity()).norm(), 1e-15) << m.name;
    EXPECT_NEAR(m.R_BC.determinant(), 1.0, 1e-15) << m.name;
    // Image rows are vertical: y_C (down in the image) is -z_B.
    EXPECT_EQ(m.R_BC.col(1), -Vec3::UnitZ()) << m.name;
  }
  // The columns of R_BC are x_C, y_C, z_C in B (camera_rig.hpp).
  EXPECT_EQ(left.R_BC.col(0), Vec3::UnitX());
  EXPECT_EQ(left.R_BC.col(2), Vec3::UnitY());
  EXPECT_EQ(right.R_BC.col(0), -Vec3::UnitX());
  EXPECT_EQ(right.R_BC.col(2), -Vec3::UnitY());
  EXPECT_EQ(left.t_BC_m, Vec3(0.0, 0.14, -0.02));
  EXPECT_EQ(right.t_BC_m, Vec3(0.0, -0.14, -0.02));
}

TEST(CameraRig, OpticalAxesProjectToTheDistortionCentre) {
  const OcamModel& cam = default_camera();
  const auto mounts = default_camera_mounts();
  const Vec3 outward[] = {Vec3::UnitY(), -Vec3::UnitY()};
  for (std::size_t i = 0; i < 2; ++i) {
    const Mat3& R_BC = mounts[i].R_BC;
    const Pixel c = project_C(cam, R_BC.transpose() * outward[i]);
    EXPECT_NEAR(c.row_px, 229.58, 0.01) << mounts[i].name;
    EXPECT_NEAR(c.col_px, 364.43, 0.01) << mounts[i].name;
    // Up (+z_B) is above the centre; for the left camera forward (+x_B) is to the right, for the
    // right camera to the left.
    const Pixel up = project_C(cam, R_BC.transpose() * dir(i == 0 ? 90.0 : -90.0, 30.0));
    EXPECT_LT(up.row_px, c.row_px - 50.0);
    EXPECT_NEAR(up.col_px, c.col_px, 1.0);
    const Pixel fwd = project_C(cam, R_BC.transpose() * dir(i == 0 ? 60.0 : -60.0, 0.0));
    EXPECT_NEAR(fwd.row_px, c.row_px, 1.0);
    if (i == 0)
      EXPECT_GT(fwd.col_px, c.col_px + 50.0);
    else
      EXPECT_LT(fwd.col_px, c.col_px - 50.0);
  }
}

TEST(CameraRig, RaysOutwardAreFreeTheBodyAndThePropellersHide) {
  const AirframeShape frame;  // body r 0.12 m, |z| <= 0.05; props r 0.127 m at 0.245 m, z = 0.05
  const Vec3 lens = default_camera_mounts()[0].t_BC_m;  // (0, 0.14, -0.02): on the body's rim
  // Outward, level, up or down: free (the lens is outside the body and below the propellers).
  EXPECT_FALSE(ray_hits_airframe(lens, dir(90.0, 0.0), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, dir(90.0, 45.0), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, dir(90.0, -60.0), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, -Vec3::UnitZ(), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, dir(0.0, -5.0), frame));  // tangential, forward and a little down
  // Back through the body: hit.
  EXPECT_TRUE(ray_hits_airframe(lens, dir(-90.0, 0.0), frame));
  EXPECT_TRUE(ray_hits_airframe(lens, dir(-90.0, -20.0), frame));
  // Up toward the front-left and rear-left propellers: hit; level under them: free.
  for (double x : {0.1732, -0.1732}) {
    EXPECT_TRUE(ray_hits_airframe(lens, (Vec3(x, 0.1732, 0.05) - lens).normalized(), frame)) << x;
    EXPECT_FALSE(ray_hits_airframe(lens, (Vec3(x, 0.1732, -0.02) - lens).normalized(), frame)) << x;
  }
  // A lens far outside: hit exactly when the ray runs through the body or a propeller.
  const Vec3 above(0.0, 0.0, 0.5);
  EXPECT_TRUE(ray_hits_airframe(above, -Vec3::UnitZ(), frame));
  EXPECT_TRUE(ray_hits_airframe(above, (Vec3(0.1732, 0.1732, 0.05) - above).normalized(), frame));
  EXPECT_FALSE(ray_hits_airframe(above, (Vec3(0.3, 0.0, 0.0) - above).normalized(), frame));
  EXPECT_FALSE(ray_hits_airframe(above, Vec3::UnitZ(), frame));
  const Vec3 beside(1.0, 0.0, 0.0);
  EXPECT_TRUE(ray_hits_airframe(beside, -Vec3::UnitX(), frame));
  EXPECT_FALSE(ray_hits_airframe(beside, Vec3::UnitX(), frame));
  EXPECT_FALSE(ray_hits_airframe(beside, dir(180.0, 10.0), frame));  // passes over everything
}

TEST(CameraRig, OwnBodyMaskHidesThePropellersAndKeepsTheHorizon) {
  const OcamModel& cam = default_camera();
  const auto mounts = default_camera_mounts();
  const std::vector<std::uint8_t> mask = own_body_mask(cam, mounts[0], AirframeShape{});
  ASSERT_EQ(mask.size(), static_cast<std::size_t>(cam.width_px * cam.height_px));
  std::size_t masked = 0;
  for (const std::uint8_t v : mask) {
    ASSERT_TRUE(v == 0 || v == 255);
    masked += v == 0;
  }
  const double fraction = static_cast<double>(masked) / static_cast<double>(mask.size());
  EXPECT_GT(fraction, 0.005);  // the propellers near the image's sides
  EXPECT_LT(fraction, 0.25);   // but not the scene
  // The optical axis, the horizon row in the middle half, straight down: free.
  EXPECT_EQ(at(mask, cam, 230, 364), 255);
  for (int col = 200; col < 550; ++col) ASSERT_EQ(at(mask, cam, 229, col), 255) << col;
  const Pixel down = project_C(cam, mounts[0].R_BC.transpose() * dir(90.0, -45.0));
  EXPECT_EQ(at(mask, cam, static_cast<int>(std::lround(down.row_px)), static_cast<int>(std::lround(down.col_px))), 255);
  // The front-left propeller's centre: masked.
  const Pixel prop = project_C(cam, mounts[0].R_BC.transpose() * (Vec3(0.1732, 0.1732, 0.05) - mounts[0].t_BC_m));
  EXPECT_EQ(at(mask, cam, static_cast<int>(std::lround(prop.row_px)), static_cast<int>(std::lround(prop.col_px))), 0);
}

TEST(CameraRig, LeftAndRightMasksAreEqualBySymmetry) {
  // The right mount is the left one turned 180 deg about z_B, and the airframe is round.
  const auto mounts = default_camera_mounts();
  EXPECT_EQ(own_body_mask(default_camera(), mounts[0], AirframeShape{}),
            own_body_mask(default_camera(), mounts[1], AirframeShape{}));
}

TEST(CameraRig, PixelsOutsideTheCalibratedFieldAreMasked) {
  // The real calibration round-trips over its whole 752 x 480 image. A wider image reaches radii
  // where the polynomials no longer invert each other: those pixels must be masked, even above the
  // horizon; the calibrated ones keep their value.
  OcamModel wide = default_camera();
  wide.width_px = 1400;
  const CameraMount left = default_camera_mounts()[0];
  const auto mask = own_body_mask(wide, left, AirframeShape{});
  const auto normal = own_body_mask(default_camera(), left, AirframeShape{});
  int dead_top = 0;
  for (int row = 0; row < 200; ++row)
    for (int col = 0; col < wide.width_px; ++col) {
      const Vec3 r = ray_C(wide, row, col);
      const Pixel back = project_C(wide, r);
      const bool round_trips = std::hypot(back.row_px - row, back.col_px - col) <= 1.0;
      if (!round_trips) {
        ++dead_top;
        ASSERT_EQ(at(mask, wide, row, col), 0) << row << ", " << col;
      } else {
        const bool hidden = ray_hits_airframe(left.t_BC_m, left.R_BC * r, AirframeShape{});
        ASSERT_EQ(at(mask, wide, row, col), hidden ? 0 : 255) << row << ", " << col;
      }
    }
  EXPECT_GT(dead_top, 1000);
  for (int row = 0; row < 480; row += 7)
    for (int col = 0; col < 752; col += 5)
      ASSERT_EQ(at(mask, wide, row, col), at(normal, default_camera(), row, col)) << row << ", " << col;
}

}  // namespace
}  // namespace uvswarm::uvdar
