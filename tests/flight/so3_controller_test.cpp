// The SO(3) controller: its algebra (hover, heading projection, tilt and rate limits, feed-forward,
// anti-windup) and the closed loop (dynamics + sensors + estimator + SO(3) + autopilot): hover with
// sensor noise, a 5 m step with a jerk-limited reference.
#include "uvswarm/flight/so3_controller.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "closed_loop.hpp"
#include "uvswarm/flight/mpc.hpp"

namespace uvswarm::flight {
namespace {

constexpr double kDeg = M_PI / 180.0;

So3Output run_once(const So3Controller& c, const ControlReference& ref, const Vec3& p, const Vec3& v, const Mat3& R,
                   So3State* state_in = nullptr) {
  So3State local;
  So3State& state = state_in ? *state_in : local;
  So3Output out;
  c.step(ref, p, v, R, 0.01, state, out);
  return out;
}

TEST(So3Controller, HoverAtTheReferenceAsksForTheWeightAndNoRates) {
  const Airframe f550_frame(f550());
  const So3Controller c(So3Params::for_airframe(f550_frame));
  ControlReference ref;
  ref.p_W = {1, 2, 3};
  ref.heading_rad = 0.7;
  const So3Output out = run_once(c, ref, ref.p_W, Vec3::Zero(), geometry::yaw_matrix(0.7));
  EXPECT_NEAR(out.command.thrust_N, 2.3 * kGravity_mps2, 1e-9);
  EXPECT_LT(out.command.omega_B.norm(), 1e-12);
  EXPECT_LT(out.a_desired_W.norm(), 1e-12);
  EXPECT_LT((out.R_WB_desired - geometry::yaw_matrix(0.7)).norm(), 1e-12);
}

TEST(So3Controller, HeadingProjectionKeepsTheHeadingForAnyTilt) {
  const So3Controller c(So3Params::for_airframe(Airframe(f550())));
  for (double heading : {-3.0, -1.2, 0.0, 0.4, 2.9})
    for (const Vec3& a : {Vec3(3, 0, 0), Vec3(0, -4, 1), Vec3(2, 2, -3), Vec3(-5, 1, 2)}) {
      ControlReference ref;
      ref.a_W = a;
      ref.heading_rad = heading;
      const So3Output out = run_once(c, ref, Vec3::Zero(), Vec3::Zero(), Mat3::Identity());
      const Mat3& Rd = out.R_WB_desired;
      EXPECT_LT((Rd.transpose() * Rd - Mat3::Identity()).norm(), 1e-12);
      EXPECT_NEAR(Rd.determinant(), 1.0, 1e-12);
      EXPECT_NEAR(geometry::wrap_angle(heading_of(Rd) - heading), 0.0, 1e-12) << heading;
      // b3d along the desired force m (a + g e3) (no limit active at these accelerations).
      EXPECT_LT((Rd.col(2) - (a + Vec3(0, 0, kGravity_mps2)).normalized()).norm(), 1e-12);
      EXPECT_NEAR(out.a_desired_W.x(), a.x(), 1e-9);
    }
}

TEST(So3Controller, TiltLimitKeepsTheVerticalForceAndCapsTheAngleAt60Degrees) {
  const So3Controller c(So3Params::for_airframe(Airframe(f550())));
  ControlReference ref;
  ref.a_W = {40, 0, 0};  // would need 76 deg
  const So3Output out = run_once(c, ref, Vec3::Zero(), Vec3::Zero(), Mat3::Identity());
  EXPECT_TRUE(out.tilt_limited);
  const double tilt = std::acos(out.R_WB_desired(2, 2));
  EXPECT_NEAR(tilt, 60.0 * kDeg, 1e-9);
  EXPECT_NEAR(out.a_desired_W.z(), 0.0, 1e-9);  // vertical part kept: still holds the weight
}

TEST(So3Controller, AttitudeErrorGivesRestoringRatesWithinTheLimits) {
  const So3Controller c(So3Params::for_airframe(Airframe(f550())));
  ControlReference ref;
  // Body rolled +0.1 rad about x: the controller rolls back at kq * 0.1 (small-angle).
  const Mat3 R = rotation_from_vector(Vec3(0.1, 0, 0));
  So3Output out = run_once(c, ref, Vec3::Zero(), Vec3::Zero(), R);
  EXPECT_NEAR(out.command.omega_B.x(), -5.0 * std::sin(0.1), 1e-3);
  EXPECT_NEAR(out.command.omega_B.y(), 0.0, 1e-9);
  // Yaw error of 3 rad: the yaw rate saturates at 10 rad/s.
  So3Params p = So3Params::for_airframe(Airframe(f550()));
  p.kq = {50, 50, 50};
  const So3Controller fast(p);
  ref.heading_rad = 1.5;
  out = run_once(fast, ref, Vec3::Zero(), Vec3::Zero(), Mat3::Identity());
  EXPECT_NEAR(out.command.omega_B.z(), 10.0, 1e-12);
}

TEST(So3Controller, FeedForwardMatchesTheRateOfTheDesiredAttitude) {
  // Finite differences of R_d along a reference with jerk and heading rate equal the feed-forward.
  const So3Controller c(So3Params::for_airframe(Airframe(f550())));
  ControlReference ref;
  ref.a_W = {1.0, -0.5, 0.3};
  ref.j_W = {2.0, 1.0, -0.5};
  ref.heading_rad = 0.3;
  ref.heading_rate_radps = 0.4;
  const double h = 1e-6;
  const So3Output a = run_once(c, ref, Vec3::Zero(), Vec3::Zero(), Mat3::Identity());
  ControlReference later = ref;
  later.a_W += h * ref.j_W;
  later.heading_rad += h * ref.heading_rate_radps;
  const So3Output b = run_once(c, later, Vec3::Zero(), Vec3::Zero(), Mat3::Identity());
  // omega of R_d in its own frame: R_dᵀ dR_d/dt = [omega]x.
  const Mat3 W = a.R_WB_desired.transpose() * (b.R_WB_desired - a.R_WB_desired) / h;
  const Vec3 omega_fd(W(2, 1), W(0, 2), W(1, 0));
  // At R = R_d the feedback vanishes, so the command is the feed-forward.
  const So3Output at = run_once(c, ref, Vec3::Zero(), Vec3::Zero(), a.R_WB_desired);
  EXPECT_LT((at.command.omega_B - omega_fd).norm(), 1e-4) << at.command.omega_B.transpose() << " vs "
                                                          << omega_fd.transpose();
}

TEST(So3Controller, IntegratorsAreClampedAndFrozenWhileSaturated) {
  const So3Controller c(So3Params::for_airframe(Airframe(f550())));
  So3State state;
  ControlReference ref;
  ref.p_W = {0.5, 0, 0};
  for (int i = 0; i < 10000; ++i) run_once(c, ref, Vec3::Zero(), Vec3::Zero(), Mat3::Identity(), &state);
  EXPECT_NEAR(state.integral_mps2.x(), 2.0, 1e-12);  // clamped at the limit
  // A tilt-limited step does not integrate.
  So3State frozen;
  ref.p_W = {100, 0, 0};
  const So3Output out = run_once(c, ref, Vec3::Zero(), Vec3::Zero(), Mat3::Identity(), &frozen);
  EXPECT_TRUE(out.tilt_limited);
  EXPECT_EQ(frozen.integral_mps2, Vec3::Zero());
}

// ---- Closed loop ----------------------------------------------------------------------------------

using test::ClosedLoop;

// Hover: the UAV holds the point where its estimator put it at take-over (the first GNSS fix),
// with every sensor's noise and bias. The criterion is about the control loop, not the absolute
// position: with a GNSS bias of metres, the truth cannot be within 0.1 m of a point defined in the
// GNSS frame. So the error is measured in the estimator's frame: truth + the GNSS bias of the
// moment (known to the test) - reference, i.e. the estimator's noise and the control error
// together, 3D RMS over 60 s after a 5 s settle. Also reported: the control error alone,
// |estimate - reference|.
void hover_test(const AirframeParams& airframe, bool range_finder, std::uint64_t seed) {
  test::LoopOptions options;
  options.seed = seed;
  options.range_finder = range_finder;
  ClosedLoop loop(airframe, Vec3(0, 0, 5), 0.3, options);
  ControlReference ref;
  ref.heading_rad = 0.3;
  loop.step(ref);  // First tick: the estimator initialises at the first fix.
  ref.p_W = loop.estimate().p_W;
  if (range_finder) ref.p_W.z() = 5.0;
  double sum_sq = 0.0, sum_sq_control = 0.0, max_err = 0.0;
  long n = 0;
  for (int k = 1; k < 6500; ++k) {
    loop.step(ref);
    if (k < 500) continue;
    const Vec3 err = loop.truth_in_estimate_frame() - ref.p_W;
    sum_sq += err.squaredNorm();
    sum_sq_control += (loop.estimate().p_W - ref.p_W).squaredNorm();
    max_err = std::max(max_err, err.norm());
    ++n;
  }
  const double rms = std::sqrt(sum_sq / n), rms_control = std::sqrt(sum_sq_control / n);
  std::printf("[ measured ] hover %s%s seed %llu: RMS %.4f m (estimator frame), control %.4f m, max %.3f m; "
              "absolute offset %.2f m (the GNSS bias)\n",
              airframe.name.c_str(), range_finder ? " +range" : "", static_cast<unsigned long long>(seed), rms,
              rms_control, max_err, (loop.truth().p_W - ref.p_W).norm());
  EXPECT_LT(rms, 0.1);
  EXPECT_LT(rms_control, 0.1);
  EXPECT_FALSE(loop.truth().on_ground);
}

TEST(ClosedLoop, HoverHoldsPositionWithin10cmRmsWithSensorNoise) {
  for (std::uint64_t seed : {1, 2, 3}) hover_test(f550(), true, seed);
  hover_test(f550(), false, 4);
  hover_test(x500(), true, 5);
}

// A 5 m step along x (and one along z) with a jerk- and snap-limited reference (test::SmoothStep,
// the MPC's model) whose limits a 5 m step reaches: horizontal v 2 m/s, a 2 m/s², j 40 m/s³, snap
// 40 m/s⁴ (the MPC's "medium" jerk and snap); vertical 1 / 1 / 40 / 40. Range finder on. The
// truth's speed, and its acceleration as the mean over 0.1 s windows (finite differences of the
// velocity; per-tick differences carry the motors' jitter).
struct StepResponse {
  std::vector<double> v_mps;   ///< The truth's velocity along the axis at the end of each 0.1 s window.
  double v_peak = 0.0, a_peak = 0.0, ref_v_peak = 0.0, ref_a_peak = 0.0, err_at_end_m = 0.0;
};

StepResponse step_response(int axis, double v_max, double a_max, bool noise, std::uint64_t seed, double step_m = 5.0) {
  test::LoopOptions options;
  options.seed = seed;
  options.noise = noise;
  ClosedLoop loop(f550(), Vec3(0, 0, 5), 0.0, options);
  ControlReference ref;
  loop.step(ref);
  ref.p_W = loop.estimate().p_W;
  ref.p_W.z() = 5.0;
  // The profile, sampled ahead: p and v now, a and j MpcParams::feedforward_lead_s ahead (what
  // the MPC tracker hands the controller, MpcReference::a_ff_W, j_ff_W).
  constexpr int kTicks = 1000;
  const int lead = static_cast<int>(std::lround(MpcParams{}.feedforward_lead_s / ClosedLoop::kDt_s));
  test::SmoothStep profile(v_max, a_max, 40.0, 40.0);
  profile.reset(ref.p_W[axis]);
  const double target = ref.p_W[axis] + step_m;
  std::vector<std::array<double, 4>> plan;
  for (int k = 0; k < kTicks + lead; ++k) {
    profile.step(target, ClosedLoop::kDt_s);
    plan.push_back({profile.p(), profile.v(), profile.a(), profile.j()});
  }
  for (int k = 1; k < 300; ++k) loop.step(ref);  // settle
  StepResponse r;
  r.v_mps.push_back(loop.truth().v_W[axis]);
  for (int k = 0; k < kTicks; ++k) {
    ref.p_W[axis] = plan[k][0];
    ref.v_W[axis] = plan[k][1];
    ref.a_W[axis] = plan[k + lead][2];
    ref.j_W[axis] = plan[k + lead][3];
    loop.step(ref);
    r.v_peak = std::max(r.v_peak, std::abs(loop.truth().v_W[axis]));
    r.ref_v_peak = std::max(r.ref_v_peak, std::abs(plan[k][1]));
    r.ref_a_peak = std::max(r.ref_a_peak, std::abs(plan[k][2]));
    if ((k + 1) % 10 == 0) {
      r.a_peak = std::max(r.a_peak, std::abs((loop.truth().v_W[axis] - r.v_mps.back()) / 0.1));
      r.v_mps.push_back(loop.truth().v_W[axis]);
    }
  }
  r.err_at_end_m = std::abs(loop.estimate().p_W[axis] - target);
  return r;
}

// The acceptance, on the response itself: without sensor noise the truth's peak speed and
// acceleration stay within 5 % of v_max and a_max. (Before the feed-forward lead and the rate
// feed-forward: a 23 % over in x, 16 % in z.)
TEST(ClosedLoop, FiveMetreStepRespectsVmaxAndAmaxWithin5Percent) {
  for (int axis : {0, 1, 2}) {
    const double lim = axis == 2 ? 1.0 : 2.0;
    const StepResponse r = step_response(axis, lim, lim, false, 1);
    std::printf("[ measured ] 5 m step axis %d, no noise: peak |v| %.3f m/s (v_max %.1f), peak |a| %.3f m/s^2 (a_max %.1f), "
                "final error %.3f m\n", axis, r.v_peak, lim, r.a_peak, lim, r.err_at_end_m);
    EXPECT_LE(r.ref_v_peak, lim + 1e-12);
    EXPECT_LE(r.ref_a_peak, lim + 1e-12);
    EXPECT_GT(r.v_peak, 0.95 * lim);  // the profile really reaches its limits
    EXPECT_LE(r.v_peak, 1.05 * lim);
    EXPECT_LE(r.a_peak, 1.05 * lim);
    EXPECT_LT(r.err_at_end_m, 0.02);
  }
}

// With sensor noise. The GNSS noise, through REFERENCE's estimator (velocity RMSE ~0.1 m/s) and the
// velocity gain, shakes the hovering UAV by up to ~0.6 m/s² in 0.1 s windows (measured here: the
// same seeds with a 0 m step), so one run's peak is a_max plus that jitter and cannot be within 5 %.
// What the step itself does is the mean response over the seeds (the noise averages out): its peak
// speed and acceleration are held to 5 %. Each run's peak speed is held to 5 % too; each run's peak
// acceleration only to a_max + 1.25 x its own hover jitter (a regression guard, not the line).
TEST(ClosedLoop, FiveMetreStepWithSensorNoiseMeanResponseWithin5Percent) {
  constexpr int kSeeds = 200;
  for (int axis : {0, 2}) {
    const double lim = axis == 2 ? 1.0 : 2.0;
    std::vector<double> mean_v;
    double worst_a = 0.0, worst_v = 0.0, worst_floor = 0.0, worst_v_floor = 0.0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      const StepResponse r = step_response(axis, lim, lim, true, seed);
      const StepResponse hover = step_response(axis, lim, lim, true, seed, 0.0);
      if (mean_v.empty()) mean_v.assign(r.v_mps.size(), 0.0);
      for (std::size_t i = 0; i < r.v_mps.size(); ++i) mean_v[i] += r.v_mps[i] / kSeeds;
      EXPECT_LE(r.v_peak, lim + 1.25 * hover.v_peak) << "seed " << seed;
      EXPECT_LE(r.a_peak, lim + 1.25 * hover.a_peak) << "seed " << seed;
      EXPECT_LT(r.err_at_end_m, 0.1) << "seed " << seed;
      worst_a = std::max(worst_a, r.a_peak);
      worst_v = std::max(worst_v, r.v_peak);
      worst_floor = std::max(worst_floor, hover.a_peak);
      worst_v_floor = std::max(worst_v_floor, hover.v_peak);
    }
    double mean_v_peak = 0.0, mean_a_peak = 0.0;
    for (std::size_t i = 0; i < mean_v.size(); ++i) {
      mean_v_peak = std::max(mean_v_peak, std::abs(mean_v[i]));
      if (i > 0) mean_a_peak = std::max(mean_a_peak, std::abs(mean_v[i] - mean_v[i - 1]) / 0.1);
    }
    std::printf("[ measured ] 5 m step axis %d, noise, %d seeds: mean response peak |v| %.3f m/s, peak |a| %.3f m/s^2 "
                "(limits %.1f); single runs: peak |v| up to %.3f, peak |a| up to %.3f; hovering: |v| up to %.3f, |a| up to %.3f\n",
                axis, kSeeds, mean_v_peak, mean_a_peak, lim, worst_v, worst_a, worst_v_floor, worst_floor);
    EXPECT_LE(mean_v_peak, 1.05 * lim);
    EXPECT_LE(mean_a_peak, 1.05 * lim);
  }
}

// Take-off from the ground to 5 m and landing (part of every `full` run): resting at idle on the
// ground, the reference climbs to 5 m (jerk-limited, 1 m/s, 1 m/s²), holds, descends to the ground
// and then asks for 0.5 m below it, which presses the UAV onto its legs: it rests and stays put.
TEST(ClosedLoop, TakesOffHoversAndLandsToRest) {
  test::LoopOptions options;
  options.seed = 31;
  ClosedLoop loop(f550(), Vec3(2, 3, 0), 0.5, options);
  ASSERT_TRUE(loop.truth().on_ground);
  ControlReference ref;
  ref.heading_rad = 0.5;
  loop.step(ref);
  ref.p_W = loop.estimate().p_W;
  test::SmoothStep climb(1.0, 1.0, 40.0, 40.0);
  climb.reset(ref.p_W.z());
  auto fly_to = [&](double z, int ticks) {
    for (int k = 0; k < ticks; ++k) {
      climb.step(z, ClosedLoop::kDt_s);
      ref.p_W.z() = climb.p(), ref.v_W.z() = climb.v(), ref.a_W.z() = climb.a(), ref.j_W.z() = climb.j();
      loop.step(ref);
    }
  };
  fly_to(5.0, 1500);
  EXPECT_FALSE(loop.truth().on_ground);
  EXPECT_NEAR(loop.truth().p_W.z(), 5.0, 0.1);
  EXPECT_NEAR(geometry::wrap_angle(heading_of(loop.truth().R_WB) - 0.5), 0.0, 0.1);  // AHRS yaw error: 1.5 deg sigma
  fly_to(0.0, 1500);
  fly_to(-0.5, 500);
  EXPECT_TRUE(loop.truth().on_ground);
  const Vec3 landed = loop.truth().p_W;
  fly_to(-0.5, 500);
  EXPECT_TRUE(loop.truth().on_ground);
  EXPECT_LT((loop.truth().p_W - landed).norm(), 1e-12) << (loop.truth().p_W - landed).transpose();
  EXPECT_NEAR(landed.z(), 0.0, 0.0);
  std::printf("[ measured ] take-off/landing: landed %.2f m from the take-off point (the GNSS bias drifted)\n",
              (landed - Vec3(2, 3, 0)).norm());
}

// ---- With the MPC tracker -------------------------------------------------------------------------

ControlReference from_mpc(const MpcReference& m) {
  ControlReference r;
  r.p_W = m.p_W;
  r.v_W = m.v_W;
  r.a_W = m.a_ff_W;  // as agent::FlightStack: the feed-forward taken MpcParams::feedforward_lead_s ahead
  r.j_W = m.j_ff_W;
  r.heading_rad = m.heading_rad;
  r.heading_rate_radps = m.heading_rate_radps;
  return r;
}

// The acceptance: a figure-eight at 2 m/s tracked with position RMSE <= 0.15 m against the
// MPC's reference. Lissajous x = A sin(w t), y = A/2 sin(2 w t) about the hover point, A = 6 m,
// w = 2 / (A sqrt 2) (2 m/s at the crossing, the fastest point; 0.67 m/s² at most), 5 m up, heading
// 0, the MPC's default ("medium") constraints. The MPC gets the trajectory sampled at its node
// times every tick. Error: the truth in the estimator's frame (truth + GNSS bias) against the MPC's
// reference, 3D, over the second lap (the first brings the MPC onto the curve). Noise on.
TEST(ClosedLoopWithMpc, FigureEightAt2mpsTrackedWithin15cmRms) {
  test::LoopOptions options;
  options.seed = 21;
  ClosedLoop loop(f550(), Vec3(0, 0, 5), 0.0, options);
  ControlReference hold;
  loop.step(hold);
  Vec3 centre = loop.estimate().p_W;
  centre.z() = 5.0;
  MpcTracker mpc;
  mpc.reset(centre, 0.0);
  const double A = 6.0, w = 2.0 / (A * std::sqrt(2.0)), lap_s = 2.0 * M_PI / w;
  auto curve = [&](double t) { return Vec3(centre.x() + A * std::sin(w * t), centre.y() + 0.5 * A * std::sin(2.0 * w * t), 5.0); };
  std::vector<Vec3> samples(mpc.params().horizon_steps);
  std::vector<double> headings(mpc.params().horizon_steps, 0.0);
  double sum_sq = 0.0, sum_sq_control = 0.0, v_peak = 0.0;
  long n = 0;
  const int ticks = static_cast<int>(std::round(2.0 * lap_s / ClosedLoop::kDt_s));
  for (int k = 0; k < ticks; ++k) {
    const double t = k * ClosedLoop::kDt_s;
    const auto nodes = mpc.node_times_s();
    for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = curve(t + nodes[i]);
    mpc.set_trajectory(samples, headings);
    const MpcReference& m = mpc.step(ClosedLoop::kDt_s);
    loop.step(from_mpc(m));
    if (t < lap_s) continue;
    sum_sq += (loop.truth_in_estimate_frame() - m.p_W).squaredNorm();
    sum_sq_control += (loop.estimate().p_W - m.p_W).squaredNorm();
    v_peak = std::max(v_peak, loop.truth().v_W.norm());
    ++n;
  }
  const double rms = std::sqrt(sum_sq / n), rms_control = std::sqrt(sum_sq_control / n);
  std::printf("[ measured ] figure-eight (A %.0f m, lap %.1f s, 2 m/s peak): RMSE %.4f m against the MPC reference "
              "(estimator frame), control %.4f m, peak speed %.2f m/s\n",
              A, lap_s, rms, rms_control, v_peak);
  EXPECT_LT(rms, 0.15);
  EXPECT_GT(v_peak, 1.8);
}

}  // namespace
}  // namespace uvswarm::flight
