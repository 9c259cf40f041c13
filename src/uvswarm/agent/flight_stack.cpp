#include "uvswarm/agent/flight_stack.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::agent {

FlightStack::FlightStack(const FlightStackConfig& config, double takeoff_altitude_m)
    : config_(config),
      takeoff_altitude_m_(takeoff_altitude_m),
      estimator_(config.estimator),
      so3_(flight::So3Params::for_airframe(flight::Airframe(config.airframe))),
      autopilot_(flight::Airframe(config.airframe), config.rate),
      mpc_(config.mpc, config.constraints),
      descent_mps_(config.landing_speed_mps) {
  UVSWARM_CHECK(config_.dt_s > 0.0 && config_.landing_speed_mps > 0.0, "positive tick and landing speed");
  const auto n = static_cast<std::size_t>(config_.mpc.horizon_steps);
  samples_W_.assign(n, Vec3::Zero());
  headings_.assign(n, 0.0);
}

const OwnState& FlightStack::estimate(const flight::FlightSensors& sensors) {
  // The estimator's input is the controller's last desired acceleration (0 while the motors idle).
  const long resets = estimator_state_.resets;
  const Vec3 predicted_W = estimate_.p_W + estimate_.v_W * config_.dt_s;
  estimator_.step(sensors, so3_out_.a_desired_W, estimator_state_);
  const bool was_valid = estimate_.valid;
  estimate_ = estimator_.estimate(estimator_state_);
  frame_shift_W_.setZero();
  if (was_valid && estimator_state_.resets > resets) {
    // An axis re-initialised at a measurement outside its gate: the frame W moved under us. What is
    // kept in W moves with it, so that the body does not (the MPC's model, the held points).
    const flight::EstimatorParams& ep = config_.estimator;
    const double gate[3] = {ep.gnss_gate_m, ep.gnss_gate_m, std::min(ep.gnss_vertical_gate_m, ep.range_gate_m)};
    for (int k = 0; k < 3; ++k)
      if (std::abs(estimate_.p_W[k] - predicted_W[k]) > gate[k]) frame_shift_W_[k] = estimate_.p_W[k] - predicted_W[k];
    if (frame_shift_W_ != Vec3::Zero()) {
      if (phase_ != FlightPhase::kGround && phase_ != FlightPhase::kLanded) {
        flight::MpcReference model = mpc_.reference();
        model.p_W += frame_shift_W_;
        mpc_.reset(model);
      }
      hold_W_ += frame_shift_W_;
      takeoff_W_ += frame_shift_W_;
      held_z_m_ += frame_shift_W_.z();
      if (frame_shift_W_.norm() > largest_shift_m_) {
        largest_shift_m_ = frame_shift_W_.norm();
        largest_shift_t_s_ = sensors.t_s;
      }
    }
  }
  gyro_B_ = sensors.imu.gyro_B;
  if (estimate_.valid)
    own_ = {estimate_.p_W, estimate_.v_W, estimate_.yaw_rad, geometry::yaw_matrix(estimate_.yaw_rad).transpose() * estimate_.R_WB};
  return own_;
}

void FlightStack::idle(flight::MotorVector& throttle) {
  throttle.setZero(config_.airframe.motor_count);
  so3_out_ = {};
  so3_state_ = {};
  autopilot_state_ = {};
}

void FlightStack::request_landing(double /*t_s*/) {
  if (phase_ == FlightPhase::kSwarm && config_.land) phase_ = FlightPhase::kLanding;
}

void FlightStack::land_now(double t_s, bool hold_position) {
  request_landing(t_s);
  if (phase_ != FlightPhase::kLanding) return;
  const double brake_mps = std::sqrt(2.0 * config_.constraints.vertical.a_max * config_.final_descent_height_m);
  descent_mps_ = std::max(config_.landing_speed_mps, brake_mps);
  if (!hold_position || final_descent_) return;
  final_descent_ = true;
  hold_W_ = estimate_.p_W;
}

