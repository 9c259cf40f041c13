// The autopilot (the flight controller's innermost loop): a body-rate PID and the mixer.
//
// Rate controller (REFERENCE §3, MRS): per axis a PID on the body-rate error e = omega_cmd - omega,
// gains scaled by the inertia: u = J (kp e + kd de/dt + ki ∫e) with kp 4.0, kd 0.04, ki 0. As in MRS,
// u is a *normalised control group* (PX4's roll/pitch/yaw mixing inputs, saturated at ±1), not a
// torque: MRS feeds it to a mixer whose rows are normalised. Our mixer is physical (the exact
// pseudo-inverse of the allocation), so u is turned into a torque with the factor MRS's normalised
// mixer has at hover: tau = Airframe::control_group_torque_Nm() ∘ u (f550: ≈ 8.5, 8.5, 1.4 N·m per
// unit). The resulting rate loop, omega' ≈ g kp e, has a bandwidth of ≈ 34 rad/s in roll/pitch and
// ≈ 6 rad/s in yaw on the f550. Taken literally as N·m (tau = 4 J e, a 4 rad/s loop) the rate loop
// would be slower than the SO(3) attitude loop around it (kq 5) and the closed loop would not be
// stable: see docs/flight.md. The derivative is of the error (MRS's PID), zero on the first step.
// Rate feed-forward (ours: MRS has none): accel_feedforward adds k J d(omega_cmd)/dt, in N·m, k = 1
// by default (the torque the commanded rate change needs; 0 gives MRS's PID alone). With it the rate
// loop follows the SO(3) loop's jerk feed-forward without the P loop's lag (a 5 m step's peak
// acceleration 20 % -> 9 % over a_max, truth as the estimate: docs/flight.md).
//
// Mixer: per-motor thrusts F = M [T, tau] with M = A⁺ (airframe.hpp), then desaturation in the
// normalised thrust s = (F - F_min)/(F_max - F_min) (0 = idle, 1 = full):
//   1. a motor below 0: all motors shift up by the deficit (more thrust, the torque exact);
//   2. then a motor above 1: the collective part s_T = (M_T T - F_min)/ΔF is kept (clamped to
//      [0, 1]) and roll/pitch/yaw are scaled down by the largest lambda in [0, 1] that keeps every
//      motor inside [0, 1] (the torque keeps its direction).
// Output: motor commands as throttle u in [0, 1], linear in motor speed (airframe.hpp):
// rpm_cmd = rpm_min + u (rpm_max - rpm_min), u = (sqrt(F / k_f) - rpm_min)/(rpm_max - rpm_min).
#pragma once

#include "uvswarm/flight/airframe.hpp"

namespace uvswarm::flight {

/// What the SO(3) controller asks of the autopilot.
struct AttitudeRateCommand {
  Vec3 omega_B = Vec3::Zero();  ///< Desired body rates, in B, rad/s.
  double thrust_N = 0.0;        ///< Desired collective thrust along z_B, N (>= 0).
};

struct RateControllerParams {
  double kp = 4.0;             ///< Proportional gain (times J, in control-group units per rad/s), 1/s.
  double kd = 0.04;            ///< Derivative gain (times J), dimensionless.
  double ki = 0.0;             ///< Integral gain (times J), 1/s².
  double output_limit = 1.0;   ///< Saturation of each control group (MRS: 1), dimensionless.
  double accel_feedforward = 1.0;  ///< Adds this x J d(omega_cmd)/dt to the torque (0: MRS's PID only).
};

/// The autopilot's memory (owned by the caller).
struct AutopilotState {
  Vec3 integral = Vec3::Zero();       ///< ∫e dt per axis, rad.
  Vec3 previous_error = Vec3::Zero(); ///< Last rate error, rad/s (for the derivative).
  Vec3 previous_command = Vec3::Zero(); ///< Last commanded rate, rad/s (for the feed-forward).
  bool has_previous = false;          ///< previous_error is valid.
};

struct MixerOutput {
  MotorVector throttle;          ///< Motor commands in [0, 1] (one per motor).
  MotorVector thrust_N;          ///< The thrusts those commands ask for, N.
  bool shifted_up = false;       ///< Desaturation step 1 was needed.
  double torque_scale = 1.0;     ///< lambda of step 2 (1: the torque was met).
};

/// The mixer of an airframe (const; no allocation per call).
class Mixer {
 public:
  explicit Mixer(const Airframe& airframe) : airframe_(airframe) {}
  /// Motor commands for a collective thrust (N, along z_B) and a torque (N·m, in B).
  void mix(double thrust_N, const Vec3& torque_B, MixerOutput& out) const;
  const Airframe& airframe() const { return airframe_; }

 private:
  Airframe airframe_;
};

struct AutopilotOutput {
  Vec3 control_group = Vec3::Zero();  ///< u (roll, pitch, yaw), saturated, dimensionless.
  Vec3 torque_B = Vec3::Zero();       ///< Requested torque, in B, N·m.
  MixerOutput mixer;                  ///< Motor commands.
};

/// Rate PID + mixer. Const after construction; memory in AutopilotState.
class Autopilot {
 public:
  Autopilot(const Airframe& airframe, const RateControllerParams& params = {});
  const RateControllerParams& params() const { return params_; }
  const Mixer& mixer() const { return mixer_; }

  /// One control step `dt_s` (> 0) long: the gyro's body rates `gyro_B` (rad/s) against the command.
  void step(const AttitudeRateCommand& command, const Vec3& gyro_B, double dt_s, AutopilotState& state,
            AutopilotOutput& out) const;

 private:
  RateControllerParams params_;
  Mixer mixer_;
  Vec3 J_diag_;
  Vec3 torque_per_unit_;
};

}  // namespace uvswarm::flight
