// MPC tracker (mpc.hpp): per-axis QPs on the jerk-integrator chain, solved by QpSolver.
#include "uvswarm/flight/mpc.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::flight {

ConstraintSet ConstraintSet::slow() { return {{1, 1, 20, 20}, {1, 1, 20, 20}, {0.5, 0.5, 10, 10}}; }
ConstraintSet ConstraintSet::medium() { return {{4, 2, 40, 40}, {2, 1, 40, 40}, {1, 1, 10, 10}}; }
ConstraintSet ConstraintSet::fast() { return {{8, 4, 60, 60}, {3, 2, 60, 60}, {2, 2, 20, 20}}; }

QpMat4 chain_transition(double h) {
  QpMat4 a;
  a << 1, h, h * h / 2, h * h * h / 6,  //
      0, 1, h, h * h / 2,               //
      0, 0, 1, h,                       //
      0, 0, 0, 1;
  return a;
}

QpVec4 chain_input(double h) { return {h * h * h * h / 24, h * h * h / 6, h * h / 2, h}; }

namespace {

void check_limits(const AxisLimits& l) {
  UVSWARM_CHECK(l.v_max > 0 && l.a_max > 0 && l.j_max > 0 && l.snap_max > 0, "MPC limits must be positive");
}
void check_limits(const ConstraintSet& c) {
  check_limits(c.horizontal);
  check_limits(c.vertical);
  check_limits(c.heading);
}

const AxisLimits& limits_of(const ConstraintSet& c, int axis) {
  return axis < 2 ? c.horizontal : (axis == 2 ? c.vertical : c.heading);
}

}  // namespace

MpcTracker::MpcTracker(const MpcParams& params, const ConstraintSet& limits)
    : params_(params), limits_(limits), solver_(params.horizon_steps, params.qp) {
  UVSWARM_CHECK(params.horizon_steps >= 2 && params.dt1_s > 0 && params.dt2_s > 0,
                "MpcParams: horizon_steps >= 2 and positive steps");
  UVSWARM_CHECK(params.q_position > 0 && params.r_snap > 0 && params.q_velocity_braking >= 0 &&
                    params.q_acceleration >= 0 && params.q_jerk >= 0,
                "MpcParams: q_position, r_snap > 0, other weights >= 0");
  UVSWARM_CHECK(params.replan_period_ticks >= 1, "MpcParams: replan_period_ticks >= 1");
  UVSWARM_CHECK(params.feedforward_lead_s >= 0.0, "MpcParams: feedforward_lead_s >= 0");
  check_limits(limits);
  const auto n = static_cast<std::size_t>(params.horizon_steps);
  node_times_s_.resize(n);
  // Steps: dt1, then dt2 (the REFERENCE horizon). With replans every k > 1 ticks and
  // align_replans, the k ticks flown between replans are covered by nodes: dt1, then (k - 1) dt1
  // in one step (k < 4) or in two ((k/2 - 1) dt1 and (k - k/2) dt1), so the next replan falls on a
  // node and the model never flies an unconstrained stretch longer than k/2 ticks.
  step_s_.resize(n);
  for (std::size_t i = 0; i < n; ++i) step_s_[i] = i == 0 ? params.dt1_s : params.dt2_s;
  const int k = params.replan_period_ticks;
  if (params.align_replans && k > 1) {
    UVSWARM_CHECK(params.horizon_steps >= 4, "MpcParams: align_replans needs horizon_steps >= 4");
    if (k < 4) {
      step_s_[1] = (k - 1) * params.dt1_s;
    } else {
      step_s_[1] = (k / 2 - 1) * params.dt1_s;
      step_s_[2] = (k - k / 2) * params.dt1_s;
    }
  }
  for (std::size_t i = 0; i < n; ++i) node_times_s_[i] = (i == 0 ? 0.0 : node_times_s_[i - 1]) + step_s_[i];
  // The dynamics never change: set them once (the cost is scaled by 1/q_position throughout).
  for (int axis = 0; axis < 4; ++axis) {
    QpProblem& p = problems_[axis];
    p.stages.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double h = step_s_[i];
      p.stages[i].A = chain_transition(h);
      p.stages[i].B = chain_input(h);
      p.stages[i].R = params.r_snap / params.q_position;
      p.stages[i].r = 0.0;
    }
    plans_[axis].resize(params.horizon_steps);
    samples_[axis].resize(n);
    plan_u_[axis].assign(n, 0.0);
  }
  shift_u_.resize(n);
  shift_nu_.resize(n);
  shift_ll_.resize(n);
  shift_lu_.resize(n);
  reset(geometry::Vec3::Zero(), 0.0);
}

