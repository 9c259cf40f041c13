// Laser scans for the agent tests (obstacle_perception_test, onboard_test).
#pragma once

#include <cmath>
#include <limits>
#include <numbers>

#include "uvswarm/geometry/types.hpp"
#include "uvswarm/lidar/scan.hpp"

namespace uvswarm::agent::fixtures {

/// A level 1600-beam scan (RPLiDAR A3 header) of a circle of `radius_m` centred at c_H (exact ranges).
inline lidar::LaserScan scan_of_circle(double t_s, const geometry::Vec3& c_H, double radius_m) {
  constexpr double kPi = std::numbers::pi;
  lidar::LaserScan s;
  s.fresh = true;
  s.t_s = t_s;
  s.angle_min_rad = -kPi;
  s.angle_increment_rad = 2 * kPi / 1600;
  s.ranges_m.assign(1600, std::numeric_limits<float>::infinity());
  for (int k = 0; k < 1600; ++k) {
    const double a = s.angle_min_rad + k * s.angle_increment_rad;
    const double proj = c_H.x() * std::cos(a) + c_H.y() * std::sin(a);
    const double disc = proj * proj - (c_H.squaredNorm() - radius_m * radius_m);
    if (proj > 0 && disc >= 0) s.ranges_m[k] = static_cast<float>(proj - std::sqrt(disc));
  }
  return s;
}

}  // namespace uvswarm::agent::fixtures
