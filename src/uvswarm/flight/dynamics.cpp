// 6-DoF multirotor dynamics; see dynamics.hpp.
#include "uvswarm/flight/dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::flight {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Mat3 reorthonormalize(const Mat3& R) { return 0.5 * R * (3.0 * Mat3::Identity() - R.transpose() * R); }

namespace {

// R levelled to its heading: the yaw rotation whose x axis is R's x axis projected on the
// horizontal plane (R's y axis if x points straight up or down).
Mat3 level(const Mat3& R) {
  const Vec3 x = R.col(0);
  const double h = std::hypot(x.x(), x.y());
  const double yaw = h > 1e-9 ? std::atan2(x.y(), x.x()) : std::atan2(R(1, 1), R(0, 1)) - M_PI / 2.0;
  return geometry::yaw_matrix(yaw);
}

}  // namespace

Dynamics::Dynamics(const Airframe& airframe, const DynamicsParams& params) : airframe_(airframe), params_(params) {
  UVSWARM_CHECK(params_.max_substep_s > 0.0, "dynamics: max_substep_s must be positive");
  const AirframeParams& a = airframe_.params();
  drag_per_mass_ = a.drag_coefficient * M_PI * a.drag_length_m * a.drag_length_m / a.mass_kg;
}

RigidBodyState Dynamics::resting(const Vec3& p_W, double yaw_rad) const {
  RigidBodyState s;
  s.p_W = {p_W.x(), p_W.y(), params_.ground_z_m};
  s.R_WB = geometry::yaw_matrix(yaw_rad);
  s.rpm = MotorVector::Constant(airframe_.motor_count(), airframe_.params().rpm_min);
  s.on_ground = true;
  return s;
}

RigidBodyState Dynamics::hovering(const Vec3& p_W, double yaw_rad) const {
  RigidBodyState s;
  s.p_W = p_W;
  s.R_WB = geometry::yaw_matrix(yaw_rad);
  const double F = airframe_.hover_thrust_N() / airframe_.motor_count();
  s.rpm = MotorVector::Constant(airframe_.motor_count(),
                                std::sqrt(F / airframe_.params().thrust_coefficient_N_per_rpm2));
  return s;
}

Eigen::Vector4d Dynamics::wrench(const MotorVector& rpm) const {
  const double kf = airframe_.params().thrust_coefficient_N_per_rpm2;
  return airframe_.allocation() * (kf * rpm.array().square()).matrix();
}

Eigen::Vector4d Dynamics::wrench(const MotorVector& rpm, const MotorVector& share) const {
  if (share.size() == 0) return wrench(rpm);
  const double kf = airframe_.params().thrust_coefficient_N_per_rpm2;
  return airframe_.allocation() * (kf * rpm.array().square() * share.array()).matrix();
}

Dynamics::Rate Dynamics::rate(const Vec3& v_W, const Mat3& R_WB, const Vec3& omega_B,
                              const Eigen::Vector4d& w) const {
  const Mat3& J = airframe_.inertia_B();
  Rate r;
  r.p = v_W;
  r.v = (w[0] / airframe_.mass_kg()) * R_WB.col(2) - drag_per_mass_ * v_W.norm() * v_W;
  r.v.z() -= kGravity_mps2;
  r.R = R_WB * skew(omega_B);
  r.omega = airframe_.inertia_inv_B() * (w.tail<3>() - omega_B.cross(J * omega_B));
  return r;
}

void Dynamics::substep(RigidBodyState& s, const MotorVector& rpm_cmd, double h) const {
  const double decay = std::exp(-h / airframe_.params().motor_time_constant_s);
  const Eigen::Vector4d w = wrench(s.rpm, s.thrust_share);
  // Resting and not lifted by the thrust: static friction holds the body; only the motors move.
  if (s.on_ground && (w[0] / airframe_.mass_kg()) * s.R_WB(2, 2) - kGravity_mps2 <= 0.0) {
    s.rpm = rpm_cmd + (s.rpm - rpm_cmd) * decay;
    return;
  }

  // 1-2. Motor speeds held; classical RK4 on (p, v, R, omega).
  const Rate k1 = rate(s.v_W, s.R_WB, s.omega_B, w);
  const Rate k2 = rate(s.v_W + 0.5 * h * k1.v, s.R_WB + 0.5 * h * k1.R, s.omega_B + 0.5 * h * k1.omega, w);
  const Rate k3 = rate(s.v_W + 0.5 * h * k2.v, s.R_WB + 0.5 * h * k2.R, s.omega_B + 0.5 * h * k2.omega, w);
  const Rate k4 = rate(s.v_W + h * k3.v, s.R_WB + h * k3.R, s.omega_B + h * k3.omega, w);
  const double c = h / 6.0;
  s.p_W += c * (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p);
  s.v_W += c * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
  s.omega_B += c * (k1.omega + 2.0 * k2.omega + 2.0 * k3.omega + k4.omega);
  // 3. Back onto SO(3).
  s.R_WB = reorthonormalize(s.R_WB + c * (k1.R + 2.0 * k2.R + 2.0 * k3.R + k4.R));

  // 4. Exact first-order motor lag.
  s.rpm = rpm_cmd + (s.rpm - rpm_cmd) * decay;

  // 5. Ground contact: rest if the forces at the new speeds would not lift the body, else take off.
  const Eigen::Vector4d w_end = wrench(s.rpm, s.thrust_share);
  s.on_ground = false;
  if (s.p_W.z() <= params_.ground_z_m) {
    s.p_W.z() = params_.ground_z_m;
    const double lift_mps2 = (w_end[0] / airframe_.mass_kg()) * s.R_WB(2, 2) - kGravity_mps2;
    if (lift_mps2 <= 0.0) {
      s.v_W.setZero();
      s.omega_B.setZero();
      s.R_WB = level(s.R_WB);
      s.on_ground = true;
    } else {
      s.v_W.z() = std::max(s.v_W.z(), 0.0);
    }
  }
  s.a_W = s.on_ground ? Vec3::Zero() : rate(s.v_W, s.R_WB, s.omega_B, w_end).v;
}

void Dynamics::step(RigidBodyState& s, const MotorVector& throttle, double dt_s) const {
  UVSWARM_CHECK(dt_s > 0.0, "dynamics: dt must be positive");
  UVSWARM_CHECK(throttle.size() == airframe_.motor_count() && s.rpm.size() == airframe_.motor_count(),
                "dynamics: one throttle and one speed per motor");
  UVSWARM_CHECK(s.thrust_share.size() == 0 || s.thrust_share.size() == airframe_.motor_count(),
                "dynamics: no thrust share, or one per motor");
  MotorVector rpm_cmd(throttle.size());
  for (int i = 0; i < throttle.size(); ++i) rpm_cmd[i] = airframe_.rpm_from_throttle(throttle[i]);
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / params_.max_substep_s - 1e-9)));
  const double h = dt_s / n;
  for (int k = 0; k < n; ++k) substep(s, rpm_cmd, h);
}

Vec3 Dynamics::specific_force_B(const RigidBodyState& s) const {
  return s.R_WB.transpose() * (s.a_W + Vec3(0.0, 0.0, kGravity_mps2));
}

double Dynamics::kinetic_energy_J(const RigidBodyState& s) const {
  return 0.5 * airframe_.mass_kg() * s.v_W.squaredNorm() +
         0.5 * s.omega_B.dot(airframe_.inertia_B() * s.omega_B);
}

}  // namespace uvswarm::flight
