// The SO(3) acceleration-tracking controller (Lee, Leok, McClamroch 2010, as the CTU-MRS system
// uses it; REFERENCE §3): reference state + estimate -> desired body rates and thrust.
//
//   e_p = p_ref - p,  e_v = v_ref - v                         (W)
//   i  <- i + K_i ∘ e_p dt  (clamped; frozen while a limit is active: anti-windup)
//   f  = m̂ (K_p ∘ e_p + K_v ∘ e_v + i) + m̂ (g e3 + a_ref)    (W, N)
//   tilt limit: if the angle between f and e3 exceeds tilt_max, f's horizontal part is shortened
//   (its vertical part kept, at least 10 % of the weight);
//   b3d = f / |f|;  heading: b1d = the projection of h = [cos psi, sin psi, 0] onto the plane ⊥ b3d
//   along e3 (b1d = h - (h·b3d / b3d_z) e3, normalised: its horizontal direction is exactly h),
//   b2d = b3d × b1d,  R_d = [b1d b2d b3d];
//   T  = f · (R e3)   (clamped to [0, motors · F_max]);
//   e_R = ½ vee(R_dᵀ R - Rᵀ R_d);  omega = -K_q ∘ e_R + omega_ff, clamped per axis to the rate limits.
// Feed-forward from the reference's jerk (as MRS; not from the feedback's rate, which would need the
// estimated acceleration: measured in docs/flight.md, it destabilises the hover with the noisy
// estimate): with f' ≈ m̂ j_ref, b3d' = (f' - b3d (b3d·f'))/|f|, and since
// b3' = R (omega × e3) = omega_y b1 - omega_x b2:  omega_ff_x = -b2d·b3d', omega_ff_y = b1d·b3d';
// and from the heading rate: the heading of b1, psi = atan2(b1_y, b1_x), changes at
// psi' = (omega_z b3_z + omega_y b2_z)/(b1_x² + b1_y²), so omega_ff_z = (psi'_ref (b1x² + b1y²) -
// omega_ff_y b2d_z) / b3d_z.
// Default gains (REFERENCE §3): kp_xy 6, kv_xy 4, kp_z 15, kv_z 8 (times the mass), kq_rp 5,
// kq_yaw 5; tilt limit 60 deg; rate limits (60, 60, 10) rad/s. The integral gains and limits are
// ours (REFERENCE gives none): ki_xy 0.5 1/s³, ki_z 1.0 1/s³ (well inside the Routh bound
// ki < kp kv), limits 2 and 3 m/s².
#pragma once

#include "uvswarm/flight/autopilot.hpp"

namespace uvswarm::flight {

/// The reference the controller tracks: what a per-axis [p, v, a, j] model produces (the MPC
/// tracker's state each 10 ms, REFERENCE §3), plus its heading axis. The flight stack gives p and v
/// of the model now and a and j of its plan MpcParams::feedforward_lead_s ahead (MpcReference::
/// a_ff_W, j_ff_W: the inner loops' lag).
struct ControlReference {
  Vec3 p_W = Vec3::Zero();           ///< Position, W, m.
  Vec3 v_W = Vec3::Zero();           ///< Velocity, W, m/s.
  Vec3 a_W = Vec3::Zero();           ///< Acceleration fed forward, W, m/s².
  Vec3 j_W = Vec3::Zero();           ///< Jerk, W, m/s³ (feed-forward of the tilt rate).
  double heading_rad = 0.0;          ///< Heading: the direction of b1 projected on the horizontal plane, rad.
  double heading_rate_radps = 0.0;   ///< Its rate, rad/s (feed-forward of the yaw rate).
};

struct So3Params {
  double mass_kg = 2.3;          ///< m̂, the mass the controller assumes, kg.
  double thrust_max_N = 60.2;    ///< Largest collective thrust (motors · F_max), N.
  Vec3 kp = {6.0, 6.0, 15.0};    ///< Position gains (x, y, z) times m̂, 1/s².
  Vec3 kv = {4.0, 4.0, 8.0};     ///< Velocity gains times m̂, 1/s.
  Vec3 ki = {0.5, 0.5, 1.0};     ///< Position-error integral gains times m̂, 1/s³.
  Vec3 integral_limit_mps2 = {2.0, 2.0, 3.0};  ///< Clamp of each integral term, m/s².
  Vec3 kq = {5.0, 5.0, 5.0};     ///< Attitude gains (roll, pitch, yaw), 1/s.
  double tilt_max_rad = 1.0471975511965976;    ///< Largest angle of b3d from e3 (60 deg), rad.
  Vec3 rate_limit_radps = {60.0, 60.0, 10.0};  ///< Body-rate limits, rad/s.

  /// The defaults with m̂ and the thrust limit of `airframe`.
  static So3Params for_airframe(const Airframe& airframe);
};

/// The controller's memory (owned by the caller).
struct So3State {
  Vec3 integral_mps2 = Vec3::Zero();  ///< The integral term i (already times K_i), W, m/s².
};

struct So3Output {
  AttitudeRateCommand command;          ///< To the autopilot.
  Mat3 R_WB_desired = Mat3::Identity(); ///< R_d.
  Vec3 a_desired_W = Vec3::Zero();      ///< f/m̂ - g e3 after the limits: the estimator's input, m/s².
  Vec3 attitude_error = Vec3::Zero();   ///< e_R (roll, pitch, yaw), rad.
  bool tilt_limited = false;            ///< The tilt limit shortened f.
  bool thrust_limited = false;          ///< T was clamped.
};

class So3Controller {
 public:
  explicit So3Controller(const So3Params& params);
  const So3Params& params() const { return params_; }

  /// One step `dt_s` (> 0) long, from the estimate (p_W, v_W in W; R_WB orthonormal). With
  /// `integrate` false (e.g. on the ground) the integrators hold.
  void step(const ControlReference& ref, const Vec3& p_W, const Vec3& v_W, const Mat3& R_WB, double dt_s,
            So3State& state, So3Output& out, bool integrate = true) const;

 private:
  So3Params params_;
};

/// The heading of an attitude: atan2 of R's x axis projected on the horizontal plane, rad.
double heading_of(const Mat3& R_WB);

}  // namespace uvswarm::flight
