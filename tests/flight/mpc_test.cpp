// The MPC tracker: its discretisation, its constraints along a horizon and in closed loop, a step
// response, velocity saturation, heading, trajectories, and no allocation per step.
#include "uvswarm/flight/mpc.hpp"

#include <gtest/gtest.h>

#include <array>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

// Counts every allocation of this test binary (test_flight: the only replacement of operator new
// in it), to check that MpcTracker::step makes none.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// GCC inlines these into std::allocator and then warns that free() meets a pointer from operator
// new; the pair is matched (operator new above is malloc).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace uvswarm::flight {
namespace {

using geometry::Vec3;

// Relative slack allowed on a bound at a node of a plan: the interior-point solution meets its
// boxes to ~1e-9 of their scale (MpcParams::qp.tol_feasibility).
constexpr double kBoundTol = 1e-6;

const AxisLimits& limits_of(const ConstraintSet& set, int axis) {
  return axis < 2 ? set.horizontal : axis == 2 ? set.vertical : set.heading;
}

// The boxes bind at the nodes. Between two nodes the snap u is constant: j is linear (no overshoot
// of its ends), a quadratic (overshoot of the larger end <= |u| h^2 / 8), v cubic (<= max|j| h^2 / 8)
// with h = dt2 = 0.2 s. A plan may end a node on a bound of a with j pointing outward, and the model,
// which replans from inside that bulge, then starts outside the box: the soft boxes keep that
// violation least, and it stays within the bulge. This is the allowance of the closed-loop checks
// (a: 10 % of a_max for all three sets; v: 10 % slow, 5 % medium, 3.75 % fast); docs/flight.md.
double a_allowance(const AxisLimits& l) { return l.snap_max * 0.2 * 0.2 / 8; }
double v_allowance(const AxisLimits& l) { return l.j_max * 0.2 * 0.2 / 8; }

void expect_within_between_nodes(const AxisState& s, const AxisLimits& l, const char* what) {
  EXPECT_LE(std::abs(s.v), l.v_max * (1 + kBoundTol) + v_allowance(l)) << what;
  EXPECT_LE(std::abs(s.a), l.a_max * (1 + kBoundTol) + a_allowance(l)) << what;
  EXPECT_LE(std::abs(s.j), l.j_max * (1 + kBoundTol)) << what;
}

TEST(MpcDiscretisation, MatchesFineStepIntegration) {
  // RK4 with 20,000 sub-steps of the continuous chain p' = v, v' = a, a' = j, j' = u (u constant).
  for (const double h : {0.01, 0.2, 1.0}) {
    const QpVec4 x0(0.3, -1.2, 0.7, 2.5);
    const double u = -3.0;
    const auto f = [u](const QpVec4& x) { return QpVec4(x(1), x(2), x(3), u); };
    QpVec4 x = x0;
    const int m = 20000;
    const double dt = h / m;
    for (int i = 0; i < m; ++i) {
      const QpVec4 k1 = f(x), k2 = f(x + dt / 2 * k1), k3 = f(x + dt / 2 * k2), k4 = f(x + dt * k3);
      x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const QpVec4 exact = chain_transition(h) * x0 + chain_input(h) * u;
    EXPECT_LE((exact - x).cwiseAbs().maxCoeff(), 1e-11 * (1 + x.cwiseAbs().maxCoeff())) << "h = " << h;
  }
  // Composition: two half steps are one step (the exact discretisation is a semigroup).
  const QpMat4 a2 = chain_transition(0.1) * chain_transition(0.1);
  EXPECT_LE((a2 - chain_transition(0.2)).cwiseAbs().maxCoeff(), 1e-15);
  const QpVec4 b2 = chain_transition(0.1) * chain_input(0.1) + chain_input(0.1);
  EXPECT_LE((b2 - chain_input(0.2)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(MpcTracker, NodeTimesAreTheNonUniformHorizon) {
  // Replanning every tick: REFERENCE's horizon, 0.01 s then 39 x 0.2 s (7.81 s).
  MpcParams every_tick;
  every_tick.replan_period_ticks = 1;
  MpcTracker mpc(every_tick);
  ASSERT_EQ(mpc.node_times_s().size(), 40u);
  EXPECT_DOUBLE_EQ(mpc.node_times_s()[0], 0.01);
  EXPECT_DOUBLE_EQ(mpc.node_times_s()[1], 0.21);
  EXPECT_NEAR(mpc.node_times_s()[39], 7.81, 1e-12);
  // The default, replans every 20 ticks aligned: the 0.2 s flown between replans is covered by
  // nodes at 0.01, 0.1 and 0.2 s, then 0.2 s steps (7.6 s).
  MpcTracker aligned;
  EXPECT_DOUBLE_EQ(aligned.node_times_s()[0], 0.01);
  EXPECT_NEAR(aligned.node_times_s()[1], 0.10, 1e-15);
  EXPECT_NEAR(aligned.node_times_s()[2], 0.20, 1e-15);
  EXPECT_NEAR(aligned.node_times_s()[3], 0.40, 1e-15);
  EXPECT_NEAR(aligned.node_times_s()[39], 7.60, 1e-12);
}

TEST(MpcTracker, PlanRespectsEveryBoxAtEveryNode) {
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> uni(-30.0, 30.0);
  for (const ConstraintSet& set : {ConstraintSet::slow(), ConstraintSet::medium(), ConstraintSet::fast()}) {
    MpcTracker mpc({}, set);
    for (int trial = 0; trial < 10; ++trial) {
      mpc.set_target(Vec3(uni(gen), uni(gen), uni(gen)), uni(gen));
      for (int k = 0; k < 71; ++k) mpc.step();  // Mid-manoeuvre states, then the last plan.
      for (int axis = 0; axis < 4; ++axis) {
        const QpSolution& plan = mpc.plan(static_cast<MpcTracker::Axis>(axis));
        ASSERT_EQ(plan.status, QpStatus::kSolved);
        const AxisLimits& l = limits_of(set, axis);
        for (int i = 0; i < 40; ++i) {
          // The snap box is hard; a state box may only be exceeded by the violation sigma the
          // solver reports (where the model started just outside it), within the bulge.
          EXPECT_LE(std::abs(plan.u[i]), l.snap_max * (1 + kBoundTol));
          const QpVec5 sigma = plan.sigma_lb[i].cwiseMax(plan.sigma_ub[i]);
          const QpVec4& x = plan.x[i + 1];
          EXPECT_LE(std::abs(x(1)), l.v_max * (1 + kBoundTol) + sigma(2)) << "node " << i + 1;
          EXPECT_LE(std::abs(x(2)), l.a_max * (1 + kBoundTol) + sigma(3)) << "node " << i + 1;
          EXPECT_LE(std::abs(x(3)), l.j_max * (1 + kBoundTol) + sigma(4)) << "node " << i + 1;
          EXPECT_LE(sigma(2), v_allowance(l)) << "node " << i + 1;
          EXPECT_LE(sigma(3), a_allowance(l)) << "node " << i + 1;
          EXPECT_LE(sigma(4), kBoundTol * l.j_max) << "node " << i + 1;  // j: no bulge.
        }
      }
    }
    EXPECT_EQ(mpc.stats().failures, 0);
  }
}

TEST(MpcTracker, ClosedLoopStaysWithinTheBoxesAtEveryStep) {
  // 60 s of targets that jump every 1.5 s, some far, braking toggled at the jumps.
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  MpcTracker mpc({}, ConstraintSet::medium());
  ConstraintSet set = ConstraintSet::medium();
  for (int k = 0; k < 6000; ++k) {
    if (k % 150 == 0) {
      const double reach = (k / 150) % 3 == 0 ? 50.0 : 3.0;  // Far targets and near ones.
      mpc.set_target(mpc.reference().p_W + reach * Vec3(uni(gen), uni(gen), uni(gen)), 3 * uni(gen));
      mpc.set_braking(uni(gen) > 0);
    }
    mpc.step();
    for (int axis = 0; axis < 4; ++axis)
      expect_within_between_nodes(mpc.axis_state(static_cast<MpcTracker::Axis>(axis)), limits_of(set, axis),
                                  "closed loop");
    if (HasFailure()) FAIL() << "at step " << k;
  }
  EXPECT_EQ(mpc.stats().failures, 0);
  std::printf("closed loop: %ld axis QPs, mean %.1f, max %d iterations, %ld QPs with a softened box\n", mpc.stats().solves,
              static_cast<double>(mpc.stats().iterations) / mpc.stats().solves, mpc.stats().max_iterations,
              mpc.stats().softened);
}

// The supervisor's prediction: the model's own future along the plan it flies between replans.
TEST(MpcTracker, PredictedPositionsAreThePlanTheModelFlies) {
  MpcTracker mpc;
  mpc.set_target({5, 0, 1}, 0.0);
  mpc.step();  // Solves.
  std::array<Vec3, 10> ahead;
  mpc.predict_positions(0.01, ahead);
  for (std::size_t k = 0; k < ahead.size(); ++k) {  // No replan within these 10 ticks.
    const MpcReference& r = mpc.step();
    EXPECT_LT((r.p_W - ahead[k]).norm(), 1e-9) << k;
  }
  std::array<Vec3, 40> horizon;
  mpc.predict_positions(0.2, horizon);
  for (const Vec3& p : horizon) EXPECT_LT(p.x(), 5.05);  // The plan's own slight overshoot, no more.
  EXPECT_LT(horizon[4].x(), 2.5);                       // 1 s ahead: under way (2 m/s^2 from rest).
  EXPECT_NEAR(horizon.back().x(), 5.0, 0.05);  // 8 s ahead: arrived.
  EXPECT_NEAR(horizon.back().z(), 1.0, 0.05);
}

TEST(MpcTracker, FiveMetreStepRespectsMediumLimitsAndSettles) {
  // Defaults: braking on, replans at 5 Hz. Settled: within 2 cm and 2 cm/s from then on.
  for (int axis = 0; axis < 3; ++axis) {
    const ConstraintSet medium = ConstraintSet::medium();
    MpcTracker mpc({}, medium);
    Vec3 goal = Vec3::Zero();
    goal(axis) = 5.0;
    mpc.set_target(goal, 0.0);
    const AxisLimits& l = limits_of(medium, axis);
    double v_peak = 0, a_peak = 0, p_peak = 0, settle_s = -1;
    for (int k = 0; k < 1500; ++k) {
      const MpcReference& r = mpc.step();
      v_peak = std::max(v_peak, std::abs(r.v_W(axis)));
      a_peak = std::max(a_peak, std::abs(r.a_W(axis)));
      p_peak = std::max(p_peak, r.p_W(axis));
      const bool settled = std::abs(r.p_W(axis) - 5.0) < 0.02 && std::abs(r.v_W(axis)) < 0.02;
      if (settled && settle_s < 0) settle_s = (k + 1) * 0.01;
      if (!settled) settle_s = -1;
    }
    EXPECT_LE(v_peak, 1.05 * l.v_max) << "axis " << axis;
    EXPECT_LE(a_peak, 1.05 * l.a_max) << "axis " << axis;
    EXPECT_GE(a_peak, 0.95 * l.a_max) << "axis " << axis;  // It uses the acceleration it may.
    EXPECT_LE(p_peak, 5.10) << "axis " << axis;            // Overshoot <= 10 cm.
    EXPECT_GT(settle_s, 0) << "axis " << axis;
    EXPECT_LT(settle_s, 10.0) << "axis " << axis;
    EXPECT_EQ(mpc.stats().failures, 0);
    std::printf("5 m step, axis %d: v_peak %.3f m/s, a_peak %.3f m/s^2, overshoot %.3f m, settled (2 cm, 2 cm/s) at %.2f s\n",
                axis, v_peak, a_peak, p_peak - 5.0, settle_s);
  }
}

// The feed-forward is the plan feedforward_lead_s ahead: the acceleration and jerk a copy of the
// tracker reaches that many ticks later (no replan in between: replans every 20 ticks), and the
// current ones with a lead of 0.
TEST(MpcTracker, FeedForwardIsThePlanTheLeadAhead) {
  MpcTracker mpc;
  mpc.set_target(Vec3(5.0, -3.0, 2.0), 0.0);
  for (int k = 0; k < 23; ++k) mpc.step();  // replanned at steps 1 and 21; 2 ticks into the plan
  const int lead_ticks = static_cast<int>(std::lround(mpc.params().feedforward_lead_s / 0.01));
  ASSERT_EQ(lead_ticks, 6);
  MpcTracker later = mpc;
  for (int k = 0; k < lead_ticks; ++k) later.step();
  ASSERT_EQ(later.stats().solves, mpc.stats().solves);  // the same plan
  EXPECT_GT(mpc.reference().a_ff_W.norm(), 0.1);
  EXPECT_GT((mpc.reference().a_ff_W - mpc.reference().a_W).norm(), 1e-3);  // the lead changes something
  EXPECT_LT((mpc.reference().a_ff_W - later.reference().a_W).norm(), 1e-9);
  EXPECT_LT((mpc.reference().j_ff_W - later.reference().j_W).norm(), 1e-9);

  MpcParams no_lead;
  no_lead.feedforward_lead_s = 0.0;
  MpcTracker plain(no_lead);
  plain.set_target(Vec3(5.0, -3.0, 2.0), 0.0);
  for (int k = 0; k < 23; ++k) plain.step();
  EXPECT_EQ(plain.reference().a_ff_W, plain.reference().a_W);
  EXPECT_EQ(plain.reference().j_ff_W, plain.reference().j_W);
}

TEST(MpcTracker, FarReferenceSaturatesVelocityNotTheBoxes) {
  for (const ConstraintSet& set : {ConstraintSet::slow(), ConstraintSet::medium(), ConstraintSet::fast()}) {
    MpcTracker mpc({}, set);
    mpc.set_target(Vec3(500, -500, 200), 0.0);
    double v_max_seen = 0;
    for (int k = 0; k < 1000; ++k) {
      const MpcReference& r = mpc.step();
      v_max_seen = std::max(v_max_seen, r.v_W.x());
      for (int axis = 0; axis < 3; ++axis)
        expect_within_between_nodes(mpc.axis_state(static_cast<MpcTracker::Axis>(axis)), limits_of(set, axis),
                                    "far reference");
    }
    const MpcReference& r = mpc.reference();
    EXPECT_NEAR(r.v_W.x(), set.horizontal.v_max, 1e-3 * set.horizontal.v_max);
    EXPECT_NEAR(r.v_W.y(), -set.horizontal.v_max, 1e-3 * set.horizontal.v_max);
    EXPECT_NEAR(r.v_W.z(), set.vertical.v_max, 1e-3 * set.vertical.v_max);
    EXPECT_LE(r.a_W.cwiseAbs().maxCoeff(), 0.01 * set.vertical.a_max);  // Cruising: (almost) no acceleration.
    EXPECT_EQ(mpc.stats().failures, 0);
  }
}

TEST(MpcTracker, HeadingTurnsTheShortWayAcrossPi) {
  MpcTracker mpc;
  mpc.reset(Vec3::Zero(), 3.0);
  mpc.set_target(Vec3::Zero(), -3.0);  // 0.28 rad through pi, not 6 rad back through 0.
  double min_abs = INFINITY;
  for (int k = 0; k < 1000; ++k) min_abs = std::min(min_abs, std::abs(mpc.step().heading_rad));
  EXPECT_GT(min_abs, 2.9);
  EXPECT_NEAR(mpc.reference().heading_rad, -3.0, 2e-3);
}

TEST(MpcTracker, BrakingDampsTheArrival) {
  double overshoot[2] = {0, 0};
  for (const bool braking : {false, true}) {
    MpcTracker mpc;
    mpc.set_target(Vec3(5, 0, 0), 0.0);
    mpc.set_braking(braking);
    for (int k = 0; k < 2000; ++k) overshoot[braking] = std::max(overshoot[braking], mpc.step().p_W.x() - 5.0);
    EXPECT_NEAR(mpc.reference().p_W.x(), 5.0, 5e-3) << "braking " << braking;
  }
  EXPECT_LE(overshoot[1], overshoot[0] + 1e-6);
}

TEST(MpcTracker, TracksASampledTrajectory) {
  // A straight line at 2 m/s along x, re-sampled every 0.1 s, the model starting on it at its
  // speed: the model rides the line (no velocity weight off the final reference, so from rest it
  // would oscillate about the line for seconds: the weights of REFERENCE §3).
  MpcTracker mpc;
  MpcReference start;
  start.v_W = Vec3(2, 0, 0);
  mpc.reset(start);
  std::vector<Vec3> p(40);
  std::vector<double> yaw(40, 0.0);
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 0.01;
    if (k % 10 == 0) {
      for (int i = 0; i < 40; ++i) p[i] = Vec3(2.0 * (t + mpc.node_times_s()[i]), 0, 0);
      mpc.set_trajectory(p, yaw);
    }
    const MpcReference& r = mpc.step();
    worst = std::max(worst, std::abs(r.p_W.x() - 2.0 * (t + 0.01)));
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(mpc.reference().v_W.x(), 2.0, 0.01);
}

TEST(MpcTracker, StepMakesNoAllocation) {
  for (const int period : {1, 10}) {
    MpcParams params;
    params.replan_period_ticks = period;
    MpcTracker mpc(params);
    std::vector<Vec3> p(40, Vec3(1, 2, 3));
    std::vector<double> yaw(40, 1.0);
    mpc.step();
    const long before = g_allocations.load();
    for (int k = 0; k < 300; ++k) {
      if (k == 100) mpc.set_target(Vec3(10, -5, 2), 2.0);
      if (k == 200) mpc.set_trajectory(p, yaw);
      if (k == 250) mpc.set_constraints(ConstraintSet::fast());
      mpc.step();
    }
    EXPECT_EQ(g_allocations.load(), before) << "replan period " << period;
  }
}

}  // namespace
}  // namespace uvswarm::flight
