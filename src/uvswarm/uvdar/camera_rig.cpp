// Camera mounts and the own-body mask; see camera_rig.hpp (and ray_hits_airframe's comment there for
// the occlusion rule).
#include "uvswarm/uvdar/camera_rig.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uvswarm::uvdar {

namespace {

// Occlusions nearer to the lens than this are the lens' own housing, not the airframe, m.
constexpr double kMinHitDistance_m = 0.001;

// A pixel whose ray does not map back onto itself within this is outside the calibrated field, px.
constexpr double kRoundTripTolerance_px = 1.0;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The parameter interval [t0, t1] (t0 > t1 when empty) where o + t d lies inside the infinite
// vertical cylinder of radius r about z_B.
void cylinder_interval(const Vec3& o, const Vec3& d, double r, double& t0, double& t1) {
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = o.x() * d.x() + o.y() * d.y();  // half of the linear coefficient
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  if (a == 0.0) {  // Vertical ray: inside for every t, or never.
    t0 = c <= 0.0 ? -kInf : kInf;
    t1 = c <= 0.0 ? kInf : -kInf;
    return;
  }
  const double disc = b * b - a * c;
  if (disc < 0.0) {
    t0 = kInf;
    t1 = -kInf;
    return;
  }
  const double s = std::sqrt(disc);
  t0 = (-b - s) / a;
  t1 = (-b + s) / a;
}

// The parameter interval where o + t d lies inside the slab |z| <= h.
void slab_interval(const Vec3& o, const Vec3& d, double h, double& t0, double& t1) {
  if (d.z() == 0.0) {
    const bool inside = std::abs(o.z()) <= h;
    t0 = inside ? -kInf : kInf;
    t1 = inside ? kInf : -kInf;
    return;
  }
  const double ta = (-h - o.z()) / d.z(), tb = (h - o.z()) / d.z();
  t0 = std::min(ta, tb);
  t1 = std::max(ta, tb);
}

}  // namespace

std::vector<CameraMount> default_camera_mounts() {
  // Columns of R_BC are x_C, y_C, z_C expressed in B (camera_rig.hpp).
  CameraMount left;
  left.name = "left";
  left.R_BC.col(0) = Vec3::UnitX();   // x_C = +x_B (image right is forward)
  left.R_BC.col(1) = -Vec3::UnitZ();  // y_C = -z_B (image down is down)
  left.R_BC.col(2) = Vec3::UnitY();   // z_C = +y_B (looks left)
  left.t_BC_m = Vec3(0.0, 0.14, -0.02);

  CameraMount right;
  right.name = "right";
  right.R_BC.col(0) = -Vec3::UnitX();  // x_C = -x_B (image right is backward)
  right.R_BC.col(1) = -Vec3::UnitZ();  // y_C = -z_B
  right.R_BC.col(2) = -Vec3::UnitY();  // z_C = -y_B (looks right)
  right.t_BC_m = Vec3(0.0, -0.14, -0.02);
  return {left, right};
}

std::vector<CameraMount> three_camera_mounts() {
  auto yawed = [](const CameraMount& m, double yaw_rad) {
    CameraMount r = m;
    Mat3 Rz;
    Rz << std::cos(yaw_rad), -std::sin(yaw_rad), 0, std::sin(yaw_rad), std::cos(yaw_rad), 0, 0, 0, 1;
    r.R_BC = Rz * m.R_BC;
    r.t_BC_m = Rz * m.t_BC_m;
    return r;
  };
  const auto pair = default_camera_mounts();
  constexpr double kForward = 5.0 * 3.14159265358979323846 / 180.0;
  CameraMount back = yawed(pair[0], 3.14159265358979323846 / 2.0);  // left turned to look along -x_B
  back.name = "back";
  return {yawed(pair[0], -kForward), yawed(pair[1], kForward), back};
}

std::vector<CameraMount> camera_rig(const std::string& name) {
  if (name == "paper") return default_camera_mounts();
  if (name == "three") return three_camera_mounts();
  throw std::invalid_argument("unknown camera rig '" + name + "' (paper, three)");
}

bool ray_hits_airframe(const Vec3& t_BC_m, const Vec3& d_B, const AirframeShape& frame) {
  // Propellers: thin disks in the plane z = prop_height_m.
  if (frame.props > 0 && d_B.z() != 0.0) {
    const double t = (frame.prop_height_m - t_BC_m.z()) / d_B.z();
    if (t > kMinHitDistance_m) {
      const Vec3 q = t_BC_m + t * d_B;
      for (int k = 0; k < frame.props; ++k) {
        const double a = (45.0 + 360.0 * k / frame.props) * 3.14159265358979323846 / 180.0;
        const double dx = q.x() - frame.arm_radius_m * std::cos(a), dy = q.y() - frame.arm_radius_m * std::sin(a);
        if (dx * dx + dy * dy <= frame.prop_radius_m * frame.prop_radius_m) return true;
      }
    }
  }
  const double R = frame.radius_m, h = frame.half_height_m;
  const Vec3& o = t_BC_m;
  double c0, c1, s0, s1;
  cylinder_interval(o, d_B, R, c0, c1);
  slab_interval(o, d_B, h, s0, s1);

  const bool lens_inside = o.x() * o.x() + o.y() * o.y() < R * R && std::abs(o.z()) <= h;
  if (!lens_inside) {
    // A lens outside the disk: hit when the ray runs through the disk's volume beyond the housing.
    const double enter = std::max({c0, s0, kMinHitDistance_m}), leave = std::min(c1, s1);
    return enter < leave;
  }

  // A lens inside the body's envelope (a custom mount; the default ones sit on the rim, outside).
  // Where the ray leaves the envelope decides:
  //  - through the near face (the one on the lens' side of the centre plane): free, the lens looks
  //    out over the airframe;
  //  - through the far face: it crossed the whole airframe (body, arm roots, landing gear): hit;
  //  - through the rim: free when it heads outward (it only grazes the thin layer of arms and
  //    propellers edge-on), hit when it heads inward (it crosses the airframe toward the body).
  const double t_rim = c1, t_face = s1;
  if (t_face <= t_rim) {
    if (t_face < kMinHitDistance_m) return false;
    const bool leaves_top = d_B.z() > 0.0;
    const bool near_face_is_top = o.z() >= 0.0;
    return leaves_top != near_face_is_top;
  }
  return o.x() * d_B.x() + o.y() * d_B.y() < 0.0;
}

std::vector<std::uint8_t> own_body_mask(const OcamModel& model, const CameraMount& mount, const AirframeShape& frame) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(model.width_px) * static_cast<std::size_t>(model.height_px), 0);
  for (int row = 0; row < model.height_px; ++row)
    for (int col = 0; col < model.width_px; ++col) {
      const Vec3 r_C = ray_C(model, row, col);
      // Outside the calibrated field (the fisheye's dead corners) the model does not invert.
      const Pixel back = project_C(model, r_C);
      if (!(std::hypot(back.row_px - row, back.col_px - col) <= kRoundTripTolerance_px)) continue;
      const Vec3 d_B = mount.R_BC * r_C;
      if (!ray_hits_airframe(mount.t_BC_m, d_B, frame))
        mask[static_cast<std::size_t>(row) * static_cast<std::size_t>(model.width_px) + static_cast<std::size_t>(col)] = 255;
    }
  return mask;
}

}  // namespace uvswarm::uvdar
