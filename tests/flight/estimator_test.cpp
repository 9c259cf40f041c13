// The estimator: the exact discretisation, gating and re-initialisation, the median filter, and in
// the closed loop its error against the truth compared with the GNSS's own.
#include "uvswarm/flight/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "closed_loop.hpp"

namespace uvswarm::flight {
namespace {

FlightSensors at(double t_s) {
  FlightSensors s;
  s.t_s = t_s;
  s.imu.accel_B = {0, 0, kGravity_mps2};
  return s;
}

TEST(Estimator, PredictionIsTheExactLaggedInputModel) {
  // From rest at 0 with the input u = 1 m/s² through the 0.1 s lag and no further measurement:
  // a = 1 - e^(-t/tau), v = t - tau (1 - e^(-t/tau)), p = t²/2 - tau t + tau² (1 - e^(-t/tau)).
  EstimatorParams p;
  p.altitude_from_range = false;
  p.fuse_accelerometer = false;  // the three-state filter of REFERENCE §3
  const Estimator est(p);
  EstimatorState s;
  FlightSensors first = at(0.0);
  first.gnss_fresh = true;
  est.step(first, Vec3::Zero(), s);
  ASSERT_TRUE(est.estimate(s).valid);
  for (int k = 1; k <= 100; ++k) est.step(at(0.01 * k), Vec3(1.0, 0.0, 0.0), s);
  const double t = 1.0, tau = 0.1, e = std::exp(-t / tau);
  const FlightEstimate out = est.estimate(s);
  EXPECT_NEAR(out.a_W.x(), 1.0 - e, 1e-12);
  EXPECT_NEAR(out.v_W.x(), t - tau * (1.0 - e), 1e-12);
  EXPECT_NEAR(out.p_W.x(), 0.5 * t * t - tau * t + tau * tau * (1.0 - e), 1e-12);
  EXPECT_NEAR(out.p_W.y(), 0.0, 0.0);
}

TEST(Estimator, GnssBeyondTheGateIsRejectedThenReinitialisesAfterTenInARow) {
  EstimatorParams p;
  p.altitude_from_range = false;
  const Estimator est(p);
  EstimatorState s;
  for (int k = 0; k < 100; ++k) {
    FlightSensors f = at(0.01 * k);
    f.gnss_fresh = k % 10 == 0;
    est.step(f, Vec3::Zero(), s);
  }
  // A fix 5 m away: rejected on x (gate 1 m), the estimate does not move.
  for (int j = 0; j < 9; ++j) {
    FlightSensors f = at(1.0 + 0.1 * j);
    f.gnss_fresh = true;
    f.gnss.p_W = {5.0, 0.0, 0.0};
    est.step(f, Vec3::Zero(), s);
  }
  EXPECT_EQ(s.gnss_rejected, 9);
  EXPECT_NEAR(est.estimate(s).p_W.x(), 0.0, 1e-9);
  // The tenth in a row: the axis starts again at the measurement.
  FlightSensors f = at(2.0);
  f.gnss_fresh = true;
  f.gnss.p_W = {5.0, 0.0, 0.0};
  est.step(f, Vec3::Zero(), s);
  EXPECT_EQ(s.resets, 1);
  EXPECT_NEAR(est.estimate(s).p_W.x(), 5.0, 1e-12);
}

TEST(Estimator, RangeMedianFilterIgnoresASingleOutlierAndCompensatesTilt) {
  EstimatorParams p;
  p.fuse_accelerometer = false;  // the synthetic samples carry no accelerometer data
  const Estimator est(p);
  EstimatorState s;
  const Mat3 tilted = rotation_from_vector(Vec3(0.3, 0.0, 0.0));
  for (int k = 0; k < 200; ++k) {
    FlightSensors f = at(0.01 * k);
    f.attitude.R_WB = tilted;
    f.gnss_fresh = k % 10 == 0;
    f.range_fresh = true;
    f.range.valid = true;
    f.range.range_m = 3.0 / std::cos(0.3);  // 3 m up, seen along the tilted -z_B
    if (k == 150) f.range.range_m = 0.2;    // one spurious return
    est.step(f, Vec3::Zero(), s);
    if (k > 20) {
      ASSERT_NEAR(est.estimate(s).p_W.z(), 3.0, 1e-3) << "tick " << k;
    }
  }
  EXPECT_EQ(s.range_rejected, 0);  // the median removed it before the gate saw it
}

// ---- Closed loop ----------------------------------------------------------------------------------

struct ErrorStats {
  double est_rmse = 0.0;        // |p̂ - p| lateral, m
  double gnss_rmse = 0.0;       // |GNSS - p| lateral, m
  double est_vs_biased = 0.0;   // |p̂ - (p + b)| lateral, m
  double gnss_vs_biased = 0.0;  // |GNSS - (p + b)| lateral, m (the white noise)
  double vel_rmse = 0.0;        // |v̂ - v| 3D, m/s
  double z_rmse = 0.0;          // |ẑ - z|, m (range finder)
};

// A UAV flying 5 m steps back and forth along x and y for 60 s (moving most of the time), then the
// errors of the estimate and of the raw GNSS fixes against the truth.
ErrorStats flying_errors(bool fuse_accelerometer, std::uint64_t seed) {
  test::LoopOptions options;
  options.seed = seed;
  options.estimator.fuse_accelerometer = fuse_accelerometer;
  test::ClosedLoop loop(f550(), Vec3(0, 0, 5), 0.0, options);
  ControlReference ref;
  loop.step(ref);
  ref.p_W = loop.estimate().p_W;
  ref.p_W.z() = 5.0;
  const Vec3 home = ref.p_W;
  test::SmoothStep px(2.0, 2.0, 40.0, 40.0), py(2.0, 2.0, 40.0, 40.0);
  px.reset(home.x());
  py.reset(home.y());
  double se = 0, sg = 0, seb = 0, sgb = 0, sv = 0, sz = 0;
  long n = 0, ng = 0;
  for (int k = 1; k < 6000; ++k) {
    const bool out = (k / 500) % 2 == 1;
    px.step(home.x() + (out ? 5.0 : 0.0), 0.01);
    py.step(home.y() + ((k / 1000) % 2 == 1 ? 5.0 : 0.0), 0.01);
    ref.p_W.x() = px.p(), ref.v_W.x() = px.v(), ref.a_W.x() = px.a(), ref.j_W.x() = px.j();
    ref.p_W.y() = py.p(), ref.v_W.y() = py.v(), ref.a_W.y() = py.a(), ref.j_W.y() = py.j();
    loop.step(ref);
    if (k < 200) continue;
    const Vec3 p = loop.truth().p_W, b = loop.gnss_state().bias_W;
    const Vec3 p_hat = loop.estimate().p_W;
    se += (p_hat - p).head<2>().squaredNorm();
    seb += (p_hat - p - b).head<2>().squaredNorm();
    sv += (loop.estimate().v_W - loop.truth().v_W).squaredNorm();
    sz += std::pow(p_hat.z() - p.z(), 2);
    ++n;
    if (loop.sensors().gnss_fresh) {
      const Vec3 g = loop.sensors().gnss.p_W;
      // The fix was taken from the truth at the start of this tick: compare with the same truth.
      const Vec3 p_fix = p - loop.truth().v_W * test::ClosedLoop::kDt_s;
      sg += (g - p_fix).head<2>().squaredNorm();
      sgb += (g - p_fix - b).head<2>().squaredNorm();
      ++ng;
    }
  }
  return {std::sqrt(se / n), std::sqrt(sg / ng), std::sqrt(seb / n), std::sqrt(sgb / ng), std::sqrt(sv / n),
          std::sqrt(sz / n)};
}

// The estimate against the truth is no worse than the GNSS it follows (the bias, metres, cannot be
// observed from GNSS alone, so both carry it), and against the GNSS-biased truth (p + b) it is
// below the GNSS's white noise: the filter removes noise, it cannot remove the bias.
TEST(ClosedLoop, EstimatorErrorIsBelowTheGnssNoise) {
  for (std::uint64_t seed : {11, 12}) {
    const ErrorStats e = flying_errors(false, seed);  // REFERENCE's three states, GNSS only
    const ErrorStats ea = flying_errors(true, seed);  // the default: + accelerometer and its bias
    std::printf("[ measured ] estimator seed %llu (GNSS only): lateral RMSE %.3f m vs GNSS %.3f m; against truth+bias %.4f m vs "
                "GNSS white noise %.4f m; velocity RMSE %.4f m/s; z RMSE %.4f m (range finder)\n",
                static_cast<unsigned long long>(seed), e.est_rmse, e.gnss_rmse, e.est_vs_biased, e.gnss_vs_biased,
                e.vel_rmse, e.z_rmse);
    std::printf("[ measured ]   + accelerometer (default): lateral RMSE %.3f m vs GNSS %.3f m; against truth+bias "
                "%.4f m; velocity RMSE %.4f m/s; z RMSE %.4f m\n",
                ea.est_rmse, ea.gnss_rmse, ea.est_vs_biased, ea.vel_rmse, ea.z_rmse);
    // Against the truth both are dominated by the bias (1.5 m per axis): equal within 1 %.
    EXPECT_LT(e.est_rmse, 1.01 * e.gnss_rmse);
    EXPECT_LT(ea.est_rmse, 1.01 * ea.gnss_rmse);
    // Against truth + bias: below the GNSS's white noise, with and without the accelerometer.
    EXPECT_LT(e.est_vs_biased, e.gnss_vs_biased);
    EXPECT_LT(ea.est_vs_biased, ea.gnss_vs_biased);
    EXPECT_LT(ea.z_rmse, 0.05);  // the range finder's 2.5 cm noise, median-filtered
  }
}

}  // namespace
}  // namespace uvswarm::flight
