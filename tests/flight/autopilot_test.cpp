// The autopilot: the mixer (inverse of the allocation, desaturation properties over random
// wrenches) and the rate PID (scaling, saturation, the closed rate loop on the dynamics).
#include "uvswarm/flight/autopilot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "uvswarm/flight/dynamics.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::flight {
namespace {

Eigen::Vector4d wrench_of(const Airframe& a, const MixerOutput& out) { return a.allocation() * out.thrust_N; }

TEST(Mixer, InsideTheLimitsItIsTheExactInverseOfTheAllocation) {
  for (const AirframeParams& p : {f550(), x500()}) {
    const Airframe a(p);
    const Mixer mixer(a);
    MixerOutput out;
    const Vec3 torque(0.3, -0.2, 0.05);
    mixer.mix(a.hover_thrust_N(), torque, out);
    EXPECT_FALSE(out.shifted_up);
    EXPECT_DOUBLE_EQ(out.torque_scale, 1.0);
    const Eigen::Vector4d w = wrench_of(a, out);
    EXPECT_NEAR(w[0], a.hover_thrust_N(), 1e-9);
    EXPECT_LT((w.tail<3>() - torque).norm(), 1e-9);
    // The throttles ask for exactly those thrusts.
    for (int i = 0; i < a.motor_count(); ++i)
      EXPECT_NEAR(a.thrust_from_rpm(a.rpm_from_throttle(out.throttle[i])), out.thrust_N[i], 1e-9);
  }
}

TEST(Mixer, BelowIdleShiftsUpAndKeepsTheTorque) {
  const Airframe a(f550());
  const Mixer mixer(a);
  MixerOutput out;
  const Vec3 torque(0.8, 0.0, 0.0);  // at 3 N collective some motors would need negative thrust
  mixer.mix(3.0, torque, out);
  EXPECT_TRUE(out.shifted_up);
  EXPECT_DOUBLE_EQ(out.torque_scale, 1.0);
  EXPECT_GE(out.throttle.minCoeff(), 0.0);
  EXPECT_NEAR(out.throttle.minCoeff(), 0.0, 1e-12);
  const Eigen::Vector4d w = wrench_of(a, out);
  EXPECT_GT(w[0], 3.0);                          // more thrust than asked
  EXPECT_LT((w.tail<3>() - torque).norm(), 1e-9);  // the torque exact
}

TEST(Mixer, AboveFullScalesRollPitchYawDownAndKeepsTheCollective) {
  const Airframe a(f550());
  const Mixer mixer(a);
  MixerOutput out;
  const Vec3 torque(3.0, -2.0, 0.5);
  const double T = 50.0;
  mixer.mix(T, torque, out);
  EXPECT_LT(out.torque_scale, 1.0);
  EXPECT_GT(out.torque_scale, 0.0);
  EXPECT_LE(out.throttle.maxCoeff(), 1.0);
  EXPECT_NEAR(out.throttle.maxCoeff(), 1.0, 1e-12);
  const Eigen::Vector4d w = wrench_of(a, out);
  EXPECT_NEAR(w[0], T, 1e-9);
  EXPECT_LT((w.tail<3>() - out.torque_scale * torque).norm(), 1e-9);  // same direction, scaled
}

TEST(Mixer, RandomWrenchesAlwaysGiveThrottlesInRangeAndExactWrenchesWhenFeasible) {
  world::Rng rng(1, 0, 77);
  for (const AirframeParams& p : {f550(), x500()}) {
    const Airframe a(p);
    const Mixer mixer(a);
    MixerOutput out;
    int exact = 0;
    for (int k = 0; k < 2000; ++k) {
      const double T = rng.uniform() * 1.2 * a.motor_count() * a.motor_thrust_max_N();
      const Vec3 torque(4.0 * (rng.uniform() - 0.5), 4.0 * (rng.uniform() - 0.5), 1.0 * (rng.uniform() - 0.5));
      mixer.mix(T, torque, out);
      ASSERT_GE(out.throttle.minCoeff(), 0.0);
      ASSERT_LE(out.throttle.maxCoeff(), 1.0);
      // The ideal thrusts, if they are all within the motors' range, are what the mixer returns.
      const MotorVector ideal = a.mixer() * Eigen::Vector4d(T, torque.x(), torque.y(), torque.z());
      if (ideal.minCoeff() >= a.motor_thrust_min_N() && ideal.maxCoeff() <= a.motor_thrust_max_N()) {
        ++exact;
        ASSERT_LT((out.thrust_N - ideal).norm(), 1e-9);
      }
      // Whatever happened, the torque kept its direction.
      const Vec3 got = wrench_of(a, out).tail<3>();
      ASSERT_LT((got - out.torque_scale * torque).norm(), 1e-9);
    }
    EXPECT_GT(exact, 200) << p.name;  // the random set exercises both regimes
  }
}

TEST(RateController, ScaledByInertiaAndTheControlGroupTorque) {
  const Airframe a(f550());
  const Autopilot ap(a);
  AutopilotState state;
  AutopilotOutput out;
  AttitudeRateCommand cmd;
  cmd.thrust_N = a.hover_thrust_N();
  cmd.omega_B = {0.5, -0.2, 0.1};
  ap.step(cmd, Vec3::Zero(), 0.01, state, out);  // first step: no derivative
  const Vec3 J = a.inertia_B().diagonal();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(out.control_group[k], 4.0 * J[k] * cmd.omega_B[k], 1e-15);
    EXPECT_NEAR(out.torque_B[k], a.control_group_torque_Nm()[k] * out.control_group[k], 1e-12);
  }
  // Same error again: the derivative is zero; a change of error adds kd J de/dt.
  ap.step(cmd, Vec3(0.1, 0, 0), 0.01, state, out);
  EXPECT_NEAR(out.control_group.x(), J.x() * (4.0 * 0.4 + 0.04 * (-0.1 / 0.01)), 1e-12);
  // Saturation at one control-group unit.
  cmd.omega_B = {100.0, 0, 0};
  ap.step(cmd, Vec3::Zero(), 0.01, state, out);
  EXPECT_DOUBLE_EQ(out.control_group.x(), 1.0);
}

TEST(RateController, ClosedRateLoopOnTheDynamicsFollowsAStep) {
  // Hovering f550, a 1 rad/s roll-rate step: the rate loop (omega' ≈ g kp e ≈ 34 e) settles within
  // 0.15 s to 5 %, with no more than 25 % overshoot (motor lag 0.03 s, 100 Hz).
  const Airframe a(f550());
  const Dynamics d(a);
  const Autopilot ap(a);
  RigidBodyState s = d.hovering(Vec3(0, 0, 50), 0.0);
  AutopilotState state;
  AutopilotOutput out;
  AttitudeRateCommand cmd;
  cmd.thrust_N = a.hover_thrust_N();
  cmd.omega_B = {1.0, 0.0, 0.0};
  double peak = 0.0;
  for (int k = 0; k < 30; ++k) {
    ap.step(cmd, s.omega_B, 0.01, state, out);
    d.step(s, out.mixer.throttle, 0.01);
    peak = std::max(peak, s.omega_B.x());
    if (k >= 14) {
      EXPECT_NEAR(s.omega_B.x(), 1.0, 0.05) << "t " << (k + 1) * 0.01;
    }
  }
  EXPECT_LT(peak, 1.25);
  EXPECT_LT(std::abs(s.omega_B.y()), 0.01);
}

}  // namespace
}  // namespace uvswarm::flight
