// Per-axis Kalman filters, AHRS attitude, gyro rates; see estimator.hpp.
#include "uvswarm/flight/estimator.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/flight/so3_controller.hpp"
#include "uvswarm/geometry/check.hpp"

namespace uvswarm::flight {

namespace {

// Median of the first `n` values of `buffer`.
double median(const double* buffer, int n) {
  double v[kMaxMedianWindow];
  std::copy(buffer, buffer + n, v);
  std::nth_element(v, v + n / 2, v + n);
  const double upper = v[n / 2];
  if (n % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v, v + n / 2));
}

}  // namespace

Estimator::Estimator(const EstimatorParams& params) : params_(params) {
  const EstimatorParams& p = params_;
  UVSWARM_CHECK(p.dt_s > 0.0 && p.input_lag_s > 0.0, "estimator: dt and the input lag must be positive");
  UVSWARM_CHECK(p.range_median_window >= 1 && p.range_median_window <= kMaxMedianWindow,
                "estimator: median window out of range");
  UVSWARM_CHECK(p.gnss_variance_m2 > 0.0 && p.range_variance_m2 > 0.0 && p.gnss_vertical_variance_m2 > 0.0 &&
                    p.accel_variance_m2ps4 > 0.0,
                "estimator: measurement variances must be positive");
  // Exact discretisation of p' = v, v' = a, a' = (u - a)/tau over dt.
  const double dt = p.dt_s, tau = p.input_lag_s;
  const double alpha = std::exp(-dt / tau);
  const double c1 = tau * (1.0 - alpha);      // ∫ e^(-t/tau) dt over [0, dt]
  const double c2 = tau * (dt - c1);          // ∫∫ of the same
  // The bias state b is a random walk, coupled to nothing in the prediction.
  A_ << 1.0, dt, c2, 0.0, 0.0, 1.0, c1, 0.0, 0.0, 0.0, alpha, 0.0, 0.0, 0.0, 0.0, 1.0;
  B_ << 0.5 * dt * dt - c2, dt - c1, 1.0 - alpha, 0.0;
  Q_.setZero();
  Q_.diagonal() << p.process_noise * dt, p.accel_bias_noise * dt;
}

// A freshly initialised axis: at the measurement, at rest; covariance: the measurement's variance
// on p, 1 on v and a, the bias's initial variance on b.
void Estimator::initialize(AxisFilter& f, double z, double variance) const {
  f.x << z, 0.0, 0.0, 0.0;
  f.P = Eigen::Matrix4d::Identity();
  f.P(0, 0) = variance;
  f.P(3, 3) = params_.accel_bias_initial_m2ps4;
  f.initialized = true;
  f.rejected_in_row = 0;
}

void Estimator::correct(AxisFilter& f, const Eigen::Vector4d& H, double z, double variance) const {
  // Scalar Kalman update.
  const Eigen::Vector4d PH = f.P * H;
  const double S = H.dot(PH) + variance;
  const Eigen::Vector4d K = PH / S;
  f.x += K * (z - H.dot(f.x));
  f.P -= K * PH.transpose();
  f.P = 0.5 * (f.P + f.P.transpose()).eval();
}

void Estimator::step(const FlightSensors& sensors, const Vec3& a_desired_W, EstimatorState& state) const {
  const EstimatorParams& p = params_;
  state.t_s = sensors.t_s;
  state.R_WB = sensors.attitude.R_WB;
  state.omega_B = sensors.imu.gyro_B;

  // Predict every initialised axis with the desired acceleration as input.
  for (int k = 0; k < 3; ++k) {
    AxisFilter& f = state.axis[k];
    if (!f.initialized) continue;
    f.x = A_ * f.x + B_ * a_desired_W[k];
    f.P = A_ * f.P * A_.transpose() + Q_;
  }

  // A gated position update: reject (and count) beyond the gate, re-initialise after too many.
  auto position_update = [&](AxisFilter& f, double z, double variance, double gate_m, long& rejected) {
    if (!f.initialized) {
      initialize(f, z, variance);
      return;
    }
    if (std::abs(z - f.x[0]) > gate_m) {
      ++rejected;
      if (++f.rejected_in_row >= p.reset_after_rejections) {
        initialize(f, z, variance);
        ++state.resets;
      }
      return;
    }
    f.rejected_in_row = 0;
    correct(f, Eigen::Vector4d(1.0, 0.0, 0.0, 0.0), z, variance);
  };

  // Range finder: tilt-compensated height through the median filter.
  const bool use_range = p.altitude_from_range && sensors.range_fresh && sensors.range.valid;
  if (use_range) {
    state.median_buffer[state.median_next] = sensors.range.range_m * state.R_WB(2, 2);
    state.median_next = (state.median_next + 1) % p.range_median_window;
    state.median_count = std::min(state.median_count + 1, p.range_median_window);
    position_update(state.axis[2], median(state.median_buffer, state.median_count), p.range_variance_m2,
                    p.range_gate_m, state.range_rejected);
  }

  // GNSS: x and y always; z when the range finder is not the altitude source.
  if (sensors.gnss_fresh) {
    position_update(state.axis[0], sensors.gnss.p_W.x(), p.gnss_variance_m2, p.gnss_gate_m, state.gnss_rejected);
    position_update(state.axis[1], sensors.gnss.p_W.y(), p.gnss_variance_m2, p.gnss_gate_m, state.gnss_rejected);
    if (!p.altitude_from_range)
      position_update(state.axis[2], sensors.gnss.p_W.z(), p.gnss_vertical_variance_m2, p.gnss_vertical_gate_m,
                      state.gnss_rejected);
  }

  // Optional: the accelerometer as a measurement of the acceleration plus its bias, in W.
  if (p.fuse_accelerometer) {
    const Vec3 a_W = state.R_WB * sensors.imu.accel_B - Vec3(0.0, 0.0, kGravity_mps2);
    const Eigen::Vector4d H(0.0, 0.0, 1.0, 1.0);
    for (int k = 0; k < 3; ++k)
      if (state.axis[k].initialized) correct(state.axis[k], H, a_W[k], p.accel_variance_m2ps4);
  }
}

FlightEstimate Estimator::estimate(const EstimatorState& state) const {
  FlightEstimate e;
  e.valid = state.axis[0].initialized && state.axis[1].initialized && state.axis[2].initialized;
  e.t_s = state.t_s;
  for (int k = 0; k < 3; ++k) {
    e.p_W[k] = state.axis[k].x[0];
    e.v_W[k] = state.axis[k].x[1];
    e.a_W[k] = state.axis[k].x[2];
  }
  e.R_WB = state.R_WB;
  e.omega_B = state.omega_B;
  e.yaw_rad = heading_of(state.R_WB);
  return e;
}

}  // namespace uvswarm::flight
