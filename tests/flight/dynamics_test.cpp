// The rigid-body dynamics: physical properties after stepping (free fall, terminal velocity, hover
// equilibrium, torque-free rotation, exact motor lag, reaction torque, ground contact).
#include "uvswarm/flight/dynamics.hpp"
#include "uvswarm/flight/sensor_models.hpp"  // rotation_from_vector

#include <gtest/gtest.h>

#include <cmath>

namespace uvswarm::flight {
namespace {

// An f550 whose motors produce nothing at throttle 0 (rpm_min = 0), optionally without drag.
AirframeParams unpowered(bool drag) {
  AirframeParams p = f550();
  p.rpm_min = 0.0;
  if (!drag) p.drag_coefficient = 0.0;
  return p;
}

MotorVector throttles(const Airframe& a, double u) { return MotorVector::Constant(a.motor_count(), u); }

TEST(Dynamics, FreeFallIsExactWithoutDrag) {
  // RK4 integrates a constant acceleration exactly: p = p0 + v0 t - g t²/2 to rounding.
  const Dynamics d{Airframe(unpowered(false))};
  RigidBodyState s = d.hovering(Vec3(0, 0, 1000), 0.0);
  s.rpm.setZero();
  s.v_W = {1.0, -2.0, 3.0};
  const MotorVector off = throttles(d.airframe(), 0.0);
  for (int k = 0; k < 500; ++k) d.step(s, off, 0.01);
  const double t = 5.0;
  EXPECT_NEAR(s.p_W.x(), 1.0 * t, 1e-9);
  EXPECT_NEAR(s.p_W.y(), -2.0 * t, 1e-9);
  EXPECT_NEAR(s.p_W.z(), 1000.0 + 3.0 * t - 0.5 * kGravity_mps2 * t * t, 1e-9);
  EXPECT_NEAR(s.v_W.z(), 3.0 - kGravity_mps2 * t, 1e-9);
  // The accelerometer reads nothing in free fall.
  EXPECT_LT(d.specific_force_B(s).norm(), 1e-9);
}

TEST(Dynamics, FallWithDragReachesTheTerminalVelocity) {
  // c_d pi l² v² = m g: v_t = sqrt(m g / (c_d pi l²)) = 18.12 m/s for the f550.
  const Airframe a(unpowered(true));
  const Dynamics d(a);
  RigidBodyState s = d.hovering(Vec3(0, 0, 5000), 0.0);
  s.rpm.setZero();
  const MotorVector off = throttles(a, 0.0);
  for (int k = 0; k < 6000; ++k) d.step(s, off, 0.01);
  const double v_t = std::sqrt(a.mass_kg() * kGravity_mps2 / (0.30 * M_PI * 0.27 * 0.27));
  EXPECT_NEAR(-s.v_W.z(), v_t, 1e-6 * v_t);
  EXPECT_NEAR(v_t, 18.12, 0.01);
}

TEST(Dynamics, HoverThrustHoldsTheBodyStill) {
  // Every motor at the hover speed: thrust = weight, no torque (the spins cancel), nothing moves.
  const Airframe a(f550());
  const Dynamics d(a);
  RigidBodyState s = d.hovering(Vec3(1, 2, 10), 0.4);
  const Eigen::Vector4d w = d.wrench(s.rpm);
  EXPECT_NEAR(w[0], a.mass_kg() * kGravity_mps2, 1e-9);
  EXPECT_LT(w.tail<3>().norm(), 1e-12);
  const MotorVector u = throttles(a, a.hover_throttle());
  for (int k = 0; k < 1000; ++k) d.step(s, u, 0.01);
  EXPECT_LT((s.p_W - Vec3(1, 2, 10)).norm(), 1e-6);
  EXPECT_LT(s.omega_B.norm(), 1e-9);
  EXPECT_LT((s.R_WB - geometry::yaw_matrix(0.4)).norm(), 1e-9);
  EXPECT_LT((d.specific_force_B(s) - Vec3(0, 0, kGravity_mps2)).norm(), 1e-6);
}

TEST(Dynamics, TorqueFreeRotationKeepsEnergyMomentumAndOrthonormality) {
  // An asymmetric body spinning about no principal axis (the intermediate-axis case tumbles):
  // kinetic energy and the angular momentum in W, R J omega, are invariants; R stays on SO(3).
  AirframeParams p = unpowered(false);
  p.inertia_kgm2 = {0.03, 0.05, 0.08};
  const Dynamics d{Airframe(p)};
  RigidBodyState s = d.hovering(Vec3(0, 0, 1e6), 0.0);
  s.rpm.setZero();
  s.omega_B = {0.05, 3.0, 0.05};  // near the intermediate axis: it flips (growth rate 1.5/s)
  const Mat3 J = d.airframe().inertia_B();
  const double E0 = 0.5 * s.omega_B.dot(J * s.omega_B);
  const Vec3 L0 = s.R_WB * J * s.omega_B;
  const MotorVector off = throttles(d.airframe(), 0.0);
  double worst_orthonormality = 0.0, lowest_omega_y = 3.0;
  for (int k = 0; k < 2000; ++k) {  // 20 s, 4 sub-steps of 2.5 ms per tick
    d.step(s, off, 0.01);
    lowest_omega_y = std::min(lowest_omega_y, s.omega_B.y());
    worst_orthonormality = std::max(worst_orthonormality, (s.R_WB.transpose() * s.R_WB - Mat3::Identity()).norm());
  }
  const double E = 0.5 * s.omega_B.dot(J * s.omega_B);
  const Vec3 L = s.R_WB * J * s.omega_B;
  // Tolerances: RK4's local error at h = 2.5 ms and |omega| ~ 3 rad/s is ~(h omega)^5 ~ 1e-10 per
  // step, 8000 steps.
  EXPECT_LT(std::abs(E - E0) / E0, 1e-7);
  EXPECT_LT((L - L0).norm() / L0.norm(), 1e-6);
  EXPECT_LT(worst_orthonormality, 1e-13);
  EXPECT_NEAR(s.R_WB.determinant(), 1.0, 1e-13);
  // The body did tumble (the spin about y reversed): the test is not trivial.
  EXPECT_LT(lowest_omega_y, -2.0);
}

TEST(Dynamics, ReorthonormalizeRemovesSmallErrorsToSecondOrder) {
  const Mat3 R = rotation_from_vector(Vec3(0.3, -0.2, 1.1));
  const Mat3 noisy = R + 1e-5 * Mat3::Ones();
  const Mat3 fixed = reorthonormalize(noisy);
  EXPECT_LT((fixed.transpose() * fixed - Mat3::Identity()).norm(), 1e-8);  // second order in 3e-5
  EXPECT_LT((fixed - R).norm(), 1e-4);
}

TEST(Dynamics, MotorLagIsExactForAnyStep) {
  // rpm(t) = rpm_cmd + (rpm_0 - rpm_cmd) e^(-t/tau), whatever the tick and sub-step.
  const Airframe a(f550());
  for (const double dt : {0.01, 0.001, 0.037}) {
    const Dynamics d(a);
    RigidBodyState s = d.hovering(Vec3(0, 0, 100), 0.0);
    const double rpm0 = s.rpm[0];
    const MotorVector full = throttles(a, 1.0);
    double t = 0.0;
    for (int k = 0; k < 5; ++k) {
      d.step(s, full, dt);
      t += dt;
      const double expected = 9068.0 + (rpm0 - 9068.0) * std::exp(-t / 0.03);
      EXPECT_NEAR(s.rpm[0], expected, 1e-9 * expected) << "dt " << dt << " t " << t;
    }
  }
}

TEST(Dynamics, ReactionTorqueOfCounterClockwiseRotorsYawsTheBodyClockwise) {
  const Airframe a(f550());
  const Dynamics d(a);
  RigidBodyState s = d.hovering(Vec3(0, 0, 100), 0.0);
  // Speed up the counter-clockwise motors (even indices), slow the others: same total thrust.
  MotorVector rpm = s.rpm;
  for (int i = 0; i < a.motor_count(); ++i) rpm[i] *= (i % 2 == 0) ? 1.05 : std::sqrt(2.0 - 1.05 * 1.05);
  const Eigen::Vector4d w = d.wrench(rpm);
  EXPECT_NEAR(w[0], d.wrench(s.rpm)[0], 1e-9);
  EXPECT_LT(w[3], 0.0);  // about -z_B
  EXPECT_NEAR(w[1], 0.0, 1e-12);
  EXPECT_NEAR(w[2], 0.0, 1e-12);
}

TEST(Dynamics, GroundContactNoSinkingNoSlidingAndTakeOff) {
  const Airframe a(f550());
  const Dynamics d(a);
  const MotorVector idle = throttles(a, 0.0);

  // Resting at idle: nothing moves, exactly.
  RigidBodyState s = d.resting(Vec3(3, 4, 0), 1.0);
  const RigidBodyState start = s;
  for (int k = 0; k < 500; ++k) d.step(s, idle, 0.01);
  EXPECT_TRUE(s.on_ground);
  EXPECT_EQ(s.p_W, start.p_W);
  EXPECT_LT((s.R_WB - start.R_WB).norm(), 1e-15);
  EXPECT_EQ(s.v_W, Vec3::Zero());
  EXPECT_LT((d.specific_force_B(s) - Vec3(0, 0, kGravity_mps2)).norm(), 1e-12);  // the ground holds it

  // Dropped from 2 m while moving sideways and tilted: never below the ground, then stays put.
  s = d.hovering(Vec3(0, 0, 2), 0.0);
  s.v_W = {3.0, 0.0, 0.0};
  s.R_WB = geometry::yaw_matrix(0.5) * rotation_from_vector(Vec3(0.2, 0.0, 0.0));
  double lowest = 2.0;
  for (int k = 0; k < 300; ++k) {
    d.step(s, idle, 0.01);
    lowest = std::min(lowest, s.p_W.z());
  }
  EXPECT_GE(lowest, 0.0);
  EXPECT_TRUE(s.on_ground);
  const Vec3 landed = s.p_W;
  for (int k = 0; k < 300; ++k) d.step(s, idle, 0.01);
  EXPECT_EQ(s.p_W, landed);
  EXPECT_NEAR(s.R_WB(2, 2), 1.0, 1e-12);  // level on its legs
  EXPECT_NEAR(std::atan2(s.R_WB(1, 0), s.R_WB(0, 0)), 0.5, 1e-9);  // heading kept

  // Full throttle: it takes off.
  const MotorVector full = throttles(a, 1.0);
  for (int k = 0; k < 100; ++k) d.step(s, full, 0.01);
  EXPECT_FALSE(s.on_ground);
  EXPECT_GT(s.p_W.z(), 1.0);
}

}  // namespace
}  // namespace uvswarm::flight

