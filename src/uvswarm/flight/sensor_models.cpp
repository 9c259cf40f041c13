// Sensor models; see sensor_models.hpp for the noise values and their sources.
#include "uvswarm/flight/sensor_models.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::flight {

namespace {

Vec3 normal3(world::Rng& rng) {
  const double x = rng.normal(), y = rng.normal(), z = rng.normal();
  return {x, y, z};
}

// Exact discretisation of a first-order Gauss–Markov process with stationary sigma and time
// constant T over dt: b <- b phi + sigma sqrt(1 - phi²) n, phi = e^(-dt/T).
double gauss_markov(double b, double sigma, double time_s, double dt_s, double n) {
  const double phi = std::exp(-dt_s / time_s);
  return b * phi + sigma * std::sqrt(std::max(0.0, 1.0 - phi * phi)) * n;
}

}  // namespace

Mat3 rotation_from_vector(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Mat3::Identity() + skew(w);
  const Mat3 K = skew(w / angle);
  return Mat3::Identity() + std::sin(angle) * K + (1.0 - std::cos(angle)) * K * K;
}

// ---- IMU ------------------------------------------------------------------------------------------

ImuState ImuModel::initial_state(world::Rng& rng) const {
  ImuState s;
  s.gyro_bias_B = params_.gyro_turn_on_bias_sigma * normal3(rng);
  s.accel_bias_B = params_.accel_turn_on_bias_sigma * normal3(rng);
  return s;
}

ImuSample ImuModel::sample(const Dynamics& dynamics, const RigidBodyState& s, double t_s, double dt_s,
                           ImuState& state, world::Rng& rng) const {
  UVSWARM_CHECK(dt_s > 0.0, "imu: dt must be positive");
  const ImuParams& p = params_;
  // Biases: Gauss–Markov with the random-walk density as driving noise; its stationary sigma is
  // density sqrt(T/2).
  const Vec3 n_gb = normal3(rng), n_ab = normal3(rng), n_g = normal3(rng), n_a = normal3(rng);
  const double gyro_bias_sigma = p.gyro_bias_random_walk * std::sqrt(0.5 * p.gyro_bias_time_s);
  const double accel_bias_sigma = p.accel_bias_random_walk * std::sqrt(0.5 * p.accel_bias_time_s);
  for (int k = 0; k < 3; ++k) {
    state.gyro_bias_B[k] = gauss_markov(state.gyro_bias_B[k], gyro_bias_sigma, p.gyro_bias_time_s, dt_s, n_gb[k]);
    state.accel_bias_B[k] =
        gauss_markov(state.accel_bias_B[k], accel_bias_sigma, p.accel_bias_time_s, dt_s, n_ab[k]);
  }
  const double root_rate = 1.0 / std::sqrt(dt_s);
  ImuSample out;
  out.t_s = t_s;
  out.gyro_B = s.omega_B + state.gyro_bias_B + p.gyro_noise_density * root_rate * n_g;
  out.accel_B = dynamics.specific_force_B(s) + state.accel_bias_B + p.accel_noise_density * root_rate * n_a;
  return out;
}

// ---- GNSS -----------------------------------------------------------------------------------------

// The driver x has sigma_x = sigma sqrt((T + S)/T) so that the low-passed b has sigma (T: the
// driver's time constant, S: the low-pass's). Stationary: var(b) = cov(x, b) = sigma², so
// b = sigma n1, x = b + sqrt(sigma_x² - sigma²) n2.
GnssState GnssModel::initial_state(world::Rng& rng) const {
  const GnssParams& p = params_;
  const Vec3 n1 = normal3(rng), n2 = normal3(rng);
  const Vec3 sigma(p.bias_sigma_horizontal_m, p.bias_sigma_horizontal_m, p.bias_sigma_vertical_m);
  const double excess = std::sqrt(p.bias_smoothing_s / p.bias_time_s);  // sqrt(sigma_x² - sigma²) / sigma
  GnssState s;
  s.bias_W = sigma.cwiseProduct(n1);
  s.driver_W = s.bias_W + excess * sigma.cwiseProduct(n2);
  return s;
}

