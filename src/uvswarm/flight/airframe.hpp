// Multirotor airframes: the physical parameters of one UAV, its motor geometry and the allocation
// matrix that maps per-motor thrusts to the body wrench.
//
// REFERENCE §3 (CTU-MRS): the 550 mm hexarotor "f550" (2.3 kg, arm 0.27 m, 6 motors,
// k_f = 1.2216e-7 N/rpm², 1360–9068 rpm, tau = 0.03 s, c_d = 0.30, J ≈ diag(0.0438, 0.0438, 0.0838)
// kg·m², c_tau ≈ 0.023 m) and the quadrotor "x500" (2.0 kg, arm 0.25 m, k_f = 2.7087e-7 N/rpm²,
// 1170–7800 rpm; its J and the rest: see x500()).
//
// Frames: B is the body frame, FLU (x forward, y left, z up), origin at the centre of mass. Motors
// sit on a circle of radius `arm_m` in B's x-y plane, every 360/n deg starting at `first_motor_yaw`
// (f550: 30, 90, ..., 330 deg, the same arm ends as uvdar::hexarotor550_layout(); x500: 45, 135,
// 225, 315 deg), spins alternating, motor 0 counter-clockwise seen from above.
//
// Motor model: thrust F_i = k_f rpm_i² along z_B; reaction torque on the body about z_B:
// -spin_i c_tau F_i, spin_i = +1 for a counter-clockwise (seen from above, i.e. about +z_B) rotor.
// The wrench w = [T, tau_x, tau_y, tau_z] (N, N·m, in B) is A F with
//   A(0, i) = 1,  A(1, i) = y_i,  A(2, i) = -x_i,  A(3, i) = -spin_i c_tau.
// Motor command ("throttle", what an ESC takes): u in [0, 1], linear in speed:
//   rpm = rpm_min + u (rpm_max - rpm_min)   (f550 hover: u ≈ 0.54, REFERENCE §3).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <Eigen/LU>        // determinant, inverse
#include <string>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::flight {

using geometry::Mat3;
using geometry::Vec3;

/// Standard gravity used by the dynamics and the controllers, m/s² (along -z_W).
inline constexpr double kGravity_mps2 = 9.81;

/// Most motors an airframe may have (fixed-capacity vectors: no heap allocation in the loop).
inline constexpr int kMaxMotors = 8;

/// Per-motor values (speeds, thrusts, commands), one entry per motor, at most kMaxMotors.
using MotorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMotors, 1>;
/// The allocation matrix: wrench [T, tau_x, tau_y, tau_z] = A * thrusts (4 x n).
using AllocationMatrix = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxMotors>;
/// The mixer: thrusts = M * wrench (n x 4), M = pseudo-inverse of A.
using MixerMatrix = Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxMotors, 4>;

/// What an airframe file or a built-in gives. Units in the names; every value > 0 unless stated.
struct AirframeParams {
  std::string name;                        ///< "f550", "x500", or the file's name.
  double mass_kg = 2.3;                    ///< Total mass, kg.
  double arm_m = 0.27;                     ///< Distance of each motor axis from the centre, m.
  double body_height_m = 0.10;             ///< Height of the body (the inertia cylinder), m (>= 0).
  int motor_count = 6;                     ///< Motors, even, 4..kMaxMotors.
  double first_motor_yaw_rad = 0.5235987755982988;  ///< Angle of motor 0 from x_B about z_B, rad.
  Vec3 inertia_kgm2 = {0.0438, 0.0438, 0.0838};  ///< Principal moments (diagonal J in B), kg·m².
  double thrust_coefficient_N_per_rpm2 = 1.2216e-7;  ///< k_f: F = k_f rpm², N/rpm².
  double rpm_min = 1360.0;                 ///< Idle speed (throttle 0), rpm (>= 0).
  double rpm_max = 9068.0;                 ///< Full speed (throttle 1), rpm (> rpm_min).
  double motor_time_constant_s = 0.03;     ///< First-order lag of the motor speed, s.
  double yaw_torque_coefficient_m = 0.023; ///< c_tau: reaction torque per thrust, N·m/N = m.
  double drag_coefficient = 0.30;          ///< c_d: drag force c_d pi l² |v|² against v (>= 0).
  double drag_length_m = 0.27;             ///< l of the drag area pi l², m.
};

/// One motor of the airframe, derived from the parameters.
struct Motor {
  Vec3 p_B = Vec3::Zero();  ///< Position of the rotor hub in B (z = 0), m.
  int spin = +1;            ///< +1: counter-clockwise seen from above (reaction torque -z_B); -1: clockwise.
};

/// An airframe: immutable parameters plus the derived motor geometry, allocation and mixer.
/// Invariant (checked at construction with UVSWARM_CHECK: loaders validate user input first): the
/// parameters are in range and A has full row rank 4 (every wrench is reachable without limits).
class Airframe {
 public:
  explicit Airframe(const AirframeParams& params);

