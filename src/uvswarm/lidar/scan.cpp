#include "uvswarm/lidar/scan.hpp"

#include <algorithm>
#include <cmath>

namespace uvswarm::lidar {

geometry::Mat3 attitude_HL(double roll_rad, double pitch_rad) {
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  geometry::Mat3 rx, ry;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  return ry * rx;
}

Tilt tilt_of(const geometry::Mat3& R_HL) {
  // Row 2 of Ry(p) Rx(r) is (-sin p, cos p sin r, cos p cos r).
  return {std::atan2(R_HL(2, 1), R_HL(2, 2)), std::asin(std::clamp(-R_HL(2, 0), -1.0, 1.0))};
}

}  // namespace uvswarm::lidar
