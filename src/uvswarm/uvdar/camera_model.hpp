// The UVDAR camera's fisheye model: Scaramuzza's OCamCalib omnidirectional model, its text file,
// and the camera frame C the rest of the project uses.
//
// OCamCalib (Scaramuzza, Martinelli, Siegwart 2006) maps a pixel to a ray and back:
//   pixel (row, col) --undo affine + centre--> sensor point (u, v), rho = ||(u, v)||
//   cam2world:  ray_O ~ (u, v, ss(rho)),       ss(rho)     = ss[0] + ss[1] rho + ss[2] rho^2 + ...
//   world2cam:  theta = atan(z / ||(x, y)||),  rho = invpol(theta) = invpol[0] + invpol[1] theta + ...
//               (u, v) = rho (x, y) / ||(x, y)||, then the affine transform and the centre.
// The affine transform (sensor -> pixel) is  row = c u + d v + xc,  col = e u + v + yc.
// `invpol` is a separate least-squares fit of the inverse of the `ss` mapping, so the round trip
// world2cam(cam2world(p)) is close to p, not exact.
//
// Frames.
//   O  OCamCalib's camera frame, as its equations define it: x along increasing image rows (down),
//      y along increasing columns (right), z = x cross y, which points *out of* the scene, behind
//      the lens. With a calibration whose ss[0] < 0 (every OCamCalib fit; the UVDAR file has
//      ss[0] = -259.5) a ray into the scene has z_O < 0 and the optical axis is -z_O.
//   C  Our camera frame, the usual computer-vision one: x right (columns), y down (rows),
//      z along the optical axis into the scene. Origin at the lens' single viewpoint.
//   R_CO (v_C = R_CO v_O) swaps x and y and flips z:
//            | 0 1  0 |
//     R_CO = | 1 0  0 |   a proper rotation (det +1, 180 deg about (1, 1, 0)/sqrt 2), R_CO = R_OC.
//            | 0 0 -1 |
//   Use the *_C functions everywhere outside this module; cam2world/world2cam keep O so that they
//   can be compared with OCamCalib's own tools number for number.
//
// Units: pixels for image quantities (suffix _px), radians for angles; rays are unitless directions.
#pragma once

#include <string>
#include <vector>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::uvdar {

using geometry::Mat3;
using geometry::Vec3;

/// OCamCalib calibration of one camera (immutable model data; see the file comment for the equations).
/// Invariants (checked by load_ocam_model): ss and invpol non-empty, ss[0] < 0, every value finite,
/// c - d e != 0, height_px and width_px > 0.
struct OcamModel {
  std::vector<double> ss;      ///< cam2world polynomial ss(rho), ascending powers of rho [px]; ss[i] in px^(1-i). ss[1] is 0 by OCamCalib's construction.
  std::vector<double> invpol;  ///< world2cam polynomial rho(theta), ascending powers of theta [rad]; invpol[i] in px/rad^i.
  double xc_row_px = 0.0;      ///< Distortion centre, image row (the file's "xc"; rows from 0 at the top), px.
  double yc_col_px = 0.0;      ///< Distortion centre, image column (the file's "yc"; columns from 0 at the left), px.
  double c = 1.0;              ///< Affine sensor->pixel term: row gains c per u (unitless, ~1).
  double d = 0.0;              ///< Affine term: row gains d per v (unitless, ~0).
  double e = 0.0;              ///< Affine term: column gains e per u (unitless, ~0).
  int height_px = 0;           ///< Image height (number of rows), px.
  int width_px = 0;            ///< Image width (number of columns), px.

  bool operator==(const OcamModel&) const = default;
};

/// A point on the image, OCamCalib order: row first. Continuous coordinates; pixel (0, 0)'s centre
/// is at (0, 0) (OCamCalib's C convention, "starting from 0").
struct Pixel {
  double row_px;  ///< Row (down), px.
  double col_px;  ///< Column (right), px.
};

/// Reads a standard OCamCalib text file ("calib_results.txt"): '#' comment lines and blank lines
/// are skipped; the other lines are, in order, "N ss[0] .. ss[N-1]", "M invpol[0] .. invpol[M-1]",
/// "xc yc" (centre row, column), "c d e", "height width".
/// @throws world::InputError "path:line:col: message" for a file that cannot be opened, a missing
///         line, a wrong count of numbers, a token that is not a number, or a broken invariant.
OcamModel load_ocam_model(const std::string& path);

/// The UVDAR calibration (mvBlueFOX MLC200wG + Sunnex DSL215 fisheye, 752x480), the coefficients of
/// calib_results_bf_uv_fe.txt from the CTU-MRS uvdar_core repository, embedded so that the
/// project runs without the data directory.
const OcamModel& default_camera();

/// OCamCalib cam2world: the unit ray in frame O through the image point (row_px, col_px).
/// Defined for any point; meaningful inside the calibrated image circle.
Vec3 cam2world(const OcamModel& model, double row_px, double col_px);

/// OCamCalib world2cam: the image point of the direction `ray_O` (frame O, any non-zero length).
/// A ray along the axis (x = y = 0) maps to the centre. Rays beyond the calibrated field of view
/// extrapolate invpol; check the result against the image size.
Pixel world2cam(const OcamModel& model, const Vec3& ray_O);

/// Rotation from O to C: v_C = R_CO() * v_O (and, being symmetric and orthogonal, v_O = R_CO() * v_C).
Mat3 R_CO();

/// The unit ray in our camera frame C through the image point (row_px, col_px).
Vec3 ray_C(const OcamModel& model, double row_px, double col_px);

/// The image point of the direction `ray_C` (frame C, any non-zero length); see world2cam.
Pixel project_C(const OcamModel& model, const Vec3& ray_C);

}  // namespace uvswarm::uvdar
