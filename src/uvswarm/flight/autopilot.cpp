// Rate controller and mixer; see autopilot.hpp.
#include "uvswarm/flight/autopilot.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::flight {

void Mixer::mix(double thrust_N, const Vec3& torque_B, MixerOutput& out) const {
  const int n = airframe_.motor_count();
  const MixerMatrix& M = airframe_.mixer();
  const double F_min = airframe_.motor_thrust_min_N();
  const double span = airframe_.motor_thrust_max_N() - F_min;

  // Collective and torque parts of the normalised thrusts.
  MotorVector s_T = ((M.col(0) * thrust_N).array() - F_min) / span;
  const MotorVector s_tau = (M.rightCols<3>() * torque_B) / span;
  MotorVector s = s_T + s_tau;
  out.shifted_up = false;
  out.torque_scale = 1.0;

  // 1. Shift up when a motor would have to go below idle.
  const double low = s.minCoeff();
  if (low < 0.0) {
    s.array() -= low;
    out.shifted_up = true;
  }
  // 2. A motor above full: keep the collective, scale roll/pitch/yaw down until every motor fits.
  if (s.maxCoeff() > 1.0) {
    s_T = s_T.cwiseMax(0.0).cwiseMin(1.0);
    double lambda = 1.0;
    for (int i = 0; i < n; ++i) {
      if (s_tau[i] > 0.0) lambda = std::min(lambda, (1.0 - s_T[i]) / s_tau[i]);
      if (s_tau[i] < 0.0) lambda = std::min(lambda, s_T[i] / -s_tau[i]);
    }
    lambda = std::max(lambda, 0.0);
    s = s_T + lambda * s_tau;
    out.torque_scale = lambda;
  }

  // Thrusts and the throttles that ask for them.
  out.thrust_N.resize(n);
  out.throttle.resize(n);
  for (int i = 0; i < n; ++i) {
    out.thrust_N[i] = F_min + std::clamp(s[i], 0.0, 1.0) * span;
    out.throttle[i] = airframe_.throttle_from_thrust(out.thrust_N[i]);
  }
}

Autopilot::Autopilot(const Airframe& airframe, const RateControllerParams& params)
    : params_(params), mixer_(airframe), J_diag_(airframe.inertia_B().diagonal()),
      torque_per_unit_(airframe.control_group_torque_Nm()) {
  UVSWARM_CHECK(params_.kp >= 0.0 && params_.kd >= 0.0 && params_.ki >= 0.0 && params_.output_limit > 0.0,
                "autopilot: gains must be >= 0 and the output limit > 0");
}

void Autopilot::step(const AttitudeRateCommand& command, const Vec3& gyro_B, double dt_s, AutopilotState& state,
                     AutopilotOutput& out) const {
  UVSWARM_CHECK(dt_s > 0.0, "autopilot: dt must be positive");
  // PID on the rate error, scaled by J, saturated per control group.
  const Vec3 error = command.omega_B - gyro_B;
  const Vec3 derivative = state.has_previous ? Vec3((error - state.previous_error) / dt_s) : Vec3::Zero();
  const Vec3 command_rate =
      state.has_previous ? Vec3((command.omega_B - state.previous_command) / dt_s) : Vec3::Zero();
  state.previous_error = error;
  state.previous_command = command.omega_B;
  state.has_previous = true;
  const double limit = params_.output_limit;
  for (int k = 0; k < 3; ++k) {
    const double pd = J_diag_[k] * (params_.kp * error[k] + params_.kd * derivative[k]);
    // Anti-windup: integrate only while the output is not saturated.
    if (params_.ki > 0.0 && std::abs(pd + J_diag_[k] * params_.ki * state.integral[k]) < limit)
      state.integral[k] += error[k] * dt_s;
    out.control_group[k] = std::clamp(pd + J_diag_[k] * params_.ki * state.integral[k], -limit, limit);
  }
  // Control groups to torque, then the mixer.
  out.torque_B = torque_per_unit_.cwiseProduct(out.control_group) +
                 params_.accel_feedforward * J_diag_.cwiseProduct(command_rate);
  mixer_.mix(std::max(command.thrust_N, 0.0), out.torque_B, out.mixer);
}

}  // namespace uvswarm::flight
