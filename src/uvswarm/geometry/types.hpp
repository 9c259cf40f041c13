// Small value types shared by every module: vectors, frames and yaw rotations.
//
// Frames (see docs/ARCHITECTURE.md): W is the world frame, ENU, z up. B is a UAV's
// body frame, FLU. Every relative observation a UAV makes is expressed in its own
// *heading frame* H: the frame with the body's origin, z along W's z and x along the
// body's heading (yaw). At the kinematic flight level the body never tilts, so H = B.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace uvswarm::geometry {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Rotation of a vector expressed in a frame yawed by `yaw_rad` about z into the
/// parent frame: v_W = RotZ(yaw) * v_H.
inline Vec3 rotate_yaw(double yaw_rad, const Vec3& v) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

/// The rotation matrix of rotate_yaw: RotZ(yaw).
inline Mat3 yaw_matrix(double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

/// Inverse of rotate_yaw: v_H = RotZ(yaw)^T * v_W.
inline Vec3 unrotate_yaw(double yaw_rad, const Vec3& v) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
}

/// Spherical coordinates of a relative position, as UVDAR measures it.
struct Spherical {
  double range_m;        ///< Euclidean distance, m (>= 0).
  double azimuth_rad;    ///< atan2(y, x) in the observer's frame, rad, (-pi, pi].
  double elevation_rad;  ///< asin(z / range), rad, [-pi/2, pi/2].
};

inline Spherical to_spherical(const Vec3& p) {
  const double r = p.norm();
  return {r, std::atan2(p.y(), p.x()), r > 0.0 ? std::asin(std::clamp(p.z() / r, -1.0, 1.0)) : 0.0};
}

inline Vec3 from_spherical(const Spherical& s) {
  const double ce = std::cos(s.elevation_rad);
  return {s.range_m * ce * std::cos(s.azimuth_rad), s.range_m * ce * std::sin(s.azimuth_rad),
          s.range_m * std::sin(s.elevation_rad)};
}

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a_rad) {
  a_rad = std::remainder(a_rad, 2.0 * M_PI);
  return a_rad <= -M_PI ? a_rad + 2.0 * M_PI : a_rad;
}

}  // namespace uvswarm::geometry
