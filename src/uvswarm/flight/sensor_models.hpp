// Sensor models of one UAV's own sensors: IMU (accelerometer, gyroscope), GNSS, height range
// finder, and the attitude of the flight controller's AHRS. The simulator synthesizes the samples
// (sensors.hpp) from the truth (RigidBodyState); onboard code sees only the sample structs. Target
// uvswarm_flight_sim, which the agent does not link.
//
// Each model is const after construction; its memory (biases) is in a state struct the caller
// owns, and its randomness comes from a world::Rng stream the caller owns (one per agent and purpose,
// so results do not depend on the stepping order). Every sample draws the same count of random
// numbers whether it is valid or not, so one dropped sample never shifts later ones.
//
// Noise values and where they come from (defaults of the *Params structs):
// - IMU: the ADIS16448 defaults of Gazebo's IMU plugin (rotors_simulator, also PX4 SITL): twice the
//   datasheet values. Gyro white noise 2 x 35 deg/h/sqrt(Hz) = 3.39e-4 rad/s/sqrt(Hz), bias random
//   walk 2 x 4 deg/h/sqrt(s) = 3.88e-5 rad/s²/sqrt(Hz) with a 1000 s correlation time, turn-on bias
//   sigma 0.5 deg/s = 8.7e-3 rad/s; accelerometer white noise 2 x 2e-3 = 4.0e-3 m/s²/sqrt(Hz), bias
//   random walk 2 x 3e-3 = 6.0e-3 m/s³/sqrt(Hz) with a 300 s correlation time, turn-on bias sigma
//   20 mg = 0.196 m/s². Discrete white-noise sigma = density / sqrt(dt). Biases: Gauss–Markov
//   processes driven by the random walk (stationary sigma = random walk x sqrt(T/2)), started at a
//   turn-on draw.
// - GNSS (10 Hz): REFERENCE §3 asks for a slowly varying bias plus white noise with metres-level
//   absolute error ("several metres absolute but smooth"); the paper (citing van Diggelen 2015) says
//   up to 5 m. Ours: per axis, the bias is a first-order Gauss–Markov process x (time constant 300 s)
//   seen through a first-order low-pass (time constant 30 s): b' = (x - b)/30 s. The low-pass makes
//   the bias smooth (a plain Gauss–Markov process has Brownian increments, 4 cm per 0.1 s at these
//   values, which a receiver's fix does not show); the bias drifts at about 1.6 cm/s (1 sigma) and
//   its stationary sigma is 1.5 m horizontal, 3.0 m vertical (a u-blox M8-class receiver: 2.5 m CEP
//   horizontal ~ 2.1 m per-axis sigma; vertical error about twice the horizontal). White noise:
//   sigma 0.03 m horizontal, 0.06 m vertical (a fix-to-fix jitter of a few cm at 10 Hz; the
//   estimator's R = 0.01 m² of REFERENCE §3 is an upper bound of it: see docs/flight.md for the
//   loop with 0.1 m). The bias starts from its stationary distribution.
// - Range finder (optional, down-looking along -z_B): Garmin LIDAR-Lite v3 class (the MRS UAVs
//   carry one): sigma 0.025 m ("±2.5 cm at > 1 m"), up to 40 m; ours: outliers with probability 1 %
//   uniform in [min, max] (tests the estimator's median filter and gate), no return beyond 40 m or
//   when tilted more than 30 deg. The datasheet's 5 cm blind zone is not modelled (min 0 m): the
//   dynamics put the body's centre on the ground plane when landed, so a landed UAV reads ~0 m (a
//   draw below 0 is no return) and its estimator can start before take-off.
// - AHRS attitude: the flight controller's own estimator (MRS takes the Pixhawk's attitude as given;
//   we do not model a magnetometer or run an attitude filter onboard: see docs/flight.md). Ours:
//   truth rotated by a small error rotation exp([delta]x), delta a first-order Gauss–Markov vector
//   in B with stationary sigma 0.3 deg (roll, pitch) and 1.5 deg (yaw), time constants 20 s and
//   120 s: typical of a Pixhawk-class EKF with a magnetometer in hover (PX4 reports sub-degree tilt
//   and a few degrees of heading error).
#pragma once

#include "uvswarm/flight/dynamics.hpp"
#include "uvswarm/flight/sensors.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::flight {

// ---- IMU ------------------------------------------------------------------------------------------

struct ImuParams {
  double gyro_noise_density = 3.3937e-4;     ///< White noise, rad/s/sqrt(Hz).
  double gyro_bias_random_walk = 3.8785e-5;  ///< Bias driving noise, rad/s²/sqrt(Hz).
  double gyro_bias_time_s = 1000.0;          ///< Bias correlation time, s.
  double gyro_turn_on_bias_sigma = 8.7266e-3;  ///< Initial bias sigma per axis, rad/s.
  double accel_noise_density = 4.0e-3;       ///< White noise, m/s²/sqrt(Hz).
  double accel_bias_random_walk = 6.0e-3;    ///< Bias driving noise, m/s³/sqrt(Hz).
  double accel_bias_time_s = 300.0;          ///< Bias correlation time, s.
  double accel_turn_on_bias_sigma = 0.196;   ///< Initial bias sigma per axis, m/s².
};