void FlightStack::hold_descent(bool hold) {
  hold = hold && phase_ == FlightPhase::kLanding && !final_descent_;
  if (hold && !descent_held_) held_z_m_ = estimate_.p_W.z();
  descent_held_ = hold;
}

void FlightStack::control(double t_s, const Command& swarm, bool model_ran, flight::MotorVector& throttle) {
  if (!estimate_.valid || phase_ == FlightPhase::kLanded) return idle(throttle);
  const flight::FlightEstimate& e = estimate_;

  switch (phase_) {
    case FlightPhase::kGround:
      if (valid_since_s_ < 0.0) valid_since_s_ = t_s;
      if (t_s - valid_since_s_ + 1e-9 < config_.takeoff_delay_s) return idle(throttle);
      heading_rad_ = e.yaw_rad;
      takeoff_W_ = e.p_W;
      mpc_.reset(e.p_W, heading_rad_);
      mpc_.set_target({takeoff_W_.x(), takeoff_W_.y(), takeoff_altitude_m_}, heading_rad_);
      phase_ = FlightPhase::kTakeoff;
      break;
    case FlightPhase::kTakeoff:
      if (std::abs(e.p_W.z() - takeoff_altitude_m_) < config_.takeoff_tolerance_m && e.v_W.norm() < 0.3) {
        phase_ = FlightPhase::kSwarm;
        takeoff_done_s_ = t_s;
      }
      break;
    case FlightPhase::kSwarm:
    case FlightPhase::kLanding:
    case FlightPhase::kLanded:
      break;
  }

  if (model_ran && swarming()) {
    // r_k + v_i min(t - 1/lambda, lead) at the node times; while landing, the height descends instead.
    const auto times = mpc_.node_times_s();
    const bool landing = phase_ == FlightPhase::kLanding;
    if (landing && !final_descent_ && e.p_W.z() < config_.final_descent_height_m) {
      final_descent_ = true;
      hold_W_ = e.p_W;
    }
    for (std::size_t i = 0; i < samples_W_.size(); ++i) {
      Vec3 p = swarm.p_ref_W + swarm.v_ref_W * std::min(times[i] - config_.model_period_s, config_.trajectory_lead_s);
      if (final_descent_) p.head<2>() = hold_W_.head<2>();
      if (landing && descent_held_) p.z() = held_z_m_;
      else if (landing) p.z() = std::max(e.p_W.z() - descent_mps_ * times[i], config_.touchdown_target_m);
      samples_W_[i] = p;
      headings_[i] = heading_rad_;
    }
    mpc_.set_trajectory(samples_W_, headings_);
  }
  if (phase_ == FlightPhase::kLanding) {
    if (final_descent_ && e.p_W.z() < config_.touchdown_height_m) {
      if (touchdown_since_s_ < 0.0) touchdown_since_s_ = t_s;
      if (t_s - touchdown_since_s_ + 1e-9 >= config_.touchdown_time_s) {
        phase_ = FlightPhase::kLanded;
        landed_s_ = t_s;
        return idle(throttle);
      }
    } else {
      touchdown_since_s_ = -1.0;
    }
  }

  const flight::MpcReference& r = mpc_.step(config_.dt_s);
  // Position and velocity of the model now, its acceleration and jerk feedforward_lead_s ahead.
  const flight::ControlReference ref{r.p_W, r.v_W, r.a_ff_W, r.j_ff_W, r.heading_rad, r.heading_rate_radps};
  // Integrators frozen near the ground (a resting UAV would wind them up).
  const bool integrate = e.p_W.z() > 0.3;
  so3_.step(ref, e.p_W, e.v_W, e.R_WB, config_.dt_s, so3_state_, so3_out_, integrate);
  autopilot_.step(so3_out_.command, gyro_B_, config_.dt_s, autopilot_state_, autopilot_out_);
  throttle = autopilot_out_.mixer.throttle;
}

}  // namespace uvswarm::agent
