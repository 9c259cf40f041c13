// Test (and benchmark) harness: one UAV's whole flight loop at 100 Hz, split as the simulator and
// the agent will split it:
//   sim:     truth (RigidBodyState) -> sensor synthesis (IMU, AHRS every tick, GNSS at 10 Hz, optional
//            range finder every tick) -> FlightSensors
//   onboard: Estimator -> SO(3) controller (tracking a ControlReference) -> Autopilot -> throttles
//   sim:     Dynamics::step (4 RK4 sub-steps)
// The onboard half sees only FlightSensors and its own previous output (the desired acceleration).
// Also a jerk-limited point-to-point reference (SmoothStep) for the step test until the MPC feeds it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "uvswarm/flight/autopilot.hpp"
#include "uvswarm/flight/dynamics.hpp"
#include "uvswarm/flight/estimator.hpp"
#include "uvswarm/flight/sensor_models.hpp"
#include "uvswarm/flight/so3_controller.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::flight::test {

// Streams of the harness's noise (the simulator will take its own numbers in world/random.hpp).
inline constexpr std::uint64_t kStreamImu = 101, kStreamGnss = 102, kStreamRange = 103, kStreamAhrs = 104;

struct LoopOptions {
  bool noise = true;          ///< Sensor noise and biases (false: ideal sensors).
  bool range_finder = true;   ///< Carry the height range finder (z from it; else z from GNSS).
  std::uint64_t seed = 1;
  EstimatorParams estimator = {};
  GnssParams gnss = {};       ///< The GNSS model (when noise is on).
  RateControllerParams rate = {};
  So3Params so3 = So3Params::for_airframe(Airframe(f550()));  ///< Gains (mass and thrust: from the airframe).
  bool truth_as_estimate = false;  ///< Diagnostics: the controllers get the truth, not the estimate.
};

/// Sensor params with every error zeroed.
inline ImuParams ideal_imu() {
  ImuParams p;
  p.gyro_noise_density = p.gyro_bias_random_walk = p.gyro_turn_on_bias_sigma = 0.0;
  p.accel_noise_density = p.accel_bias_random_walk = p.accel_turn_on_bias_sigma = 0.0;
  return p;
}
inline GnssParams ideal_gnss() {
  GnssParams p;
  p.bias_sigma_horizontal_m = p.bias_sigma_vertical_m = p.noise_sigma_horizontal_m = p.noise_sigma_vertical_m = 0.0;
  return p;
}
inline RangeFinderParams ideal_range() {
  RangeFinderParams p;
  p.noise_sigma_m = p.outlier_probability = 0.0;
  return p;
}
inline AhrsParams ideal_ahrs() {
  AhrsParams p;
  p.tilt_sigma_rad = p.yaw_sigma_rad = 0.0;
  return p;
}

class ClosedLoop {
 public:
  static constexpr double kDt_s = 0.01;

  ClosedLoop(const AirframeParams& airframe, const Vec3& start_W, double yaw_rad, const LoopOptions& options = {})
      : airframe_(airframe),
        dynamics_(airframe_),
        imu_(options.noise ? ImuParams{} : ideal_imu()),
        gnss_(options.noise ? options.gnss : ideal_gnss()),
        range_(options.noise ? RangeFinderParams{} : ideal_range()),
        ahrs_(options.noise ? AhrsParams{} : ideal_ahrs()),
        estimator_(with_altitude_source(options.estimator, options.range_finder)),
        so3_(with_airframe(options.so3, airframe_)),
        autopilot_(airframe_, options.rate),
        options_(options),
        rng_imu_(options.seed, 0, kStreamImu),
        rng_gnss_(options.seed, 0, kStreamGnss),
        rng_range_(options.seed, 0, kStreamRange),
        rng_ahrs_(options.seed, 0, kStreamAhrs) {
    truth_ = start_W.z() > 0.0 ? dynamics_.hovering(start_W, yaw_rad) : dynamics_.resting(start_W, yaw_rad);
    imu_state_ = imu_.initial_state(rng_imu_);
    gnss_state_ = gnss_.initial_state(rng_gnss_);
    ahrs_state_ = ahrs_.initial_state(rng_ahrs_);
    throttle_ = MotorVector::Constant(airframe_.motor_count(), 0.0);
  }

  /// One 10 ms tick tracking `ref`.
  void step(const ControlReference& ref) {
    // sim: sensor synthesis from the truth.
    FlightSensors& s = sensors_;
    s.t_s = t_s_;
    s.imu = imu_.sample(dynamics_, truth_, t_s_, kDt_s, imu_state_, rng_imu_);
    s.attitude = ahrs_.sample(truth_, t_s_, kDt_s, ahrs_state_, rng_ahrs_);
    s.gnss_fresh = tick_ % 10 == 0;
    if (s.gnss_fresh) s.gnss = gnss_.sample(truth_, t_s_, tick_ == 0 ? 0.0 : 0.1, gnss_state_, rng_gnss_);
    s.range_fresh = options_.range_finder;
    if (s.range_fresh) s.range = range_.sample(truth_, t_s_, 0.0, rng_range_);

    // onboard: estimator -> SO(3) -> autopilot.
    estimator_.step(s, so3_out_.a_desired_W, estimator_state_);
    estimate_ = estimator_.estimate(estimator_state_);
    if (options_.truth_as_estimate) {
      estimate_.p_W = truth_.p_W;
      estimate_.v_W = truth_.v_W;
      estimate_.a_W = truth_.a_W;
      estimate_.R_WB = truth_.R_WB;
    }
    if (estimate_.valid) {
      so3_.step(ref, estimate_.p_W, estimate_.v_W, estimate_.R_WB, kDt_s, so3_state_, so3_out_);
      autopilot_.step(so3_out_.command, s.imu.gyro_B, kDt_s, autopilot_state_, autopilot_out_);
      throttle_ = autopilot_out_.mixer.throttle;
    }

    // sim: dynamics.
    dynamics_.step(truth_, throttle_, kDt_s);
    ++tick_;
    t_s_ = tick_ * kDt_s;
  }