struct ImuState {
  Vec3 gyro_bias_B = Vec3::Zero();   ///< Current gyro bias, rad/s, in B.
  Vec3 accel_bias_B = Vec3::Zero();  ///< Current accelerometer bias, m/s², in B.
};

class ImuModel {
 public:
  explicit ImuModel(const ImuParams& params = {}) : params_(params) {}
  const ImuParams& params() const { return params_; }
  /// Turn-on biases drawn from the params' sigmas.
  ImuState initial_state(world::Rng& rng) const;
  /// The sample at t_s from the truth `s` (its a_W from the last dynamics step), `dt_s` after the
  /// previous one (> 0: the white-noise bandwidth and the bias propagation). Draws 12 normals.
  ImuSample sample(const Dynamics& dynamics, const RigidBodyState& s, double t_s, double dt_s, ImuState& state,
                   world::Rng& rng) const;

 private:
  ImuParams params_;
};

// ---- GNSS -----------------------------------------------------------------------------------------

struct GnssParams {
  double rate_hz = 10.0;                    ///< Sample rate (the simulator schedules it), Hz.
  double bias_sigma_horizontal_m = 1.5;     ///< Stationary sigma of the bias per horizontal axis, m.
  double bias_sigma_vertical_m = 3.0;       ///< Stationary sigma of the vertical bias, m.
  double bias_time_s = 300.0;               ///< Gauss–Markov time constant of the bias's driver x, s.
  double bias_smoothing_s = 30.0;           ///< Time constant of the low-pass from x to the bias, s (> 0).
  double noise_sigma_horizontal_m = 0.03;   ///< White noise per horizontal axis, m.
  double noise_sigma_vertical_m = 0.06;     ///< White vertical noise, m.
};

struct GnssState {
  Vec3 bias_W = Vec3::Zero();    ///< Current bias in W, m.
  Vec3 driver_W = Vec3::Zero();  ///< The Gauss–Markov process x behind the bias, m.
};

class GnssModel {
 public:
  explicit GnssModel(const GnssParams& params = {}) : params_(params) {}
  const GnssParams& params() const { return params_; }
  /// The bias and its driver drawn from their stationary joint distribution. Draws 6 normals.
  GnssState initial_state(world::Rng& rng) const;
  /// The fix at t_s, `dt_s` (>= 0, << bias_smoothing_s) after the previous one. Draws 6 normals.
  GnssSample sample(const RigidBodyState& s, double t_s, double dt_s, GnssState& state, world::Rng& rng) const;

 private:
  GnssParams params_;
};

// ---- Range finder --------------------------------------------------------------------------------

struct RangeFinderParams {
  double noise_sigma_m = 0.025;      ///< White noise, m.
  double min_range_m = 0.0;          ///< Shortest valid return, m.
  double max_range_m = 40.0;         ///< Longest valid return, m.
  double max_tilt_rad = 0.5235987755982988;  ///< No return when z_B is tilted more than this from vertical, rad.
  double outlier_probability = 0.01; ///< Probability of a spurious return uniform in [min, max].
};

class RangeFinderModel {
 public:
  explicit RangeFinderModel(const RangeFinderParams& params = {}) : params_(params) {}
  const RangeFinderParams& params() const { return params_; }
  /// The return over flat ground at `ground_z_m`. Draws 3 numbers (1 normal, 2 uniforms).
  RangeSample sample(const RigidBodyState& s, double t_s, double ground_z_m, world::Rng& rng) const;

 private:
  RangeFinderParams params_;
};

// ---- AHRS attitude --------------------------------------------------------------------------------

struct AhrsParams {
  double tilt_sigma_rad = 5.2360e-3;   ///< Stationary roll/pitch error sigma (0.3 deg), rad.
  double yaw_sigma_rad = 2.6180e-2;    ///< Stationary yaw error sigma (1.5 deg), rad.
  double tilt_time_s = 20.0;           ///< Time constant of the tilt error, s.
  double yaw_time_s = 120.0;           ///< Time constant of the yaw error, s.
};

struct AhrsState {
  Vec3 error_B = Vec3::Zero();  ///< Rotation vector of the error, in B, rad (R_meas = R exp([error]x)).
};

class AhrsModel {
 public:
  explicit AhrsModel(const AhrsParams& params = {}) : params_(params) {}
  const AhrsParams& params() const { return params_; }
  AhrsState initial_state(world::Rng& rng) const;
  /// The attitude at t_s, `dt_s` (>= 0) after the previous one. Draws 3 normals.
  AttitudeSample sample(const RigidBodyState& s, double t_s, double dt_s, AhrsState& state, world::Rng& rng) const;

 private:
  AhrsParams params_;
};

/// exp([w]x): the rotation by |w| rad about w/|w| (Rodrigues).
Mat3 rotation_from_vector(const Vec3& w);

}  // namespace uvswarm::flight