void MpcTracker::reset(const geometry::Vec3& p_W, double heading_rad) {
  MpcReference r;
  r.p_W = p_W;
  r.heading_rad = heading_rad;
  reset(r);
}

void MpcTracker::reset(const MpcReference& s) {
  for (int k = 0; k < 3; ++k) state_[k] = {s.p_W(k), s.v_W(k), s.a_W(k), s.j_W(k)};
  state_[kHeading] = {geometry::wrap_angle(s.heading_rad), s.heading_rate_radps, s.heading_accel_radps2,
                      s.heading_jerk_radps3};
  for (int axis = 0; axis < 4; ++axis) {
    target_[axis] = state_[axis].p;
    std::fill(plan_u_[axis].begin(), plan_u_[axis].end(), 0.0);
    warm_valid_[axis] = false;
  }
  trajectory_mode_ = false;
  braking_ = true;
  dirty_ = true;
  must_replan_ = true;
  plan_age_s_ = 0.0;
  ticks_since_plan_ = 0;
  publish();
}

void MpcTracker::set_target(const geometry::Vec3& p_W, double heading_rad) {
  const std::array<double, 4> t = {p_W.x(), p_W.y(), p_W.z(), geometry::wrap_angle(heading_rad)};
  if (trajectory_mode_ || t != target_) dirty_ = true;  // The same target again changes nothing.
  target_ = t;
  trajectory_mode_ = false;
}

void MpcTracker::set_trajectory(std::span<const geometry::Vec3> p_W, std::span<const double> heading_rad) {
  const auto n = static_cast<std::size_t>(params_.horizon_steps);
  UVSWARM_CHECK(p_W.size() == n && heading_rad.size() == n,
                "MpcTracker::set_trajectory: one sample per node of the horizon");
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) samples_[k][i] = p_W[i](k);
    // Heading unwrapped along the samples, so that interpolation never crosses the cut.
    samples_[kHeading][i] = i == 0 ? heading_rad[0]
                                   : samples_[kHeading][i - 1] + geometry::wrap_angle(heading_rad[i] - heading_rad[i - 1]);
  }
  trajectory_mode_ = true;
  trajectory_age_s_ = 0.0;
  dirty_ = true;
}

void MpcTracker::set_constraints(const ConstraintSet& limits) {
  check_limits(limits);
  limits_ = limits;
  dirty_ = true;
}

void MpcTracker::set_braking(bool on) {
  if (on != braking_) dirty_ = true;
  braking_ = on;
}

// The reference of one axis t_s after now (heading: unwrapped, within pi of the model's heading
// at the first node).
double MpcTracker::reference_at(int axis, double t_s) const {
  if (!trajectory_mode_) return target_[axis];
  const auto& s = samples_[axis];
  const double t = trajectory_age_s_ + t_s;
  const auto n = s.size();
  if (t <= node_times_s_[0]) return s[0];
  if (t >= node_times_s_[n - 1]) return s[n - 1];
  const std::size_t i = segment_at(t) - 1;  // node_times_s_[i] <= t < node_times_s_[i + 1].
  const double f = (t - node_times_s_[i]) / step_s_[i + 1];
  return s[i] + f * (s[i + 1] - s[i]);
}

// The segment containing t (s after the last solve): the i with node_times[i-1] <= t < node_times[i]
// (node_times[-1] = 0); N beyond the horizon.
std::size_t MpcTracker::segment_at(double t_s) const {
  return static_cast<std::size_t>(std::upper_bound(node_times_s_.begin(), node_times_s_.end(), t_s) - node_times_s_.begin());
}

