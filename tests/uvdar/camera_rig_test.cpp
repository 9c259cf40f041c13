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
  EXPECT_EQ(left.t_BC_m, Vec3(0.0, 0.1, 0.05));
  EXPECT_EQ(right.t_BC_m, Vec3(0.0, -0.1, 0.05));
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

TEST(CameraRig, RaysUpAndOutAreFreeRaysDownAndInwardHit) {
  const AirframeShape frame;  // 0.35 m radius, 0.06 m half height
  const Vec3 lens = default_camera_mounts()[0].t_BC_m;  // (0, 0.1, 0.05): inside the envelope
  // Up and horizontally outward: free (the horizon must stay visible).
  EXPECT_FALSE(ray_hits_airframe(lens, Vec3::UnitZ(), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, dir(90.0, 45.0), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, dir(90.0, 0.0), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, dir(0.0, 0.0), frame));    // tangential, forward
  EXPECT_FALSE(ray_hits_airframe(lens, dir(180.0, 0.0), frame));  // tangential, backward
  // Down-outward: free while it leaves through the rim before the bottom face. Straight out along
  // +y the rim is 0.25 m away and the bottom 0.11 m down: the limit is atan(0.11 / 0.25) = 23.7 deg.
  EXPECT_FALSE(ray_hits_airframe(lens, dir(90.0, -10.0), frame));
  EXPECT_FALSE(ray_hits_airframe(lens, dir(90.0, -23.0), frame));
  EXPECT_TRUE(ray_hits_airframe(lens, dir(90.0, -24.5), frame));
  EXPECT_TRUE(ray_hits_airframe(lens, dir(90.0, -60.0), frame));
  EXPECT_TRUE(ray_hits_airframe(lens, -Vec3::UnitZ(), frame));
  // Toward the body centre: hit, down or level.
  EXPECT_TRUE(ray_hits_airframe(lens, dir(-90.0, -20.0), frame));
  EXPECT_TRUE(ray_hits_airframe(lens, dir(-90.0, 0.0), frame));
  EXPECT_TRUE(ray_hits_airframe(lens, dir(-60.0, -5.0), frame));

  // A lens outside the disk: hit exactly when the ray runs through the disk's volume.
  const Vec3 above(0.0, 0.0, 0.5);
  EXPECT_TRUE(ray_hits_airframe(above, -Vec3::UnitZ(), frame));
  EXPECT_TRUE(ray_hits_airframe(above, (Vec3(0.3, 0.0, 0.0) - above).normalized(), frame));
  EXPECT_FALSE(ray_hits_airframe(above, (Vec3(0.4, 0.0, 0.0) - above).normalized(), frame));
  EXPECT_FALSE(ray_hits_airframe(above, Vec3::UnitZ(), frame));
  const Vec3 beside(1.0, 0.0, 0.0);
  EXPECT_TRUE(ray_hits_airframe(beside, -Vec3::UnitX(), frame));
  EXPECT_FALSE(ray_hits_airframe(beside, Vec3::UnitX(), frame));
  EXPECT_FALSE(ray_hits_airframe(beside, dir(180.0, 10.0), frame));  // passes over: z = 0.11 at the rim
  // The lens' housing (the first millimetre) does not count: a lens just outside the rim corner
  // whose ray cuts through the corner between 0.28 and 0.71 mm is free; 3 mm lower the same ray
  // stays inside up to 4.9 mm and hits.
  const Vec3 up_inward = Vec3(-1.0, 0.0, 1.0).normalized();
  EXPECT_FALSE(ray_hits_airframe(Vec3(0.3502, 0.0, 0.0595), up_inward, frame));
  EXPECT_TRUE(ray_hits_airframe(Vec3(0.3502, 0.0, 0.0565), up_inward, frame));
}

TEST(CameraRig, OwnBodyMaskHidesTheBottomAndKeepsTheUpperHalf) {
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
  EXPECT_GT(fraction, 0.15);  // the airframe below the lens
  EXPECT_LT(fraction, 0.45);  // but not the horizon
  // Bottom centre and bottom corners: the body. Centre and the upper half: free.
  EXPECT_EQ(at(mask, cam, cam.height_px - 1, 364), 0);
  EXPECT_EQ(at(mask, cam, cam.height_px - 1, 0), 0);
  EXPECT_EQ(at(mask, cam, cam.height_px - 1, cam.width_px - 1), 0);
  EXPECT_EQ(at(mask, cam, 230, 364), 255);
  for (int row = 0; row < 229; ++row)
    for (int col = 0; col < cam.width_px; ++col) ASSERT_EQ(at(mask, cam, row, col), 255) << row << ", " << col;
  // Below the centre, each column is free down to one row and masked from there on (one body,
  // seen from above).
  for (int col = 0; col < cam.width_px; ++col) {
    int row = 229;
    while (row < cam.height_px && at(mask, cam, row, col) == 255) ++row;
    for (int r = row; r < cam.height_px; ++r) ASSERT_EQ(at(mask, cam, r, col), 0) << r << ", " << col;
  }
  // Under the optical axis the limit is 23.7 deg below the horizon (RaysUpAndOut...): the pixel of
  // 22 deg is free, that of 26 deg masked.
  const Pixel free_px = project_C(cam, mounts[0].R_BC.transpose() * dir(90.0, -22.0));
  const Pixel hit_px = project_C(cam, mounts[0].R_BC.transpose() * dir(90.0, -26.0));
  EXPECT_EQ(at(mask, cam, static_cast<int>(std::lround(free_px.row_px)), static_cast<int>(std::lround(free_px.col_px))), 255);
  EXPECT_EQ(at(mask, cam, static_cast<int>(std::lround(hit_px.row_px)), static_cast<int>(std::lround(hit_px.col_px))), 0);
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
        ASSERT_EQ(at(mask, wide, row, col), 255) << row << ", " << col;  // up: free
      }
    }
  EXPECT_GT(dead_top, 1000);
  for (int row = 0; row < 480; row += 7)
    for (int col = 0; col < 752; col += 5)
      ASSERT_EQ(at(mask, wide, row, col), at(normal, default_camera(), row, col)) << row << ", " << col;
}

}  // namespace
}  // namespace uvswarm::uvdar