  const RigidBodyState& truth() const { return truth_; }
  const FlightEstimate& estimate() const { return estimate_; }
  const EstimatorState& estimator_state() const { return estimator_state_; }
  const So3Output& so3_output() const { return so3_out_; }
  const AutopilotOutput& autopilot_output() const { return autopilot_out_; }
  const Dynamics& dynamics() const { return dynamics_; }
  const Airframe& airframe() const { return airframe_; }
  double t_s() const { return t_s_; }
  /// Where the estimator's frame puts the truth: truth + the GNSS bias (lateral; and vertical when
  /// z comes from GNSS, not from the range finder, which measures from the true ground).
  Vec3 truth_in_estimate_frame() const {
    Vec3 b = gnss_state_.bias_W;
    if (options_.range_finder) b.z() = 0.0;
    return truth_.p_W + b;
  }
  const GnssState& gnss_state() const { return gnss_state_; }
  const FlightSensors& sensors() const { return sensors_; }

 private:
  static So3Params with_airframe(So3Params p, const Airframe& a) {
    const So3Params own = So3Params::for_airframe(a);
    p.mass_kg = own.mass_kg;
    p.thrust_max_N = own.thrust_max_N;
    return p;
  }
  static EstimatorParams with_altitude_source(EstimatorParams p, bool range_finder) {
    p.altitude_from_range = range_finder;
    return p;
  }

  Airframe airframe_;
  Dynamics dynamics_;
  ImuModel imu_;
  GnssModel gnss_;
  RangeFinderModel range_;
  AhrsModel ahrs_;
  Estimator estimator_;
  So3Controller so3_;
  Autopilot autopilot_;
  LoopOptions options_;
  world::Rng rng_imu_, rng_gnss_, rng_range_, rng_ahrs_;

  RigidBodyState truth_;
  ImuState imu_state_;
  GnssState gnss_state_;
  AhrsState ahrs_state_;
  FlightSensors sensors_;
  EstimatorState estimator_state_;
  FlightEstimate estimate_;
  So3State so3_state_;
  So3Output so3_out_;
  AutopilotState autopilot_state_;
  AutopilotOutput autopilot_out_;
  MotorVector throttle_;
  long tick_ = 0;
  double t_s_ = 0.0;
};

/// A jerk- and snap-limited point-to-point reference along one axis (a stand-in for the MPC in the
/// step test, with the MPC's model: state [p, v, a, j], input snap). A cascade of first-order
/// loops: v_des from the braking curve sqrt(2 a_brake |e|) capped at v_max (a_brake = 0.6 a_max
/// leaves room for the ramps) and, near the target, at |e| / 1 s (the square root's slope is
/// unbounded at e = 0, which would make the cascade cycle around the target), a_des = (v_des - v)/0.3 s, j_des = (a_des - a)/0.1 s, snap =
/// (j_des - j)/0.03 s, each clamped to its limit; |v| <= v_max, |a| <= a_max, |j| <= j_max and
/// |snap| <= snap_max by construction. Integrated exactly with the snap held over the tick.
class SmoothStep {
 public:
  SmoothStep(double v_max, double a_max, double j_max, double snap_max)
      : v_max_(v_max), a_max_(a_max), j_max_(j_max), snap_max_(snap_max) {}
  void reset(double p) { p_ = p, v_ = 0.0, a_ = 0.0, j_ = 0.0; }
  void step(double target, double dt) {
    const double e = target - p_;
    const double v_des =
        std::copysign(std::min({v_max_, std::sqrt(2.0 * 0.6 * a_max_ * std::abs(e)), std::abs(e) / 1.0}), e);
    const double a_des = std::clamp((v_des - v_) / 0.3, -a_max_, a_max_);
    const double j_des = std::clamp((a_des - a_) / 0.1, -j_max_, j_max_);
    const double s = std::clamp((j_des - j_) / 0.03, -snap_max_, snap_max_);
    p_ += dt * (v_ + dt * (a_ / 2.0 + dt * (j_ / 6.0 + dt * s / 24.0)));
    v_ += dt * (a_ + dt * (j_ / 2.0 + dt * s / 6.0));
    a_ += dt * (j_ + dt * s / 2.0);
    j_ += dt * s;
    // Keep the bounds exact (the integration may overshoot a bound by O(dt²)).
    v_ = std::clamp(v_, -v_max_, v_max_);
    a_ = std::clamp(a_, -a_max_, a_max_);
  }
  double p() const { return p_; }
  double v() const { return v_; }
  double a() const { return a_; }
  double j() const { return j_; }

 private:
  double v_max_, a_max_, j_max_, snap_max_;
  double p_ = 0.0, v_ = 0.0, a_ = 0.0, j_ = 0.0;
};

}  // namespace uvswarm::flight::test