void MpcTracker::solve_axis(int axis) {
  QpProblem& p = problems_[axis];
  const AxisLimits& lim = limits_of(limits_, axis);
  const auto n = p.stages.size();
  const AxisState& x = state_[axis];
  p.x0 << x.p, x.v, x.a, x.j;
  // An axis at rest on a constant reference equal to its position: the plan is all zero (skip).
  if (x.v == 0.0 && x.a == 0.0 && x.j == 0.0 && !trajectory_mode_ && target_[axis] == x.p) {
    std::fill(plan_u_[axis].begin(), plan_u_[axis].end(), 0.0);
    QpSolution& rest = plans_[axis];
    for (std::size_t i = 0; i < n; ++i) {
      rest.u[i] = 0.0;
      rest.nu[i].setZero();
      rest.lambda_lb[i].setZero();
      rest.lambda_ub[i].setZero();
      rest.sigma_lb[i].setZero();
      rest.sigma_ub[i].setZero();
    }
    for (auto& xi : rest.x) xi = p.x0;
    rest.iterations = 0;
    rest.status = QpStatus::kSolved;
    warm_valid_[axis] = false;
    ++stats_.skipped;
    return;
  }
  const double scale = 1.0 / params_.q_position;
  const QpVec4 q_diag(1.0, (braking_ ? params_.q_velocity_braking : 0.0) * scale, params_.q_acceleration * scale,
                      params_.q_jerk * scale);
  // Heading: references within pi of the model's heading (the short way), continuous along nodes.
  double offset = 0.0;
  if (axis == kHeading) {
    const double r1 = reference_at(axis, node_times_s_[0]);
    offset = x.p + geometry::wrap_angle(r1 - x.p) - r1;
  }
  // Braking: Q_v at the nodes whose reference is the final one (a target: all of them; a
  // trajectory: those after its last sample, where the reference is held).
  const double final_s = node_times_s_[n - 1] - trajectory_age_s_;
  double e_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    QpStage& st = p.stages[i];
    const double r = reference_at(axis, node_times_s_[i]) + offset;
    const bool at_final = !trajectory_mode_ || node_times_s_[i] > final_s + 1e-9;
    QpVec4 qd = q_diag;
    if (!(braking_ && at_final)) qd(1) = 0.0;
    st.Q = qd.asDiagonal();
    st.q = QpVec4(-qd(0) * r, 0, 0, 0);
    st.w_lb << -lim.snap_max, -INFINITY, -lim.v_max, -lim.a_max, -lim.j_max;
    st.w_ub << lim.snap_max, INFINITY, lim.v_max, lim.a_max, lim.j_max;
    e_max = std::max(e_max, std::abs(r - x.p));
  }
  // Soft state boxes (exact L1 penalty): rho above the multipliers of the hard problem, so that the
  // boxes hold whenever they can. Relaxing a bound by d at one node moves later positions by about
  // d T at most (a velocity bound; less for a and j in practice), so with the cost scaled to
  // q_position = 1 the multipliers stay below N max|p_ref - p0| T; rho is twice that plus 1e3.
  // When the boxes cannot hold (the model starts just outside one), the violation is least.
  const double rho = 2.0 * static_cast<double>(n) * (1.0 + e_max) * node_times_s_[n - 1] + 1e3;
  for (std::size_t i = 0; i < n; ++i) p.stages[i].soft_weight << 0.0, 0.0, rho, rho, rho;
  // Warm start: the previous plan shifted by its age (inputs and multipliers at the shifted node
  // times, states rolled out from the new initial state).
  QpSolution& sol = plans_[axis];
  const bool warm = warm_valid_[axis];
  if (warm) {
    const double age = plan_age_s_;
    const auto node_at = [&](double t) { return std::min(n - 1, segment_at(t)); };
    for (std::size_t i = 0; i < n; ++i) {
      const double t_start = (i == 0 ? 0.0 : node_times_s_[i - 1]) + age;
      const std::size_t j = node_at(t_start + 1e-9);
      const std::size_t jn = node_at(node_times_s_[i] + age - 1e-9);
      shift_u_[i] = sol.u[j];
      shift_nu_[i] = sol.nu[jn];
      shift_ll_[i] = sol.lambda_lb[jn];
      shift_lu_[i] = sol.lambda_ub[jn];
    }
    sol.x[0] = p.x0;
    for (std::size_t i = 0; i < n; ++i) {
      sol.u[i] = std::clamp(shift_u_[i], -lim.snap_max, lim.snap_max);
      sol.x[i + 1] = p.stages[i].A * sol.x[i] + p.stages[i].B * sol.u[i];
      sol.nu[i] = shift_nu_[i];
      sol.lambda_lb[i] = shift_ll_[i];
      sol.lambda_ub[i] = shift_lu_[i];
    }
  }
  const QpStatus status = solver_.solve(p, sol, warm);
  ++stats_.solves;
  stats_.iterations += sol.iterations;
  stats_.max_iterations = std::max(stats_.max_iterations, sol.iterations);
  auto& u = plan_u_[axis];
  // Out of iterations with the dynamics and boxes met and stationarity near tolerance: Mehrotra's
  // method can stall on the complementarity of a far input with almost no curvature (the last
  // stages); such a plan is used (counted as inexact), since only its first inputs are flown.
  const bool usable = status == QpStatus::kMaxIterations && sol.primal_residual <= 1e-6 &&
                      sol.stationarity_residual <= 1e-4 * (1.0 + e_max);
  if (usable) ++stats_.inexact;
  if (status == QpStatus::kSolved || usable) {
    std::copy(sol.u.begin(), sol.u.end(), u.begin());
    warm_valid_[axis] = true;
    double violation = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      violation = std::max({violation, sol.sigma_lb[i].maxCoeff(), sol.sigma_ub[i].maxCoeff()});
    if (violation > 1e-6) ++stats_.softened;
    return;
  }
  // Fallback: the best iterate's inputs, clipped to the snap box; next solve cold.
  ++stats_.failures;
  warm_valid_[axis] = false;
  for (std::size_t i = 0; i < n; ++i) u[i] = std::clamp(sol.u[i], -lim.snap_max, lim.snap_max);
}

