// The UVDAR camera model: the OCamCalib file reader (values and exact error messages), the
// cam2world/world2cam pair on the real calibration (round trip, optical axis, field of view), and
// the relation between OCamCalib's frame O and our camera frame C.
#include "uvswarm/uvdar/camera_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>  // determinant()

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "../world/test_files.hpp"

namespace uvswarm::uvdar {
namespace {

using test::error_of;
using test::ScratchDir;

constexpr double kDeg = M_PI / 180.0;

const std::string kRealFile = UVSWARM_SOURCE_DIR "/../shared/data/uvdar-real/calib_results_bf_uv_fe.txt";

// The lines of calib_results_bf_uv_fe.txt (line i + 1 of the file is kFileLines[i]), so that the
// reader's tests do not need ../shared and each error test can break one line.
const std::vector<std::string> kFileLines = {
    "#polynomial coefficients for the DIRECT mapping function (ocam_model.ss in MATLAB). These are used by cam2world",
    "",
    "5 -2.595395e+02 0 1.626945e-03 -2.328091e-06 6.601777e-09 ",
    "",
    "#polynomial coefficients for the inverse mapping function (ocam_model.invpol in MATLAB). These are used by world2cam",
    "",
    "10 388.557547 220.910537 -10.127377 31.174444 16.299989 0.874110 31.882430 44.770601 21.586002 3.593416 ",
    "",
    "#center: \"row\" and \"column\", starting from 0 (C convention)",
    "",
    "229.581672 364.430465",
    "",
    "#affine parameters \"c\", \"d\", \"e\"",
    "",
    "1.000314 -0.000012 -0.000158",
    "",
    "#image size: \"height\" and \"width\"",
    "",
    "480 752",
    "",
};

// kFileLines with line `line` (1-based) replaced by `text`, joined with `eol`.
std::string file_with(int line = 0, const std::string& text = "", const std::string& eol = "\n") {
  std::string out;
  for (std::size_t i = 0; i < kFileLines.size(); ++i)
    out += (static_cast<int>(i) + 1 == line ? text : kFileLines[i]) + eol;
  return out;
}

// Angle between a C-frame ray and the optical axis (+z_C), rad.
double off_axis_rad(const Vec3& ray_C) { return std::acos(std::clamp(ray_C.normalized().z(), -1.0, 1.0)); }

// ---------------------------------------------------------------------------------------------
// Reading the file.

TEST(CameraModelFile, RealFileEqualsDefaultCamera) {
  if (!std::filesystem::exists(kRealFile))
    GTEST_SKIP() << "the real calibration is not here (" << kRealFile
                 << "); it lives in ../shared/data/uvdar-real, outside this repository";
  const OcamModel m = load_ocam_model(kRealFile);
  EXPECT_EQ(m, default_camera());  // Exact: the constants are the file's decimal text.
  EXPECT_EQ(m.ss.size(), 5u);
  EXPECT_EQ(m.invpol.size(), 10u);
  EXPECT_EQ(m.xc_row_px, 229.581672);  // "xc" is the row...
  EXPECT_EQ(m.yc_col_px, 364.430465);  // ...and "yc" the column.
  EXPECT_EQ(m.height_px, 480);
  EXPECT_EQ(m.width_px, 752);
}

TEST(CameraModelFile, InlineCopyParsesToTheDefaultCameraAlsoWithCrlfAndTabs) {
  ScratchDir dir;
  EXPECT_EQ(load_ocam_model(dir.write("lf.txt", file_with())), default_camera());
  EXPECT_EQ(load_ocam_model(dir.write("crlf.txt", file_with(0, "", "\r\n"))), default_camera());
  EXPECT_EQ(load_ocam_model(dir.write("tabs.txt", file_with(11, "\t229.581672\t364.430465\t"))), default_camera());
}

TEST(CameraModelFile, MissingFileAndDirectory) {
  ScratchDir dir;
  const std::string missing = (dir.path() / "nope.txt").string();
  EXPECT_EQ(error_of([&] { load_ocam_model(missing); }), missing + ":1:1: cannot open the file");
  const std::string d = dir.path().string();
  EXPECT_EQ(error_of([&] { load_ocam_model(d); }), d + ":1:1: cannot read the file: it is a directory");
}

TEST(CameraModelFile, NotANumberNamesTheCoefficientAndItsColumn) {
  ScratchDir dir;
  const std::string p = dir.write(
      "bad.txt", file_with(7, "10 388.557547 220.910537 -10.12x 31.174444 16.299989 0.874110 31.882430 44.770601 "
                              "21.586002 3.593416"));
  EXPECT_EQ(error_of([&] { load_ocam_model(p); }), p + ":7:26: expected a number for invpol[2], got '-10.12x'");

  const std::string q = dir.write("bad_affine.txt", file_with(15, "1.000314 nan -0.000158"));
  EXPECT_EQ(error_of([&] { load_ocam_model(q); }), q + ":15:10: expected a number for the affine parameter d, got 'nan'");
}

TEST(CameraModelFile, WrongCountsOfNumbers) {
  ScratchDir dir;
  const std::string few = dir.write("few.txt", file_with(3, "5 -2.595395e+02 0 1.626945e-03 -2.328091e-06"));
  EXPECT_EQ(error_of([&] { load_ocam_model(few); }), few + ":3:1: the ss line declares 5 coefficients but has 4");

  const std::string many = dir.write("many.txt", file_with(3, "4 -2.595395e+02 0 1.626945e-03 -2.328091e-06 1"));
  EXPECT_EQ(error_of([&] { load_ocam_model(many); }), many + ":3:46: the ss line declares 4 coefficients but has 5");

  const std::string count = dir.write("count.txt", file_with(3, "five -2.595395e+02"));
  EXPECT_EQ(error_of([&] { load_ocam_model(count); }),
            count + ":3:1: expected the number of ss coefficients as a whole number in [1, 64], got 'five'");

  const std::string centre = dir.write("centre.txt", file_with(11, "229.581672 364.430465 1"));
  EXPECT_EQ(error_of([&] { load_ocam_model(centre); }),
            centre + ":11:23: the centre line needs 2 numbers (\"xc(row) yc(column)\"), got 3");

  const std::string affine = dir.write("affine.txt", file_with(15, "1.000314 -0.000012"));
  EXPECT_EQ(error_of([&] { load_ocam_model(affine); }),
            affine + ":15:1: the affine line needs 3 numbers (\"c d e\"), got 2");

  const std::string size = dir.write("size.txt", file_with(19, "480.5 752"));
  EXPECT_EQ(error_of([&] { load_ocam_model(size); }),
            size + ":19:1: expected the image height as a whole number in [1, 65536], got '480.5'");
}

TEST(CameraModelFile, MissingAndExtraSections) {
  ScratchDir dir;
  // Without its last four lines the file stops after the affine line (16 lines, end at 17:1).
  std::string text;
  for (int i = 0; i < 16; ++i) text += kFileLines[static_cast<std::size_t>(i)] + "\n";
  const std::string p = dir.write("short.txt", text);
  EXPECT_EQ(error_of([&] { load_ocam_model(p); }),
            p + ":17:1: the file ends before the image size line (\"height width\")");

  const std::string empty = dir.write("empty.txt", "# nothing here\n");
  EXPECT_EQ(error_of([&] { load_ocam_model(empty); }),
            empty + ":2:1: the file ends before the ss line (\"N ss[0] .. ss[N-1]\")");

  const std::string extra = dir.write("extra.txt", file_with(20, "  1 2"));
  EXPECT_EQ(error_of([&] { load_ocam_model(extra); }),
            extra + ":20:3: unexpected line after the image size; an OCamCalib file ends with \"height width\"");
}

TEST(CameraModelFile, BrokenInvariants) {
  ScratchDir dir;
  const std::string sign = dir.write("sign.txt", file_with(3, "5 2.595395e+02 0 1.626945e-03 -2.328091e-06 6.601777e-09"));
  EXPECT_EQ(error_of([&] { load_ocam_model(sign); }),
            sign + ":3:3: ss[0] must be negative (rays into the scene have z < 0 in OCamCalib's frame), got "
                   "'2.595395e+02'");
  const std::string singular = dir.write("singular.txt", file_with(15, "1 1 1"));
  EXPECT_EQ(error_of([&] { load_ocam_model(singular); }),
            singular + ":15:1: the affine matrix [c d; e 1] is singular (c - d e = 0)");
}

// ---------------------------------------------------------------------------------------------
// cam2world / world2cam on the real calibration (default_camera(), equal to the file).

TEST(CameraModel, CentreIsTheOpticalAxis) {
  const OcamModel& m = default_camera();
  const Vec3 o = cam2world(m, m.xc_row_px, m.yc_col_px);
  EXPECT_NEAR((o - Vec3(0, 0, -1)).norm(), 0.0, 1e-12);  // O: into the scene is -z.
  const Vec3 c = ray_C(m, m.xc_row_px, m.yc_col_px);
  EXPECT_NEAR((c - Vec3(0, 0, 1)).norm(), 0.0, 1e-12);  // C: into the scene is +z.
  const Pixel p = world2cam(m, Vec3(0, 0, -3));
  EXPECT_EQ(p.row_px, m.xc_row_px);
  EXPECT_EQ(p.col_px, m.yc_col_px);
}

TEST(CameraModel, RoundTripWithin5HundredthsOfAPixelInsideTheImageCircle) {
  // Tolerance 0.05 px: invpol is a separate least-squares fit of the inverse of the ss mapping,
  // so world2cam(cam2world(p)) is not p exactly. Measured here: ~1e-3 px; 0.05 px keeps a margin
  // for another calibration file and is far below the ~1 px blob noise UVDAR ranging assumes.
  // The grid covers every pixel of the image (stride 4 px) within the 90-degree circle
  // rho = invpol(0), i.e. all rays up to the sensor plane.
  const OcamModel& m = default_camera();
  const double circle_px = m.invpol[0];
  double max_err_px = 0.0;
  int n = 0;
  for (int row = 0; row < m.height_px; row += 4)
    for (int col = 0; col < m.width_px; col += 4) {
      if (std::hypot(row - m.xc_row_px, col - m.yc_col_px) > circle_px) continue;
      const Pixel p = world2cam(m, cam2world(m, row, col));
      const double err = std::hypot(p.row_px - row, p.col_px - col);
      max_err_px = std::max(max_err_px, err);
      ++n;
      ASSERT_LT(err, 0.05) << "at row " << row << ", col " << col;
    }
  EXPECT_GT(n, 20000);
  RecordProperty("max_round_trip_error_px", std::to_string(max_err_px));
  std::printf("round trip: %d pixels within %.1f px of the centre, max error %.5f px\n", n, circle_px, max_err_px);
}

TEST(CameraModel, RoundTripFromRays) {
  // The other direction: a ray -> pixel -> ray, over off-axis angles 0..90 deg and all azimuths.
  const OcamModel& m = default_camera();
  double max_err_rad = 0.0;
  for (int a = 0; a <= 90; a += 5)
    for (int b = 0; b < 360; b += 15) {
      const Vec3 r_C(std::sin(a * kDeg) * std::cos(b * kDeg), std::sin(a * kDeg) * std::sin(b * kDeg), std::cos(a * kDeg));
      const Pixel p = project_C(m, r_C);
      const Vec3 back = ray_C(m, p.row_px, p.col_px);
      max_err_rad = std::max(max_err_rad, std::acos(std::clamp(back.dot(r_C), -1.0, 1.0)));
    }
  // 0.05 px at the local scale of ~4.4 px/deg near the axis is ~2e-4 rad; the fit does better.
  EXPECT_LT(max_err_rad, 2e-4);
}

TEST(CameraModel, EdgesAndCornersAreWideAngles) {
  const OcamModel& m = default_camera();
  const double w = m.width_px - 1, h = m.height_px - 1;
  const double left = off_axis_rad(ray_C(m, m.xc_row_px, 0)) / kDeg;
  const double right = off_axis_rad(ray_C(m, m.xc_row_px, w)) / kDeg;
  const double top = off_axis_rad(ray_C(m, 0, m.yc_col_px)) / kDeg;
  const double bottom = off_axis_rad(ray_C(m, h, m.yc_col_px)) / kDeg;
  const double corners[4] = {off_axis_rad(ray_C(m, 0, 0)) / kDeg, off_axis_rad(ray_C(m, 0, w)) / kDeg,
                             off_axis_rad(ray_C(m, h, 0)) / kDeg, off_axis_rad(ray_C(m, h, w)) / kDeg};
  std::printf("off-axis angles (deg): left %.2f right %.2f (horizontal FOV %.2f), top %.2f bottom %.2f "
              "(vertical %.2f), corners %.2f %.2f %.2f %.2f\n",
              left, right, left + right, top, bottom, top + bottom, corners[0], corners[1], corners[2], corners[3]);
  // A ~180-degree fisheye: both horizontal edges more than 80 deg off the axis.
  EXPECT_GT(left, 80.0);
  EXPECT_GT(right, 80.0);
  EXPECT_LT(left, 95.0);
  EXPECT_LT(right, 95.0);
  // The image is 480 rows high: the vertical edges see only ~50-60 deg.
  EXPECT_GT(top, 45.0);
  EXPECT_LT(top, 65.0);
  EXPECT_GT(bottom, 45.0);
  EXPECT_LT(bottom, 65.0);
  // The corners look behind the sensor plane (more than 90 deg off the axis).
  for (double c : corners) EXPECT_GT(c, 90.0);
  // The angle grows with the radius along a row (the mapping is monotonic over the whole width).
  double prev = -1.0;
  for (int col = static_cast<int>(m.yc_col_px) + 1; col < m.width_px; ++col) {
    const double a = off_axis_rad(ray_C(m, m.xc_row_px, col));
    ASSERT_GT(a, prev) << "at col " << col;
    prev = a;
  }
}

// ---------------------------------------------------------------------------------------------
// The C frame.

TEST(CameraModelFrame, RcoIsAProperRotationAndTheWrappersApplyIt) {
  const Mat3 R = R_CO();
  EXPECT_NEAR((R * R.transpose() - Mat3::Identity()).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(R.determinant(), 1.0);
  EXPECT_NEAR((R - R.transpose()).norm(), 0.0, 1e-15);
  const OcamModel& m = default_camera();
  for (const auto& [row, col] : {std::pair{10.0, 20.0}, std::pair{300.0, 700.0}, std::pair{229.0, 5.0}}) {
    EXPECT_NEAR((ray_C(m, row, col) - R * cam2world(m, row, col)).norm(), 0.0, 1e-15);
    const Vec3 r_C = ray_C(m, row, col);
    const Pixel a = project_C(m, r_C), b = world2cam(m, R.transpose() * r_C);
    EXPECT_DOUBLE_EQ(a.row_px, b.row_px);
    EXPECT_DOUBLE_EQ(a.col_px, b.col_px);
  }
}

TEST(CameraModelFrame, CAxesPointRightDownAndIntoTheScene) {
  const OcamModel& m = default_camera();
  // Right of the centre (larger column): +x_C; below it (larger row): +y_C; both into the scene.
  const Vec3 right = ray_C(m, m.xc_row_px, m.yc_col_px + 100);
  EXPECT_GT(right.x(), 0.3);
  EXPECT_NEAR(right.y(), 0.0, 1e-3);  // Only the tiny affine skew e, d.
  EXPECT_GT(right.z(), 0.0);
  const Vec3 down = ray_C(m, m.xc_row_px + 100, m.yc_col_px);
  EXPECT_GT(down.y(), 0.3);
  EXPECT_NEAR(down.x(), 0.0, 1e-3);
  EXPECT_GT(down.z(), 0.0);
  // And back: a ray up and to the left lands above and left of the centre.
  const Pixel p = project_C(m, Vec3(-1, -1, 2));
  EXPECT_LT(p.row_px, m.xc_row_px);
  EXPECT_LT(p.col_px, m.yc_col_px);
}

TEST(CameraModelFrame, WrappersRoundTripAndIgnoreTheRayLength) {
  const OcamModel& m = default_camera();
  double max_err_px = 0.0;
  for (int row = 0; row < m.height_px; row += 16)
    for (int col = 0; col < m.width_px; col += 16) {
      if (std::hypot(row - m.xc_row_px, col - m.yc_col_px) > m.invpol[0]) continue;
      const Vec3 r_C = ray_C(m, row, col);
      EXPECT_NEAR(r_C.norm(), 1.0, 1e-12);
      const Pixel p = project_C(m, 7.5 * r_C);  // Any positive length.
      max_err_px = std::max(max_err_px, std::hypot(p.row_px - row, p.col_px - col));
    }
  EXPECT_LT(max_err_px, 0.05);  // Same reason as the O-frame round trip.
}

}  // namespace
}  // namespace uvswarm::uvdar