namespace uvswarm::flight {
namespace {

TEST(DynamicsFaults, AThrustShareScalesOneMotorsThrustAndItsTorque) {
  // The wrench is linear in the motor thrusts: motor 0 at share f gives A (F with F_0 -> f F_0).
  const Dynamics d{Airframe(f550())};
  const RigidBodyState hover = d.hovering(Vec3(0, 0, 10), 0.0);
  MotorVector share = MotorVector::Ones(d.airframe().motor_count());
  EXPECT_EQ(d.wrench(hover.rpm, share), d.wrench(hover.rpm)) << "a whole share is the healthy wrench, exactly";
  EXPECT_EQ(d.wrench(hover.rpm, MotorVector()), d.wrench(hover.rpm)) << "no share: healthy";
  share[0] = 0.25;
  const double F0 = d.airframe().thrust_from_rpm(hover.rpm[0]);
  const Eigen::Vector4d lost = d.airframe().allocation().col(0) * (0.75 * F0);
  EXPECT_LT((d.wrench(hover.rpm, share) - (d.wrench(hover.rpm) - lost)).norm(), 1e-12);

  // Stepped: the healthy body hovers; the one with the damaged motor sinks and turns.
  RigidBodyState healthy = hover, damaged = hover;
  damaged.thrust_share = share;
  const MotorVector u = MotorVector::Constant(d.airframe().motor_count(), d.airframe().hover_throttle());
  for (int k = 0; k < 50; ++k) {
    d.step(healthy, u, 0.01);
    d.step(damaged, u, 0.01);
  }
  EXPECT_LT(healthy.omega_B.norm(), 1e-6);
  EXPECT_GT(damaged.omega_B.norm(), 0.1) << "the lost thrust's roll/pitch torque";
  EXPECT_LT(damaged.v_W.z(), healthy.v_W.z() - 0.05) << "an eighth of the lift is missing";
}

}  // namespace
}  // namespace uvswarm::flight
