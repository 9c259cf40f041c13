// The MPC tracker (REFERENCE §3): a reference generator, not the feedback loop. It keeps a model of
// the UAV per axis (x, y, z in W, and heading) and each tick advances that model along the optimal
// plan; the model's state (p, v, a, j per axis) is the reference the SO(3) controller tracks.
//
// Model, per axis: state x = [p, v, a, j] (m, m/s, m/s^2, m/s^3; heading: rad, rad/s, ...), input
// u = snap (m/s^4), a chain of four integrators. With the snap held constant over a step h the exact
// discretisation is x+ = A(h) x + B(h) u (chain_transition, chain_input):
//   A(h) = [1 h h^2/2 h^3/6; 0 1 h h^2/2; 0 0 1 h; 0 0 0 1],  B(h) = [h^4/24, h^3/6, h^2/2, h].
// Horizon: N = 40 steps, the first of dt1 = 0.01 s, then 39 of dt2 = 0.2 s (7.81 s; REFERENCE, and
// what replan_period_ticks = 1 gives); with the default replanning every 20 ticks the steps are
// 0.01, 0.09, 0.1, then 37 x 0.2 s (7.6 s; MpcParams::align_replans). Node i (i = 1 .. N) lies
// node_times_s()[i-1] ahead of the last solve.
// Cost, per axis: sum_i (x_i - r_i)' diag(Q) (x_i - r_i) + r_snap u_{i-1}^2 with Q = [q_position,
// Q_v, q_acceleration, q_jerk], Q_v = q_velocity_braking at the nodes whose reference is the final
// one while braking (set_braking), else 0; r_i = [p_ref(t_i), 0, 0, 0]. r_snap is a small
// regularisation (the problem is already strictly convex through q_jerk; it keeps the Riccati
// pivots positive for any weights).
// Constraints, per axis and at every node: |v| <= v_max, |a| <= a_max, |j| <= j_max, |u| <= snap_max
// (x, y: ConstraintSet::horizontal; z: vertical; heading: heading). The snap box is hard; the state
// boxes are soft with an exact L1 penalty (qp.hpp) whose weight exceeds the multipliers of the hard
// problem, so they hold whenever they can. They cannot when the model starts just outside: the
// boxes bind only at nodes, between which a (quadratic) and v (cubic) can overshoot by up to
// snap_max h^2/8 and j_max h^2/8, so a plan may leave the model on a bound with the jerk pointing
// out, and node 1 is 0.01 s ahead with its v, a all but fixed; or a tighter constraint set was just
// selected. Then the violation is the least possible (counted in MpcStats::softened).
// Solver: QpSolver (qp.hpp), one problem per axis.
//
// Replanning: the four QPs are solved every `replan_period_ticks` steps (default 20: 5 Hz; with
// align_replans the nodes are 0.01, 0.1, 0.2, 0.4, ... 7.6 s, so that each replan starts on node 3
// of the last plan and its warm start is that plan shifted by whole nodes), at the first step after
// construction or reset, and (replan_on_change) at the next step after a set_* call that changed
// something. In between, the model follows the last plan's piecewise-constant snap exactly.
// replan_period_ticks = 1 is the original's 100 Hz receding horizon (nodes 0.01, 0.21, ... 7.81 s).
// An axis at rest on its own position is not solved (its plan is zero). See docs/flight.md ("MPC
// tracker and QP solver") for the measured costs behind the default.
//
// No heap allocation in step() or set_*() after construction.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "uvswarm/flight/qp.hpp"
#include "uvswarm/geometry/types.hpp"

namespace uvswarm::flight {

/// Box limits of one axis (units of that axis: m or rad, per s^k).
struct AxisLimits {
  double v_max;     ///< |velocity| bound, m/s (heading: rad/s); > 0.
  double a_max;     ///< |acceleration| bound, m/s^2 (rad/s^2); > 0.
  double j_max;     ///< |jerk| bound, m/s^3 (rad/s^3); > 0.
  double snap_max;  ///< |snap| bound (the input), m/s^4 (rad/s^4); > 0.
};

/// The limits of all four axes.
struct ConstraintSet {
  AxisLimits horizontal;  ///< x and y, each separately (per-axis boxes, not a norm bound).
  AxisLimits vertical;    ///< z.
  AxisLimits heading;     ///< Heading.