  const AirframeParams& params() const { return params_; }
  const std::string& name() const { return params_.name; }
  double mass_kg() const { return params_.mass_kg; }
  const Mat3& inertia_B() const { return J_; }         ///< J in B, kg·m².
  const Mat3& inertia_inv_B() const { return J_inv_; }  ///< J⁻¹, 1/(kg·m²).
  int motor_count() const { return params_.motor_count; }
  const Motor& motor(int i) const { return motors_[i]; }
  const AllocationMatrix& allocation() const { return A_; }  ///< 4 x n, see the file comment.
  const MixerMatrix& mixer() const { return M_; }            ///< n x 4, A⁺ = Aᵀ (A Aᵀ)⁻¹.

  double motor_thrust_min_N() const { return F_min_; }   ///< Thrust at idle (rpm_min), N.
  double motor_thrust_max_N() const { return F_max_; }   ///< Thrust at full speed (rpm_max), N.
  double hover_thrust_N() const { return params_.mass_kg * kGravity_mps2; }  ///< Weight, N.
  /// The throttle at which all motors together carry the weight, in [0, 1] (f550: 0.543).
  double hover_throttle() const;

  /// Motor speed for a throttle (clamped to [0, 1]), rpm.
  double rpm_from_throttle(double u) const {
    const double uc = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    return params_.rpm_min + uc * (params_.rpm_max - params_.rpm_min);
  }
  /// Throttle for a thrust (clamped to [F_min, F_max]).
  double throttle_from_thrust(double thrust_N) const;
  double thrust_from_rpm(double rpm) const { return params_.thrust_coefficient_N_per_rpm2 * rpm * rpm; }

  /// Torque in B produced by one unit of MRS's normalised control group (roll, pitch, yaw), N·m,
  /// linearised at hover: MRS's mixer normalises the pseudo-inverse's rows (roll/pitch entries to unit
  /// length, yaw entries to their sign, PX4's control-group mixing) and feeds throttle-like motor
  /// commands. The rate controller's gains of REFERENCE §3 (kp 4.0, kd 0.04) act in these units;
  /// this factor turns them into torques for our physical mixer (f550: about (8.5, 8.5, 1.4) N·m).
  const Vec3& control_group_torque_Nm() const { return control_group_torque_Nm_; }

 private:
  AirframeParams params_;
  Mat3 J_ = Mat3::Identity();
  Mat3 J_inv_ = Mat3::Identity();
  Motor motors_[kMaxMotors];
  AllocationMatrix A_;
  MixerMatrix M_;
  double F_min_ = 0.0;
  double F_max_ = 0.0;
  Vec3 control_group_torque_Nm_ = Vec3::Ones();
};

/// Inertia of a solid cylinder of the airframe's mass, radius `arm_m` and height `body_height_m`
/// about its principal axes: (m (3r² + h²)/12, same, m r²/2), kg·m². The f550's J of REFERENCE §3
/// is this cylinder (0.04383, 0.04383, 0.08384).
Vec3 cylinder_inertia_kgm2(double mass_kg, double radius_m, double height_m);

/// The paper's 550 mm hexarotor (REFERENCE §3), named "f550".
AirframeParams f550();

/// The x500 quadrotor (REFERENCE §3: 2.0 kg, arm 0.25 m, k_f 2.7087e-7, 1170–7800 rpm). Not in
/// REFERENCE and ours: J = the cylinder (arm 0.25 m, height 0.10 m) like the f550's, motors at 45 deg +
/// k 90 deg, tau = 0.03 s, c_tau = 0.023 m and c_d = 0.30 as the f550, drag length = the arm.
AirframeParams x500();

/// Reads an airframe file (YAML); every key is optional and defaults to the f550 value except
/// `name` (default: the file's stem):
///   name: f550
///   mass_kg: 2.3
///   arm_length_m: 0.27
///   body_height_m: 0.10
///   motors: 6                         # even, 4..8
///   first_motor_yaw_deg: 30
///   inertia_kgm2: [0.0438, 0.0438, 0.0838]   # default: cylinder_inertia_kgm2(mass, arm, height)
///   thrust_coefficient_N_per_rpm2: 1.2216e-7
///   rpm_min: 1360
///   rpm_max: 9068
///   motor_time_constant_s: 0.03
///   yaw_torque_coefficient_m: 0.023
///   drag_coefficient: 0.30
///   drag_length_m: 0.27               # default: arm_length_m
/// It also checks that the motors can lift the airframe (motors · F_max > weight).
/// @throws world::InputError "path:line:col: message" for a missing file, a syntax error, an unknown
///         key or a bad value.
AirframeParams load_airframe(const std::string& path);

/// "f550", "x500", or the path of an airframe file.
/// @throws world::InputError as load_airframe, or "name:1:1: no such airframe ..." otherwise.
AirframeParams airframe_by_name(const std::string& name_or_path);

}  // namespace uvswarm::flight
