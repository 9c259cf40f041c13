// The samples of one UAV's own flight sensors, as the flight controller's drivers hand them to the
// onboard software: IMU (accelerometer, gyroscope), GNSS fix, height range finder, and the attitude
// of the flight controller's AHRS; FlightSensors gathers one tick's. The models that synthesize them
// from the truth are the simulator's: sensor_models.hpp (target uvswarm_flight_sim, which the agent
// does not link).
#pragma once

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::flight {

using geometry::Mat3;
using geometry::Vec3;

/// One IMU sample.
struct ImuSample {
  double t_s = 0.0;                  ///< Sample time, s.
  Vec3 accel_B = Vec3::Zero();       ///< Specific force (what an accelerometer reads: 0 in free fall, +g z_B at rest), m/s², in B.
  Vec3 gyro_B = Vec3::Zero();        ///< Angular velocity of B relative to W, in B, rad/s.
};

struct GnssSample {
  double t_s = 0.0;            ///< Time of the fix, s.
  Vec3 p_W = Vec3::Zero();     ///< Measured position in W, m (truth + bias + noise).
};

struct RangeSample {
  double t_s = 0.0;      ///< Sample time, s.
  bool valid = false;    ///< A return was received.
  double range_m = 0.0;  ///< Distance along -z_B to the ground (when valid), m.
};

struct AttitudeSample {
  double t_s = 0.0;               ///< Sample time, s.
  Mat3 R_WB = Mat3::Identity();   ///< Estimated attitude (orthonormal), v_W = R_WB v_B.
};

/// Everything the flight stack's own sensors deliver in one tick (onboard input).
struct FlightSensors {
  double t_s = 0.0;              ///< Tick time, s.
  ImuSample imu;                 ///< Every tick.
  AttitudeSample attitude;       ///< Every tick (the AHRS).
  bool gnss_fresh = false;       ///< A new GNSS fix arrived this tick.
  GnssSample gnss;               ///< The latest fix (valid when gnss_fresh).
  bool range_fresh = false;      ///< A new range-finder sample arrived this tick.
  RangeSample range;             ///< The latest sample (valid when range_fresh and range.valid).
};

}  // namespace uvswarm::flight