  /// REFERENCE §3: horizontal 1/1/20/20; vertical and heading: ours (see docs/flight.md).
  static ConstraintSet slow();
  /// REFERENCE §3: horizontal 4/2/40/40, vertical 2/1/40/40; heading: ours.
  static ConstraintSet medium();
  /// REFERENCE §3: horizontal 8/4/60/60; vertical and heading: ours.
  static ConstraintSet fast();
};

struct MpcParams {
  int horizon_steps = 40;           ///< N, nodes of the horizon (>= 2).
  double dt1_s = 0.01;              ///< First step, s (the tick).
  double dt2_s = 0.2;               ///< The other N-1 steps, s.
  double q_position = 5000.0;       ///< Weight of (p - p_ref)^2, per m^2.
  double q_velocity_braking = 2000.0;  ///< Weight of v^2 while braking (0 otherwise), per (m/s)^2.
  double q_acceleration = 150.0;    ///< Weight of a^2, per (m/s^2)^2.
  double q_jerk = 150.0;            ///< Weight of j^2, per (m/s^3)^2.
  double r_snap = 5e-3;             ///< Regularisation weight of u^2, per (m/s^4)^2 (see file comment).
  int replan_period_ticks = 20;     ///< Solve every this many step() calls (>= 1); docs/flight.md.
  /// With replan_period_ticks = k > 1: the k ticks flown between replans are covered by nodes
  /// (steps dt1, (k/2 - 1) dt1, (k - k/2) dt1, then dt2; k < 4: dt1, (k - 1) dt1, then dt2), so that
  /// the model, which follows the plan between replans, never flies more than k/2 ticks between
  /// constrained nodes (the overshoot of a box inside a step grows with its length squared), and
  /// each replan starts on a node of the last plan (its warm start is that plan shifted by nodes).
  bool align_replans = true;
  /// A set_* call that changes something triggers a solve at the next step (true), or is picked up
  /// by the next scheduled solve (false: the cost per tick stays bounded even when the caller sets
  /// a trajectory every tick; the latency is at most replan_period_ticks).
  bool replan_on_change = false;
  /// The reference's feed-forward (MpcReference::a_ff_W, j_ff_W) is the plan's acceleration and
  /// jerk this far ahead (ours: MRS feeds the model's current ones, 0 here): the rate loop, the
  /// motors and the attitude loop deliver an acceleration ~0.06 s after it is asked for, and the
  /// errors that lag builds up during a ramp were fed back on top of it (a 5 m step overshot a_max
  /// by 16-23 % without noise, 1-4 % with the lead: docs/flight.md), s (>= 0).
  double feedforward_lead_s = 0.06;
  /// Solver settings (the cost is scaled by 1/q_position inside, so that the tolerances are
  /// relative to the position error in m): looser than QpSettings' defaults, which the QP tests use.
  QpSettings qp = {.max_iterations = 50, .tol_stationarity = 1e-6, .tol_feasibility = 1e-9,
                   .tol_complementarity = 1e-6, .step_fraction = 0.995, .initial_slack = 1.0,
                   .divergence = 1e12};
};

/// The model state of one axis: the reference for that axis.
struct AxisState {
  double p = 0.0;  ///< Position, m (heading: rad).
  double v = 0.0;  ///< Velocity, m/s (rad/s).
  double a = 0.0;  ///< Acceleration, m/s^2 (rad/s^2).
  double j = 0.0;  ///< Jerk, m/s^3 (rad/s^3).
};

/// The tracker's output: the model's state in W, the reference of the controllers.
struct MpcReference {
  geometry::Vec3 p_W = geometry::Vec3::Zero();  ///< Position, m.
  geometry::Vec3 v_W = geometry::Vec3::Zero();  ///< Velocity, m/s.
  geometry::Vec3 a_W = geometry::Vec3::Zero();  ///< Acceleration (without gravity), m/s^2.
  geometry::Vec3 j_W = geometry::Vec3::Zero();  ///< Jerk, m/s^3.
  /// The plan's acceleration and jerk MpcParams::feedforward_lead_s ahead: what the controller feeds
  /// forward (equal to a_W, j_W with a lead of 0), m/s^2 and m/s^3.
  geometry::Vec3 a_ff_W = geometry::Vec3::Zero();
  geometry::Vec3 j_ff_W = geometry::Vec3::Zero();
  double heading_rad = 0.0;            ///< Heading, rad, (-pi, pi].
  double heading_rate_radps = 0.0;     ///< Heading rate, rad/s.
  double heading_accel_radps2 = 0.0;   ///< Heading acceleration, rad/s^2.
  double heading_jerk_radps3 = 0.0;    ///< Heading jerk, rad/s^3.
};

/// Counters of what the solver did (since construction).
struct MpcStats {
  long solves = 0;           ///< Axis QPs solved (4 per replan).
  long iterations = 0;       ///< Their interior-point iterations, summed.
  int max_iterations = 0;    ///< The most iterations of one axis QP.
  long inexact = 0;          ///< Axis QPs out of iterations but primal feasible and near-stationary: used.
  long failures = 0;         ///< Axis QPs otherwise not solved to tolerance; the fallback was used.
  long skipped = 0;          ///< Axis solves skipped: at rest on its own position (plan all zero).
  long softened = 0;         ///< Axis QPs whose solution violates a (soft) state box by > 1e-6.
};

/// Exact discretisation of the jerk-integrator chain over h seconds (snap held constant).
QpMat4 chain_transition(double h_s);
QpVec4 chain_input(double h_s);

class MpcTracker {
 public:
  enum Axis { kX = 0, kY = 1, kZ = 2, kHeading = 3 };

