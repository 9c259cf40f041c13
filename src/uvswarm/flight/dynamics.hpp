// 6-DoF multirotor dynamics (the truth; used by the simulator only, never by onboard code: target
// uvswarm_flight_sim, which the agent does not link).
//
// REFERENCE §3:  p' = v;  v' = -g e3 + (T/m) R e3 - (c_d pi l² |v| / m) v;  R' = R [omega]x;
//                omega' = J⁻¹ (tau - omega x J omega),
// with the wrench [T, tau] = A F (airframe.hpp), F_i = k_f rpm_i² (times thrust_share_i when set). One step of length dt is split into
// equal sub-steps of at most `max_substep_s`; in each sub-step:
//   1. the motor speeds are held: the wrench comes from the speeds at the sub-step's start;
//   2. classical RK4 on (p, v, R, omega), R integrated as a 3x3 matrix;
//   3. R is re-orthonormalised: one Newton step of the polar decomposition, R <- R (3I - RᵀR)/2,
//      which removes the RK4 drift off SO(3) to second order (|RᵀR - I| stays ~1e-15);
//   4. the motor speeds follow their commands with the first-order lag applied exactly:
//      rpm <- rpm_cmd + (rpm - rpm_cmd) e^(-h/tau), exact for any h;
//   5. ground contact (the ground is the plane z = ground_z_m): below it the body is put back on it;
//      if its forces would not lift it (vertical acceleration <= 0), it *rests*: v = 0, omega = 0 and
//      R levelled to its heading (landing gear, static friction: a landed UAV stays put, no sinking,
//      no sliding; an impact is fully inelastic); otherwise it keeps v with v_z >= 0 and takes off.
//      A resting body whose thrust does not lift it skips steps 1-3 (nothing moves but the motors).
// Frames: W (ENU, z up), B (FLU). The state is plain data; Dynamics is const after construction.
#pragma once

#include "uvswarm/flight/airframe.hpp"

namespace uvswarm::flight {

/// The truth of one UAV.
struct RigidBodyState {
  Vec3 p_W = Vec3::Zero();      ///< Position of the centre of mass in W, m.
  Vec3 v_W = Vec3::Zero();      ///< Velocity in W, m/s.
  Mat3 R_WB = Mat3::Identity(); ///< Attitude: v_W = R_WB v_B; orthonormal, det +1.
  Vec3 omega_B = Vec3::Zero();  ///< Angular velocity of B relative to W, expressed in B, rad/s.
  MotorVector rpm;              ///< Motor speeds, rpm, one per motor.
  Vec3 a_W = Vec3::Zero();      ///< Linear acceleration at the end of the last step (0 at rest), m/s².
  bool on_ground = false;       ///< Resting on the ground (see the file comment).
  /// Per motor, the share of k_f rpm² it delivers (and of its reaction torque), [0, 1]; empty: every
  /// motor whole. A damaged motor or propeller (the simulator's motor fault, sim/faults.hpp).
  MotorVector thrust_share;
};

struct DynamicsParams {
  double max_substep_s = 0.0025;  ///< Longest RK4 sub-step, s (> 0); 100 Hz ticks -> 4 sub-steps.
  double ground_z_m = 0.0;        ///< Height of the ground plane in W, m.
};

class Dynamics {
 public:
  explicit Dynamics(const Airframe& airframe, const DynamicsParams& params = {});

  const Airframe& airframe() const { return airframe_; }
  const DynamicsParams& params() const { return params_; }

  /// Resting on the ground below `p_W` (z = ground), level, heading `yaw_rad`, motors at idle.
  RigidBodyState resting(const Vec3& p_W, double yaw_rad) const;
  /// In the air at `p_W`, level, heading `yaw_rad`, at rest, every motor at its hover speed.
  RigidBodyState hovering(const Vec3& p_W, double yaw_rad) const;

  /// Advances `s` by `dt_s` (> 0) with the motor commands `throttle` (one per motor, clamped to
  /// [0, 1]; rpm_cmd = rpm_min + u (rpm_max - rpm_min)). No allocation.
  void step(RigidBodyState& s, const MotorVector& throttle, double dt_s) const;

  /// The wrench the motors produce at speeds `rpm`: [T (N, along z_B), tau_B (N·m)].
  Eigen::Vector4d wrench(const MotorVector& rpm) const;
  /// The same with motor i delivering share[i] of its thrust (empty `share`: wrench(rpm)).
  Eigen::Vector4d wrench(const MotorVector& rpm, const MotorVector& share) const;

  /// What an ideal accelerometer measures: the specific force R_WBᵀ (a_W + g e3) in B, m/s².
  Vec3 specific_force_B(const RigidBodyState& s) const;

  /// Kinetic energy 0.5 m |v|² + 0.5 omegaᵀ J omega, J.
  double kinetic_energy_J(const RigidBodyState& s) const;

 private:
  struct Rate {  // Time derivative of (p, v, R, omega).
    Vec3 p, v;
    Mat3 R;
    Vec3 omega;
  };
  Rate rate(const Vec3& v_W, const Mat3& R_WB, const Vec3& omega_B, const Eigen::Vector4d& w) const;
  void substep(RigidBodyState& s, const MotorVector& rpm_cmd, double h) const;

  Airframe airframe_;
  DynamicsParams params_;
  double drag_per_mass_ = 0.0;  // c_d pi l² / m, 1/m.
};

/// One Newton step of the polar decomposition, R (3I - RᵀR)/2: a near-orthonormal R (|RᵀR - I| << 1)
/// becomes orthonormal to second order in its error.
Mat3 reorthonormalize(const Mat3& R);

/// [v]x, the skew-symmetric matrix of v (so [v]x u = v x u).
Mat3 skew(const Vec3& v);

}  // namespace uvswarm::flight
