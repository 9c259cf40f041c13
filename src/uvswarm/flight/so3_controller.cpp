// SO(3) acceleration-tracking controller; see so3_controller.hpp.
#include "uvswarm/flight/so3_controller.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::flight {

namespace {

Vec3 vee(const Mat3& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

}  // namespace

double heading_of(const Mat3& R_WB) { return std::atan2(R_WB(1, 0), R_WB(0, 0)); }

So3Params So3Params::for_airframe(const Airframe& airframe) {
  So3Params p;
  p.mass_kg = airframe.mass_kg();
  p.thrust_max_N = airframe.motor_count() * airframe.motor_thrust_max_N();
  return p;
}

So3Controller::So3Controller(const So3Params& params) : params_(params) {
  UVSWARM_CHECK(params_.mass_kg > 0.0 && params_.thrust_max_N > 0.0, "so3: mass and thrust limit must be positive");
  UVSWARM_CHECK(params_.tilt_max_rad > 0.0 && params_.tilt_max_rad < 0.5 * M_PI, "so3: tilt limit in (0, 90) deg");
}

void So3Controller::step(const ControlReference& ref, const Vec3& p_W, const Vec3& v_W, const Mat3& R_WB,
                         double dt_s, So3State& state, So3Output& out, bool integrate) const {
  UVSWARM_CHECK(dt_s > 0.0, "so3: dt must be positive");
  const So3Params& P = params_;
  const double m = P.mass_kg;
  const Vec3 e3 = Vec3::UnitZ();

  // Desired force: feedback + integral + gravity + reference acceleration.
  const Vec3 e_p = ref.p_W - p_W;
  const Vec3 e_v = ref.v_W - v_W;
  Vec3 f = m * (P.kp.cwiseProduct(e_p) + P.kv.cwiseProduct(e_v) + state.integral_mps2 + ref.a_W + kGravity_mps2 * e3);

  // Tilt limit: keep the vertical part (at least 10 % of the weight), shorten the horizontal one.
  out.tilt_limited = false;
  const double f_z_min = 0.1 * m * kGravity_mps2;
  if (f.z() < f_z_min) {
    f.z() = f_z_min;
    out.tilt_limited = true;
  }
  const double f_xy = std::hypot(f.x(), f.y());
  const double f_xy_max = f.z() * std::tan(P.tilt_max_rad);
  if (f_xy > f_xy_max) {
    f.x() *= f_xy_max / f_xy;
    f.y() *= f_xy_max / f_xy;
    out.tilt_limited = true;
  }
  const double f_norm = f.norm();

  // Desired attitude: b3d along f, heading kept by projecting h onto the plane ⊥ b3d along e3.
  const Vec3 b3d = f / f_norm;
  const Vec3 h(std::cos(ref.heading_rad), std::sin(ref.heading_rad), 0.0);
  const Vec3 b1d = (h - (h.dot(b3d) / b3d.z()) * e3).normalized();
  const Vec3 b2d = b3d.cross(b1d);
  Mat3 R_d;
  R_d.col(0) = b1d;
  R_d.col(1) = b2d;
  R_d.col(2) = b3d;
  out.R_WB_desired = R_d;

  // Thrust: f projected on the body's z axis, within the motors' reach.
  const double T = f.dot(R_WB.col(2));
  out.command.thrust_N = std::clamp(T, 0.0, P.thrust_max_N);
  out.thrust_limited = T < 0.0 || T > P.thrust_max_N;

  // Attitude error and body rates with the jerk and heading-rate feed-forward.
  const Vec3 e_R = 0.5 * vee(R_d.transpose() * R_WB - R_WB.transpose() * R_d);
  out.attitude_error = e_R;
  const Vec3 f_dot = m * ref.j_W;
  const Vec3 b3d_dot = (f_dot - b3d * b3d.dot(f_dot)) / f_norm;
  Vec3 omega_ff;
  omega_ff.x() = -b2d.dot(b3d_dot);
  omega_ff.y() = b1d.dot(b3d_dot);
  const double b1_h2 = b1d.x() * b1d.x() + b1d.y() * b1d.y();
  omega_ff.z() = (ref.heading_rate_radps * b1_h2 - omega_ff.y() * b2d.z()) / b3d.z();
  const Vec3 omega = -P.kq.cwiseProduct(e_R) + omega_ff;
  for (int k = 0; k < 3; ++k)
    out.command.omega_B[k] = std::clamp(omega[k], -P.rate_limit_radps[k], P.rate_limit_radps[k]);

  // The acceleration the controller asks for (after the limits): the estimator's input.
  out.a_desired_W = f / m - kGravity_mps2 * e3;

  // Integrators with anti-windup: frozen while a limit is active, clamped.
  if (integrate && !out.tilt_limited && !out.thrust_limited) {
    state.integral_mps2 += P.ki.cwiseProduct(e_p) * dt_s;
    state.integral_mps2 = state.integral_mps2.cwiseMax(-P.integral_limit_mps2).cwiseMin(P.integral_limit_mps2);
  }
}

}  // namespace uvswarm::flight
