// Sensor models: their statistics against the documented parameters (IMU white noise, GNSS bias
// sigma, smoothness and white noise, AHRS error sigma), the range finder's geometry, and that each
// sample draws a fixed count of random numbers.
#include "uvswarm/flight/sensor_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace uvswarm::flight {
namespace {

// Sample standard deviation.
double stddev(const std::vector<double>& x) {
  double m = 0.0, s = 0.0;
  for (double v : x) m += v;
  m /= x.size();
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / (x.size() - 1));
}

const Dynamics& f550_dynamics() {
  static const Dynamics d{Airframe(f550())};
  return d;
}

TEST(Imu, WhiteNoiseIsTheDensityOverRootDt) {
  // No bias terms: the accelerometer at rest reads +g z_B with sigma 4e-3 / sqrt(0.01) = 0.04 m/s²,
  // the gyro 3.39e-4 / sqrt(0.01) = 3.39e-3 rad/s. 20,000 samples: sigma within 3 % (its own
  // standard error is 0.5 %).
  ImuParams p;
  p.gyro_bias_random_walk = p.gyro_turn_on_bias_sigma = 0.0;
  p.accel_bias_random_walk = p.accel_turn_on_bias_sigma = 0.0;
  const ImuModel imu(p);
  world::Rng rng(3, 0, 1);
  ImuState state = imu.initial_state(rng);
  const RigidBodyState s = f550_dynamics().resting(Vec3::Zero(), 0.0);
  std::vector<double> az, gx;
  double mean_az = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const ImuSample x = imu.sample(f550_dynamics(), s, 0.01 * k, 0.01, state, rng);
    az.push_back(x.accel_B.z());
    gx.push_back(x.gyro_B.x());
    mean_az += x.accel_B.z() / 20000.0;
  }
  EXPECT_NEAR(mean_az, kGravity_mps2, 0.002);
  EXPECT_NEAR(stddev(az), 0.04, 0.03 * 0.04);
  EXPECT_NEAR(stddev(gx), 3.3937e-3, 0.03 * 3.3937e-3);
}

TEST(Gnss, BiasIsMetresLevelSmoothAndTheWhiteNoiseIsCentimetres) {
  const GnssModel gnss;
  const RigidBodyState s = f550_dynamics().hovering(Vec3(0, 0, 10), 0.0);
  // Stationary sigma over 400 independent receivers after 600 s (twice the driver's time constant):
  // 1.5 m horizontal, 3.0 m vertical, within 10 % (standard error ~4 %).
  std::vector<double> bx, bz, drift, white;
  for (int agent = 0; agent < 400; ++agent) {
    world::Rng rng(5, agent, 2);
    GnssState state = gnss.initial_state(rng);
    Vec3 previous_bias = state.bias_W;
    for (int k = 0; k < 6000; ++k) {
      const GnssSample fix = gnss.sample(s, 0.1 * k, 0.1, state, rng);
      if (agent < 10) {
        drift.push_back((state.bias_W.x() - previous_bias.x()) / 0.1);
        white.push_back(fix.p_W.x() - s.p_W.x() - state.bias_W.x());
      }
      previous_bias = state.bias_W;
    }
    bx.push_back(state.bias_W.x());
    bz.push_back(state.bias_W.z());
  }
  EXPECT_NEAR(stddev(bx), 1.5, 0.15);
  EXPECT_NEAR(stddev(bz), 3.0, 0.3);
  // Smooth: the bias drifts at sigma / sqrt(T S) = 1.5 / sqrt(300 * 30) = 1.6 cm/s.
  EXPECT_NEAR(stddev(drift), 1.5 / std::sqrt(300.0 * 30.0), 0.003);
  EXPECT_NEAR(stddev(white), 0.03, 0.002);
}

TEST(RangeFinder, TiltedRayAndLimits) {
  RangeFinderParams p;
  p.noise_sigma_m = 0.0;
  p.outlier_probability = 0.0;
  const RangeFinderModel range(p);
  world::Rng rng(1, 0, 3);
  RigidBodyState s = f550_dynamics().hovering(Vec3(0, 0, 4), 0.0);
  s.R_WB = rotation_from_vector(Vec3(0.4, 0.0, 0.0));
  RangeSample r = range.sample(s, 0.0, 0.0, rng);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.range_m, 4.0 / std::cos(0.4), 1e-12);
  s.R_WB = rotation_from_vector(Vec3(0.6, 0.0, 0.0));  // beyond 30 deg: no return
  EXPECT_FALSE(range.sample(s, 0.0, 0.0, rng).valid);
  s.R_WB.setIdentity();
  s.p_W.z() = 50.0;  // beyond 40 m
  EXPECT_FALSE(range.sample(s, 0.0, 0.0, rng).valid);
}

TEST(Sensors, EverySampleDrawsTheSameCountOfNumbers) {
  // A return that is invalid (too far) consumes the same draws as a valid one.
  const RangeFinderModel range;
  world::Rng a(1, 0, 3), b(1, 0, 3);
  RigidBodyState near = f550_dynamics().hovering(Vec3(0, 0, 4), 0.0), far = near;
  far.p_W.z() = 100.0;
  range.sample(near, 0.0, 0.0, a);
  range.sample(far, 0.0, 0.0, b);
  EXPECT_EQ(a.next(), b.next());
}

TEST(Ahrs, ErrorSigmaIsTheDocumentedOne) {
  const AhrsModel ahrs;
  std::vector<double> roll, yaw;
  const RigidBodyState s = f550_dynamics().hovering(Vec3(0, 0, 4), 0.0);
  for (int agent = 0; agent < 2000; ++agent) {
    world::Rng rng(9, agent, 4);
    AhrsState state = ahrs.initial_state(rng);
    const AttitudeSample x = ahrs.sample(s, 0.0, 0.01, state, rng);
    EXPECT_LT((x.R_WB.transpose() * x.R_WB - Mat3::Identity()).norm(), 1e-12);
    roll.push_back(std::atan2(x.R_WB(2, 1), x.R_WB(2, 2)));
    yaw.push_back(std::atan2(x.R_WB(1, 0), x.R_WB(0, 0)));
  }
  EXPECT_NEAR(stddev(roll), 0.3 * M_PI / 180.0, 0.05 * 0.3 * M_PI / 180.0);
  EXPECT_NEAR(stddev(yaw), 1.5 * M_PI / 180.0, 0.05 * 1.5 * M_PI / 180.0);
}

}  // namespace
}  // namespace uvswarm::flight
