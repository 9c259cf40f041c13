// One revolution of a 2D laser scanner (the RPLiDAR A3 of the paper's UAVs): what the laser driver
// hands the onboard software, and the laser's attitude in H (attitude_HL, tilt_of). Shared by the
// scanner model (sim) and the extraction (agent).
//
// Frames: the laser frame L has its origin at the UAV's body origin and is the body frame B (the
// scanner is mounted level on top: the scan plane is B's xy plane). Beam k points along
// (cos a_k, sin a_k, 0) in L with a_k = angle_min_rad + k * angle_increment_rad. R_HL = R_HB =
// Ry(pitch) * Rx(roll): the attitude of L in the heading frame H (identity at the kinematic level).
//
// Range values follow ROS REP 117: +inf = no return within range_max_m, -inf = a return nearer than
// range_min_m, NaN = an invalid measurement (dropout). Anything else is a distance in metres; a
// driver that writes other garbage (finite values outside [range_min, range_max]) is survived by the
// extraction and counted there.
#pragma once

#include <vector>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::lidar {

struct LaserScan {
  bool fresh = false;                ///< A new revolution arrived this tick.
  double t_s = 0.0;                  ///< Time of the revolution (taken as instantaneous), s.
  double angle_min_rad = 0.0;        ///< Azimuth of beam 0 in L, from x_L toward y_L, rad.
  double angle_increment_rad = 0.0;  ///< Azimuth step between consecutive beams, rad (> 0).
  double range_min_m = 0.15;         ///< Nearest valid return, m.
  double range_max_m = 14.0;         ///< Farthest valid return, m.
  double roll_rad = 0.0;             ///< Roll of L relative to H at t_s (from the IMU), rad.
  double pitch_rad = 0.0;            ///< Pitch of L relative to H at t_s, rad.
  std::vector<float> ranges_m;       ///< One range per beam, m (REP 117 specials, see above).
};

/// R_HL = Ry(pitch) Rx(roll): the laser's attitude in H.
geometry::Mat3 attitude_HL(double roll_rad, double pitch_rad);

/// The inverse of attitude_HL: roll and pitch of a rotation R_HL = Ry(pitch) Rx(roll) (a body's
/// attitude in its heading frame: yaw-free), rad. Pitch in [-pi/2, pi/2].
struct Tilt {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};
Tilt tilt_of(const geometry::Mat3& R_HL);

}  // namespace uvswarm::lidar
