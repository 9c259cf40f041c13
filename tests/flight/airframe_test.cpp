// Airframes: the built-ins against REFERENCE §3, the motor geometry and allocation, the airframe
// files in config/airframes/ (equal to the built-ins) and the loader's located error messages.
#include "uvswarm/flight/airframe.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>

#include "../world/test_files.hpp"

namespace uvswarm::flight {
namespace {

using test::error_of;
using test::ScratchDir;

constexpr double kDeg = M_PI / 180.0;

TEST(Airframe, F550MatchesReference) {
  const Airframe a(f550());
  EXPECT_EQ(a.name(), "f550");
  EXPECT_EQ(a.motor_count(), 6);
  // REFERENCE §3: 10 N max per motor, thrust/weight ~ 2.7, hover ~ 0.54 throttle.
  EXPECT_NEAR(a.motor_thrust_max_N(), 10.04, 0.01);
  EXPECT_NEAR(6 * a.motor_thrust_max_N() / a.hover_thrust_N(), 2.67, 0.01);
  EXPECT_NEAR(a.hover_throttle(), 0.543, 0.001);
  // J of REFERENCE §3 is the solid cylinder r = arm, h = body height (to its 3 digits).
  const Vec3 cylinder = cylinder_inertia_kgm2(2.3, 0.27, 0.10);
  EXPECT_LT((a.params().inertia_kgm2 - cylinder).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(Airframe, MotorsEvery60DegreesFrom30WithAlternatingSpins) {
  const Airframe a(f550());
  int spin_sum = 0;
  for (int i = 0; i < 6; ++i) {
    const Motor& m = a.motor(i);
    EXPECT_NEAR(m.p_B.norm(), 0.27, 1e-12);
    EXPECT_NEAR(m.p_B.z(), 0.0, 0.0);
    EXPECT_NEAR(std::remainder(std::atan2(m.p_B.y(), m.p_B.x()) / kDeg - (30.0 + 60.0 * i), 360.0), 0.0, 1e-9);
    EXPECT_EQ(m.spin, i % 2 == 0 ? +1 : -1);
    spin_sum += m.spin;
  }
  EXPECT_EQ(spin_sum, 0);
  const Airframe q(x500());
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(std::remainder(std::atan2(q.motor(i).p_B.y(), q.motor(i).p_B.x()) / kDeg - (45.0 + 90.0 * i), 360.0),
                0.0, 1e-9);
}

TEST(Airframe, AllocationFromGeometryAndTheMixerIsItsRightInverse) {
  for (const AirframeParams& p : {f550(), x500()}) {
    const Airframe a(p);
    const AllocationMatrix& A = a.allocation();
    for (int i = 0; i < a.motor_count(); ++i) {
      const Motor& m = a.motor(i);
      // Column i: the wrench of a unit thrust at motor i: [1, r x e3, -spin c_tau].
      const Vec3 torque = m.p_B.cross(Vec3::UnitZ());
      EXPECT_DOUBLE_EQ(A(0, i), 1.0);
      EXPECT_NEAR(A(1, i), torque.x(), 1e-15);
      EXPECT_NEAR(A(2, i), torque.y(), 1e-15);
      EXPECT_NEAR(A(3, i), -m.spin * p.yaw_torque_coefficient_m, 1e-15);
    }
    const Eigen::Matrix4d AM = A * a.mixer();
    EXPECT_LT((AM - Eigen::Matrix4d::Identity()).norm(), 1e-12) << p.name;
    // Collective thrust alone: equal thrusts on every motor.
    const MotorVector F = a.mixer() * Eigen::Vector4d(12.0, 0, 0, 0);
    EXPECT_LT((F.array() - 12.0 / a.motor_count()).abs().maxCoeff(), 1e-12);
  }
}

TEST(Airframe, ControlGroupTorqueIsMrsNormalisedMixerAtHover) {
  // f550: roll/pitch 3 r dF/du (sum of sin² over the six arms), yaw 6 c_tau dF/du, with
  // dF/du = 2 k_f rpm_hover (rpm_max - rpm_min).
  const Airframe a(f550());
  const double rpm_h = a.rpm_from_throttle(a.hover_throttle());
  const double dF_du = 2.0 * 1.2216e-7 * rpm_h * (9068.0 - 1360.0);
  EXPECT_NEAR(a.control_group_torque_Nm().x(), 3.0 * 0.27 * dF_du, 1e-9);
  EXPECT_NEAR(a.control_group_torque_Nm().y(), 3.0 * 0.27 * dF_du, 1e-9);
  EXPECT_NEAR(a.control_group_torque_Nm().z(), 6.0 * 0.023 * dF_du, 1e-9);
  EXPECT_NEAR(a.control_group_torque_Nm().x(), 8.46, 0.01);
}

TEST(Airframe, ThrottleThrustRoundTrip) {
  const Airframe a(x500());
  for (double u : {0.0, 0.1, 0.47, 0.9, 1.0}) {
    const double F = a.thrust_from_rpm(a.rpm_from_throttle(u));
    EXPECT_NEAR(a.throttle_from_thrust(F), u, 1e-12);
  }
  EXPECT_DOUBLE_EQ(a.throttle_from_thrust(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(a.throttle_from_thrust(1e3), 1.0);
}

void expect_same(const AirframeParams& a, const AirframeParams& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_DOUBLE_EQ(a.mass_kg, b.mass_kg);
  EXPECT_DOUBLE_EQ(a.arm_m, b.arm_m);
  EXPECT_DOUBLE_EQ(a.body_height_m, b.body_height_m);
  EXPECT_EQ(a.motor_count, b.motor_count);
  EXPECT_NEAR(a.first_motor_yaw_rad, b.first_motor_yaw_rad, 1e-15);
  EXPECT_LT((a.inertia_kgm2 - b.inertia_kgm2).norm(), 1e-12);  // the files write 12 digits
  EXPECT_DOUBLE_EQ(a.thrust_coefficient_N_per_rpm2, b.thrust_coefficient_N_per_rpm2);
  EXPECT_DOUBLE_EQ(a.rpm_min, b.rpm_min);
  EXPECT_DOUBLE_EQ(a.rpm_max, b.rpm_max);
  EXPECT_DOUBLE_EQ(a.motor_time_constant_s, b.motor_time_constant_s);
  EXPECT_DOUBLE_EQ(a.yaw_torque_coefficient_m, b.yaw_torque_coefficient_m);
  EXPECT_DOUBLE_EQ(a.drag_coefficient, b.drag_coefficient);
  EXPECT_DOUBLE_EQ(a.drag_length_m, b.drag_length_m);
}

TEST(AirframeFile, ConfigFilesEqualTheBuiltIns) {
  const std::string dir = std::string(UVSWARM_SOURCE_DIR) + "/config/airframes/";
  expect_same(load_airframe(dir + "f550.yaml"), f550());
  expect_same(load_airframe(dir + "x500.yaml"), x500());
  expect_same(airframe_by_name("f550"), f550());
  expect_same(airframe_by_name(dir + "x500.yaml"), x500());
}

TEST(AirframeFile, DefaultsAreTheF550WithTheCylinderInertia) {
  ScratchDir dir;
  const std::string path = dir.write("light.yaml", "mass_kg: 1.5\n");
  const AirframeParams p = load_airframe(path);
  EXPECT_EQ(p.name, "light");
  EXPECT_DOUBLE_EQ(p.mass_kg, 1.5);
  EXPECT_EQ(p.motor_count, 6);
  EXPECT_LT((p.inertia_kgm2 - cylinder_inertia_kgm2(1.5, 0.27, 0.10)).norm(), 1e-15);
  EXPECT_EQ(Airframe(p).motor_count(), 6);
}

TEST(AirframeFile, ErrorsNameThePlace) {
  ScratchDir dir;
  const auto load = [&](const std::string& text) {
    const std::string path = dir.write("bad.yaml", text);
    return std::make_pair(path, error_of([&] { load_airframe(path); }));
  };
  std::string path, e;
  std::tie(path, e) = load("mass_kg: 2\nmotorss: 4\n");
  EXPECT_EQ(e, path + ":2:1: unknown key 'motorss' (did you mean 'motors'?)");
  std::tie(path, e) = load("mass_kg: -2\n");
  EXPECT_EQ(e, path + ":1:10: 'mass_kg' must be in (0, 1000], got -2");
  std::tie(path, e) = load("motors: 5\n");
  EXPECT_EQ(e, path + ":1:9: 'motors' must be even (spins alternate around the frame), got 5");
  std::tie(path, e) = load("motors: 12\n");
  EXPECT_EQ(e, path + ":1:9: 'motors' must be in [4, 8], got 12");
  std::tie(path, e) = load("rpm_min: 2000\nrpm_max: 1500\n");
  EXPECT_EQ(e, path + ":2:10: 'rpm_max' must be above rpm_min (2000), got 1500");
  std::tie(path, e) = load("inertia_kgm2: [0.04, 0, 0.08]\n");
  EXPECT_EQ(e, path + ":1:15: 'inertia_kgm2' must be three positive principal moments [Jxx, Jyy, Jzz] in kg m^2");
  std::tie(path, e) = load("mass_kg: 20\nrpm_max: 3000\n");
  EXPECT_EQ(e, path + ":2:10: the motors cannot lift the airframe: 6 x k_f rpm_max^2 = 6.59664 N <= weight 196.2 N");
  std::tie(path, e) = load("mass_kg: heavy\n");
  EXPECT_EQ(e, path + ":1:10: 'mass_kg' must be a finite number, got 'heavy'");
  EXPECT_EQ(error_of([] { airframe_by_name("octo"); }),
            "octo:1:1: no such airframe: not a built-in one (f550, x500) and no such file");
  const std::string missing = (dir.path() / "none.yaml").string();
  EXPECT_EQ(error_of([&] { load_airframe(missing); }), missing + ":1:1: cannot read the file (no such file)");
}

}  // namespace
}  // namespace uvswarm::flight