void MpcTracker::replan() {
  for (int axis = 0; axis < 4; ++axis) solve_axis(axis);
  dirty_ = false;
  must_replan_ = false;
  plan_age_s_ = 0.0;
  ticks_since_plan_ = 0;
}

const MpcReference& MpcTracker::step(double dt_s) {
  UVSWARM_CHECK(dt_s > 0.0, "MpcTracker::step: dt_s must be positive");
  if (must_replan_ || ticks_since_plan_ >= params_.replan_period_ticks || (dirty_ && params_.replan_on_change))
    replan();
  // Follow the plan's piecewise-constant snap over [plan_age, plan_age + dt], exactly.
  const double t1 = plan_age_s_ + dt_s;
  advance(state_, plan_age_s_, t1);
  state_[kHeading].p = geometry::wrap_angle(state_[kHeading].p);
  plan_age_s_ = t1;
  trajectory_age_s_ += dt_s;
  ++ticks_since_plan_;
  publish();
  return reference_;
}

void MpcTracker::advance(std::array<AxisState, 4>& state, double t0_s, double t1_s) const {
  const auto n = node_times_s_.size();
  double t = t0_s;
  while (t < t1_s - 1e-12) {
    const std::size_t seg = segment_at(t + 1e-12);
    const double seg_end = seg < n ? node_times_s_[seg] : INFINITY;
    const double h = std::min(t1_s, seg_end) - t;
    const QpMat4 a = chain_transition(h);
    const QpVec4 b = chain_input(h);
    for (int axis = 0; axis < 4; ++axis) {
      const double u = seg < n ? plan_u_[axis][seg] : 0.0;
      AxisState& s = state[axis];
      const QpVec4 x = a * QpVec4(s.p, s.v, s.a, s.j) + b * u;
      s = {x(0), x(1), x(2), x(3)};
    }
    t += h;
  }
}

void MpcTracker::predict_positions(double step_s, std::span<geometry::Vec3> out) const {
  std::array<AxisState, 4> s = state_;
  double t = plan_age_s_;
  for (geometry::Vec3& p : out) {
    advance(s, t, t + step_s);
    t += step_s;
    p = {s[kX].p, s[kY].p, s[kZ].p};
  }
}

void MpcTracker::publish() {
  std::array<AxisState, 4> ahead = state_;
  advance(ahead, plan_age_s_, plan_age_s_ + params_.feedforward_lead_s);
  for (int k = 0; k < 3; ++k) {
    reference_.p_W(k) = state_[k].p;
    reference_.v_W(k) = state_[k].v;
    reference_.a_W(k) = state_[k].a;
    reference_.j_W(k) = state_[k].j;
    reference_.a_ff_W(k) = ahead[k].a;
    reference_.j_ff_W(k) = ahead[k].j;
  }
  reference_.heading_rad = state_[kHeading].p;
  reference_.heading_rate_radps = state_[kHeading].v;
  reference_.heading_accel_radps2 = state_[kHeading].a;
  reference_.heading_jerk_radps3 = state_[kHeading].j;
}

}  // namespace uvswarm::flight
