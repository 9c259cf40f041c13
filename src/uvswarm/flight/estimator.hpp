// Onboard state estimation from the UAV's own sensors (REFERENCE §3, as the CTU-MRS system does it):
// per-axis linear Kalman filters for the translation, the AHRS for the attitude, the gyro for the
// body rates. Input: FlightSensors (sensors.hpp) and the SO(3) controller's desired acceleration.
//
// Translation: one filter per axis (x, y, z), state [p, v, a] in W, the controller's desired
// acceleration u as input through a first-order lag (tau_u = 0.1 s):
//   p' = v,  v' = a,  a' = (u - a)/tau_u,
// discretised exactly for the tick dt (alpha = e^(-dt/tau_u)):
//   A = [[1, dt, tau (dt - tau (1 - alpha))], [0, 1, tau (1 - alpha)], [0, 0, alpha]],
//   B = [dt²/2 - tau (dt - tau (1 - alpha)), dt - tau (1 - alpha), 1 - alpha],
// process noise Q = diag(0.1, 1, 1) dt. Position corrections (scalar, H = [1 0 0 0]):
// - lateral (x, y): GNSS position, R = 0.01 m², innovation gate 1 m;
// - altitude (z): the height from the range finder, range · (R_WB)_zz (tilt-compensated), through a
//   median filter (the last 5 returns), R = 0.1 m², gate 2 m; without a range finder (or when
//   `altitude_from_range` is false), the GNSS altitude with R = 0.04 m² and a 2 m gate (ours).
// A measurement outside its gate is rejected and counted; after `reset_after_rejections` rejections
// in a row (1 s of GNSS) the axis is re-initialised at the measurement (a filter that has lost its
// fix would otherwise gate the truth out for ever).
// Accelerometer (on by default, `fuse_accelerometer`; docs/flight.md has the measured effect): the
// specific force rotated to W with the AHRS attitude, R_WB f_B - g e3, as a measurement of a + b
// (H = [0 0 1 1], R = 0.01 (m/s²)², every step), where b is a fourth state per axis, the
// accelerometer's bias in W (plus the AHRS's tilt error times g), a random walk with intensity
// accel_bias_noise; b is observable because GNSS/range pin the position's second derivative.
// Without it the filter is exactly the three-state one of REFERENCE §3 (b stays 0, coupled to
// nothing).
//
// Attitude: the AHRS sample (the flight controller's estimate, sensors.hpp) as is; body rates: the
// gyro as is (bias included). We do not run an attitude filter onboard: MRS takes the Pixhawk's
// attitude as given, and without a magnetometer model a gyro/accelerometer complementary filter
// could not hold the heading. The AHRS model's errors stand for the Pixhawk's.
//
// Everything before the first GNSS fix (or, for z from the range finder, the first valid range) is
// unknown: estimate().valid is false until then.
#pragma once

#include <Eigen/Core>

#include "uvswarm/flight/sensors.hpp"

namespace uvswarm::flight {

struct EstimatorParams {
  double dt_s = 0.01;                    ///< Step (100 Hz), s.
  double input_lag_s = 0.1;              ///< tau_u of the desired acceleration, s.
  Vec3 process_noise = {0.1, 1.0, 1.0};  ///< Q = diag(this) * dt for [p, v, a] (m², m²/s², m²/s⁴ per s).
  double gnss_variance_m2 = 0.01;        ///< R of a lateral GNSS position, m².
  double gnss_gate_m = 1.0;              ///< Lateral innovation gate, m.
  double gnss_vertical_variance_m2 = 0.04;  ///< R of the GNSS altitude (without range finder), m².
  double gnss_vertical_gate_m = 2.0;     ///< Its gate, m.
  bool altitude_from_range = true;       ///< Use the range finder for z when it delivers.
  double range_variance_m2 = 0.1;        ///< R of the range-finder height, m².
  double range_gate_m = 2.0;             ///< Its gate, m.
  int range_median_window = 5;           ///< Returns in the median filter (1..kMaxMedianWindow).
  int reset_after_rejections = 10;       ///< Consecutive rejections that re-initialise an axis.
  bool fuse_accelerometer = true;        ///< Also correct a (+ its bias state) with the accelerometer.
  double accel_variance_m2ps4 = 0.01;    ///< Its R, (m/s²)² (white noise 0.04 m/s² per 100 Hz sample + vibration).
  double accel_bias_noise = 1e-4;        ///< Q of the bias state per s, (m/s²)²/s.
  double accel_bias_initial_m2ps4 = 0.05;  ///< Initial variance of the bias state, (m/s²)².
};

inline constexpr int kMaxMedianWindow = 15;

/// One axis: state [p, v, a, b] and its covariance (b: accelerometer bias, used only when fusing it).
struct AxisFilter {
  Eigen::Vector4d x = Eigen::Vector4d::Zero();   ///< [p (m), v (m/s), a (m/s²), b (m/s²)] in W.
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();  ///< Covariance.
  bool initialized = false;                      ///< Has had its first measurement.
  int rejected_in_row = 0;                       ///< Consecutive gated-out measurements.
};

/// The estimator's memory (owned by the caller).
struct EstimatorState {
  double t_s = 0.0;                       ///< Time of the last step, s.
  AxisFilter axis[3];                     ///< x, y, z.
  Mat3 R_WB = Mat3::Identity();           ///< Latest AHRS attitude.
  Vec3 omega_B = Vec3::Zero();            ///< Latest gyro rates, rad/s.
  double median_buffer[kMaxMedianWindow] = {};  ///< Recent range-finder heights, m (ring).
  int median_count = 0;                   ///< Valid entries in median_buffer.
  int median_next = 0;                    ///< Next slot to write.
  long gnss_rejected = 0;                 ///< GNSS fixes gated out (any axis), count.
  long range_rejected = 0;                ///< Range heights gated out, count.
  long resets = 0;                        ///< Axis re-initialisations after rejections, count.
};

/// What the onboard software knows of its own state (OwnState-like, plus what the controllers need).
struct FlightEstimate {
  bool valid = false;            ///< Position and velocity are initialised.
  double t_s = 0.0;              ///< Time, s.
  Vec3 p_W = Vec3::Zero();       ///< Position in W, m.
  Vec3 v_W = Vec3::Zero();       ///< Velocity in W, m/s.
  Vec3 a_W = Vec3::Zero();       ///< Acceleration in W, m/s².
  Mat3 R_WB = Mat3::Identity();  ///< Attitude (from the AHRS).
  Vec3 omega_B = Vec3::Zero();   ///< Body rates (from the gyro), rad/s.
  double yaw_rad = 0.0;          ///< Heading of R_WB (heading_of), rad.
};

class Estimator {
 public:
  explicit Estimator(const EstimatorParams& params = {});
  const EstimatorParams& params() const { return params_; }

  /// One step: predict every axis with `a_desired_W` (the SO(3) controller's desired acceleration
  /// from the previous step; zero before the first), then correct with the samples that are fresh in
  /// `sensors`. No allocation.
  void step(const FlightSensors& sensors, const Vec3& a_desired_W, EstimatorState& state) const;

  FlightEstimate estimate(const EstimatorState& state) const;

 private:
  void correct(AxisFilter& f, const Eigen::Vector4d& H, double z, double variance) const;
  void initialize(AxisFilter& f, double z, double variance) const;
  EstimatorParams params_;
  Eigen::Matrix4d A_;
  Eigen::Vector4d B_;
  Eigen::Matrix4d Q_;
};

}  // namespace uvswarm::flight