  /// A tracker at rest at the origin with heading 0, target = the origin. Preconditions (checked):
  /// horizon_steps >= 2, dt1_s, dt2_s > 0, weights >= 0 with q_position, r_snap > 0,
  /// replan_period_ticks >= 1, feedforward_lead_s >= 0, all limits > 0.
  explicit MpcTracker(const MpcParams& params = {}, const ConstraintSet& limits = ConstraintSet::medium());

  /// Puts the model at rest at p_W, heading_rad (v = a = j = 0), target = that pose, braking on.
  void reset(const geometry::Vec3& p_W, double heading_rad);
  /// Puts the model in the given state; target = its position and heading.
  void reset(const MpcReference& state);

  /// A fixed target: every node's reference is (p_W, heading_rad). Heading is reached the short way.
  void set_target(const geometry::Vec3& p_W, double heading_rad);
  /// A sampled trajectory: p_W[i], heading_rad[i] are the references node_times_s()[i] after now
  /// (both of size horizon_steps, else UVSWARM_CHECK aborts). Solves until the next set_* call
  /// interpolate these samples linearly at their node times, shifted by the time since this call,
  /// and hold the last one. Picked up by the next scheduled solve (MpcParams::replan_on_change).
  void set_trajectory(std::span<const geometry::Vec3> p_W, std::span<const double> heading_rad);
  /// Selects the constraint set (effective at the next solve).
  void set_constraints(const ConstraintSet& limits);
  /// Braking (on after construction and reset): the velocity weight Q_v = q_velocity_braking at the
  /// nodes whose reference is the final one (a target: every node; a trajectory: the nodes after
  /// its last sample, where the last sample is held), 0 elsewhere; off: Q_v = 0 everywhere.
  void set_braking(bool on);

  /// Advances the model by dt_s (> 0) along the plan, solving first when a replan is due; returns
  /// the model state after the step.
  const MpcReference& step(double dt_s = 0.01);

  const MpcReference& reference() const { return reference_; }
  /// The model state of one axis (heading wrapped to (-pi, pi]).
  const AxisState& axis_state(Axis axis) const { return state_[axis]; }
  /// Node times of the horizon, s ahead of the last solve (see the file comment).
  std::span<const double> node_times_s() const { return node_times_s_; }
  /// The last plan of one axis: its QP solution (x_0 .. x_N at the node times, inputs, duals).
  const QpSolution& plan(Axis axis) const { return plans_[axis]; }
  /// The model's positions step_s, 2 step_s, ... ahead along the last plan (out.size() of them;
  /// beyond the horizon the plan's last state drifts on with zero snap), m. No allocation.
  void predict_positions(double step_s, std::span<geometry::Vec3> out) const;
  const MpcStats& stats() const { return stats_; }
  const MpcParams& params() const { return params_; }
  const ConstraintSet& constraints() const { return limits_; }

 private:
  void replan();
  void solve_axis(int axis);
  double reference_at(int axis, double t_s) const;
  std::size_t segment_at(double t_s) const;
  /// Moves `state` along the plan's piecewise-constant snap from t0_s to t1_s after the last solve.
  void advance(std::array<AxisState, 4>& state, double t0_s, double t1_s) const;
  void publish();

  MpcParams params_;
  ConstraintSet limits_;
  std::vector<double> node_times_s_;     // N node times.
  std::vector<double> step_s_;           // N step lengths (stage i ends at node i).
  std::array<AxisState, 4> state_{};     // Model state per axis.
  MpcReference reference_;
  // Reference: fixed target or trajectory samples (at node times after trajectory_age_s_).
  bool trajectory_mode_ = false;
  std::array<double, 4> target_{};       // Target per axis (heading: wrapped).
  std::array<std::vector<double>, 4> samples_;  // Trajectory samples per axis, N each.
  double trajectory_age_s_ = 0.0;        // Time since set_trajectory, s.
  bool braking_ = true;
  bool dirty_ = true;                    // A set_* changed something since the last solve.
  bool must_replan_ = true;              // After construction or reset: solve at the next step.
  double plan_age_s_ = 0.0;              // Time since the last solve, s.
  int ticks_since_plan_ = 0;
  QpSolver solver_;
  std::array<QpProblem, 4> problems_;
  std::array<QpSolution, 4> plans_;
  std::array<std::vector<double>, 4> plan_u_;   // Inputs in force (copy of the plan, or fallback).
  std::array<bool, 4> warm_valid_{};     // The last plan of the axis may warm-start the next solve.
  std::vector<double> shift_u_;          // Shifted warm start (scratch).
  std::vector<QpVec4> shift_nu_;
  std::vector<QpVec5> shift_ll_, shift_lu_;
  MpcStats stats_;
};

}  // namespace uvswarm::flight