GnssSample GnssModel::sample(const RigidBodyState& s, double t_s, double dt_s, GnssState& state,
                             world::Rng& rng) const {
  const GnssParams& p = params_;
  const Vec3 n_b = normal3(rng), n_w = normal3(rng);
  const Vec3 sigma(p.bias_sigma_horizontal_m, p.bias_sigma_horizontal_m, p.bias_sigma_vertical_m);
  const Vec3 sigma_w(p.noise_sigma_horizontal_m, p.noise_sigma_horizontal_m, p.noise_sigma_vertical_m);
  const double driver_scale = std::sqrt((p.bias_time_s + p.bias_smoothing_s) / p.bias_time_s);
  const double smooth = std::exp(-dt_s / p.bias_smoothing_s);
  for (int k = 0; k < 3; ++k) {
    // The low-pass with the driver held over the step, then the driver's exact Gauss–Markov step.
    state.bias_W[k] = state.driver_W[k] + (state.bias_W[k] - state.driver_W[k]) * smooth;
    state.driver_W[k] = gauss_markov(state.driver_W[k], sigma[k] * driver_scale, p.bias_time_s, dt_s, n_b[k]);
  }
  GnssSample out;
  out.t_s = t_s;
  out.p_W = s.p_W + state.bias_W + sigma_w.cwiseProduct(n_w);
  return out;
}

// ---- Range finder --------------------------------------------------------------------------------

RangeSample RangeFinderModel::sample(const RigidBodyState& s, double t_s, double ground_z_m, world::Rng& rng) const {
  const RangeFinderParams& p = params_;
  const double n = rng.normal();
  const double outlier_draw = rng.uniform();
  const double outlier_value = rng.uniform();
  RangeSample out;
  out.t_s = t_s;
  // The ray along -z_B meets the ground after height / cos(tilt); cos(tilt) = (R e3)_z.
  const double cos_tilt = s.R_WB(2, 2);
  const double height_m = s.p_W.z() - ground_z_m;
  if (cos_tilt < std::cos(p.max_tilt_rad) || height_m < 0.0) return out;
  double range_m = height_m / cos_tilt + p.noise_sigma_m * n;
  if (outlier_draw < p.outlier_probability) range_m = p.min_range_m + outlier_value * (p.max_range_m - p.min_range_m);
  if (range_m < p.min_range_m || range_m > p.max_range_m) return out;
  out.valid = true;
  out.range_m = range_m;
  return out;
}

// ---- AHRS attitude --------------------------------------------------------------------------------

AhrsState AhrsModel::initial_state(world::Rng& rng) const {
  const Vec3 n = normal3(rng);
  AhrsState s;
  s.error_B = {params_.tilt_sigma_rad * n.x(), params_.tilt_sigma_rad * n.y(), params_.yaw_sigma_rad * n.z()};
  return s;
}

AttitudeSample AhrsModel::sample(const RigidBodyState& s, double t_s, double dt_s, AhrsState& state,
                                 world::Rng& rng) const {
  const AhrsParams& p = params_;
  const Vec3 n = normal3(rng);
  state.error_B.x() = gauss_markov(state.error_B.x(), p.tilt_sigma_rad, p.tilt_time_s, dt_s, n.x());
  state.error_B.y() = gauss_markov(state.error_B.y(), p.tilt_sigma_rad, p.tilt_time_s, dt_s, n.y());
  state.error_B.z() = gauss_markov(state.error_B.z(), p.yaw_sigma_rad, p.yaw_time_s, dt_s, n.z());
  AttitudeSample out;
  out.t_s = t_s;
  out.R_WB = s.R_WB * rotation_from_vector(state.error_B);
  return out;
}

}  // namespace uvswarm::flight
