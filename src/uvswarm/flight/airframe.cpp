// Airframes: motor geometry, allocation, mixer, built-ins and the airframe file; see airframe.hpp.
#include "uvswarm/flight/airframe.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "uvswarm/geometry/check.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::flight {

namespace {

constexpr double kDeg = M_PI / 180.0;

// A number as a person would write it (6 significant digits, no trailing zeros).
std::string format(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

Vec3 cylinder_inertia_kgm2(double mass_kg, double radius_m, double height_m) {
  const double r2 = radius_m * radius_m;
  const double lateral = mass_kg * (3.0 * r2 + height_m * height_m) / 12.0;
  return {lateral, lateral, 0.5 * mass_kg * r2};
}

Airframe::Airframe(const AirframeParams& params) : params_(params) {
  const AirframeParams& p = params_;
  UVSWARM_CHECK(p.mass_kg > 0.0 && p.arm_m > 0.0 && p.body_height_m >= 0.0, "airframe: mass, arm or height out of range");
  UVSWARM_CHECK(p.motor_count >= 4 && p.motor_count <= kMaxMotors && p.motor_count % 2 == 0,
                "airframe: the motor count must be even, 4..kMaxMotors");
  UVSWARM_CHECK((p.inertia_kgm2.array() > 0.0).all(), "airframe: inertia must be positive");
  UVSWARM_CHECK(p.thrust_coefficient_N_per_rpm2 > 0.0 && p.rpm_min >= 0.0 && p.rpm_max > p.rpm_min,
                "airframe: thrust coefficient or rpm range out of range");
  UVSWARM_CHECK(p.motor_time_constant_s > 0.0 && p.yaw_torque_coefficient_m > 0.0 && p.drag_coefficient >= 0.0 &&
                    p.drag_length_m >= 0.0,
                "airframe: motor lag, yaw torque or drag out of range");

  J_ = p.inertia_kgm2.asDiagonal();
  J_inv_ = p.inertia_kgm2.cwiseInverse().asDiagonal();
  F_min_ = thrust_from_rpm(p.rpm_min);
  F_max_ = thrust_from_rpm(p.rpm_max);

  // Motors every 360/n deg on the arm circle, spins alternating (motor 0 counter-clockwise).
  const int n = p.motor_count;
  A_.resize(4, n);
  for (int i = 0; i < n; ++i) {
    const double yaw_rad = p.first_motor_yaw_rad + 2.0 * M_PI * i / n;
    motors_[i].p_B = {p.arm_m * std::cos(yaw_rad), p.arm_m * std::sin(yaw_rad), 0.0};
    motors_[i].spin = i % 2 == 0 ? +1 : -1;
    // Thrust along z_B at r_i: torque r_i x (F e3) = F (y_i, -x_i, 0); reaction -spin c_tau F about z_B.
    A_(0, i) = 1.0;
    A_(1, i) = motors_[i].p_B.y();
    A_(2, i) = -motors_[i].p_B.x();
    A_(3, i) = -motors_[i].spin * p.yaw_torque_coefficient_m;
  }

  // The mixer: the Moore-Penrose pseudo-inverse of a full-row-rank A.
  const Eigen::Matrix4d AAt = A_ * A_.transpose();
  UVSWARM_CHECK(std::abs(AAt.determinant()) > 1e-12, "airframe: the allocation matrix is rank deficient");
  M_ = A_.transpose() * AAt.inverse();

  // MRS's normalised control-group mixer, linearised at hover: rows' roll/pitch entries to unit
  // length, yaw entries to their sign; a unit of each group moves the throttles by that column, and
  // dF/du = 2 k_f rpm (rpm_max - rpm_min) at the hover speed turns it into thrusts, A into torques.
  const double u_hover = hover_throttle();
  const double dF_du = 2.0 * p.thrust_coefficient_N_per_rpm2 * rpm_from_throttle(u_hover) * (p.rpm_max - p.rpm_min);
  const double yaw_scale = M_.col(3).cwiseAbs().maxCoeff();
  MixerMatrix normalised = MixerMatrix::Zero(n, 4);
  for (int i = 0; i < n; ++i) {
    const double rp = std::hypot(M_(i, 1), M_(i, 2));
    if (rp > 0.0) {
      normalised(i, 1) = M_(i, 1) / rp;
      normalised(i, 2) = M_(i, 2) / rp;
    }
    if (std::abs(M_(i, 3)) > 1e-6 * yaw_scale) normalised(i, 3) = M_(i, 3) > 0.0 ? 1.0 : -1.0;
  }
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector4d wrench = A_ * (dF_du * normalised.col(axis + 1));
    control_group_torque_Nm_[axis] = wrench[axis + 1];
    UVSWARM_CHECK(control_group_torque_Nm_[axis] > 0.0, "airframe: a control group produces no torque");
  }
}

double Airframe::throttle_from_thrust(double thrust_N) const {
  const double F = std::clamp(thrust_N, F_min_, F_max_);
  const double rpm = std::sqrt(F / params_.thrust_coefficient_N_per_rpm2);
  return std::clamp((rpm - params_.rpm_min) / (params_.rpm_max - params_.rpm_min), 0.0, 1.0);
}

double Airframe::hover_throttle() const { return throttle_from_thrust(hover_thrust_N() / params_.motor_count); }

AirframeParams f550() {
  AirframeParams p;  // The defaults are the f550 of REFERENCE §3.
  p.name = "f550";
  return p;
}

AirframeParams x500() {
  AirframeParams p;
  p.name = "x500";
  p.mass_kg = 2.0;
  p.arm_m = 0.25;
  p.body_height_m = 0.10;
  p.motor_count = 4;
  p.first_motor_yaw_rad = 45.0 * kDeg;
  p.inertia_kgm2 = cylinder_inertia_kgm2(p.mass_kg, p.arm_m, p.body_height_m);
  p.thrust_coefficient_N_per_rpm2 = 2.7087e-7;
  p.rpm_min = 1170.0;
  p.rpm_max = 7800.0;
  p.drag_length_m = p.arm_m;
  return p;
}

AirframeParams load_airframe(const std::string& path) {
  const YAML::Node root = world::load_yaml_file(path);
  auto source = std::make_shared<world::YamlSource>();
  source->file = path;
  world::MapReader r(root, "", source);
  const AirframeParams d = f550();

  AirframeParams p;
  p.name = r.text("name", std::filesystem::path(path).stem().string());
  p.mass_kg = r.number("mass_kg", d.mass_kg, 0.0, 1000.0, /*min_exclusive=*/true);
  p.arm_m = r.number("arm_length_m", d.arm_m, 0.0, 10.0, true);
  p.body_height_m = r.number("body_height_m", d.body_height_m, 0.0, 10.0);
  p.motor_count = r.integer("motors", d.motor_count, 4, kMaxMotors);
  if (p.motor_count % 2 != 0)
    r.fail("motors", "'motors' must be even (spins alternate around the frame), got " + std::to_string(p.motor_count));
  p.first_motor_yaw_rad = r.number("first_motor_yaw_deg", d.first_motor_yaw_rad / kDeg, -360.0, 360.0) * kDeg;
  const Vec3 cylinder = cylinder_inertia_kgm2(p.mass_kg, p.arm_m, p.body_height_m);
  p.inertia_kgm2 = r.vec3("inertia_kgm2", cylinder);
  if (!(p.inertia_kgm2.array() > 0.0).all())
    r.fail("inertia_kgm2", "'inertia_kgm2' must be three positive principal moments [Jxx, Jyy, Jzz] in kg m^2");
  p.thrust_coefficient_N_per_rpm2 =
      r.number("thrust_coefficient_N_per_rpm2", d.thrust_coefficient_N_per_rpm2, 0.0, 1.0, true);
  p.rpm_min = r.number("rpm_min", d.rpm_min, 0.0, 1e6);
  p.rpm_max = r.number("rpm_max", d.rpm_max, 0.0, 1e6, true);
  if (p.rpm_max <= p.rpm_min)
    r.fail("rpm_max", "'rpm_max' must be above rpm_min (" + format(p.rpm_min) + "), got " + format(p.rpm_max));
  p.motor_time_constant_s = r.number("motor_time_constant_s", d.motor_time_constant_s, 0.0, 10.0, true);
  p.yaw_torque_coefficient_m = r.number("yaw_torque_coefficient_m", d.yaw_torque_coefficient_m, 0.0, 1.0, true);
  p.drag_coefficient = r.number("drag_coefficient", d.drag_coefficient, 0.0, 100.0);
  p.drag_length_m = r.number("drag_length_m", p.arm_m, 0.0, 10.0);
  r.finish();

  // The motors must lift the airframe, or no controller can fly it.
  const double lift_N = p.motor_count * p.thrust_coefficient_N_per_rpm2 * p.rpm_max * p.rpm_max;
  if (lift_N <= p.mass_kg * kGravity_mps2)
    r.fail(r.has("rpm_max") ? "rpm_max" : "",
           "the motors cannot lift the airframe: " + std::to_string(p.motor_count) + " x k_f rpm_max^2 = " +
               format(lift_N) + " N <= weight " + format(p.mass_kg * kGravity_mps2) + " N");
  return p;
}

AirframeParams airframe_by_name(const std::string& name_or_path) {
  if (name_or_path == "f550") return f550();
  if (name_or_path == "x500") return x500();
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec))
    throw world::InputError(name_or_path + ":1:1: no such airframe: not a built-in one (f550, x500) and no such file");
  return load_airframe(name_or_path);
}

}  // namespace uvswarm::flight
