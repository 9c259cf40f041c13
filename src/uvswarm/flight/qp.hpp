// A primal-dual interior-point solver for box-constrained linear-quadratic optimal control problems
// with 4 states and 1 input per stage: the per-axis problems of the MPC tracker (mpc.hpp).
//
// The problem, for stages t = 0 .. N-1 (x_0 given):
//
//   minimize    sum_t  1/2 x_{t+1}' Q_t x_{t+1} + q_t' x_{t+1} + 1/2 R_t u_t^2 + r_t u_t
//   subject to  x_{t+1} = A_t x_t + B_t u_t                      (dynamics, multiplier nu_t)
//               w_lb_t <= w_t <= w_ub_t,  w_t = [u_t, x_{t+1}]    (boxes, multipliers lambda >= 0)
//
// Each stage's "stage variable" w_t stacks the stage's input with the state it leads to; bounds may be
// +-infinity (that side is then absent). A component with soft_weight rho > 0 has soft bounds: an
// exact L1 penalty, i.e. variables sigma >= 0 with w >= w_lb - sigma_lb, w <= w_ub + sigma_ub and
// rho (sigma_lb + sigma_ub) added to the cost (no violation whenever the hard problem is feasible
// and rho exceeds its multipliers; the least violation otherwise). The Lagrangian is
//   L = cost + sum_t nu_t' (A_t x_t + B_t u_t - x_{t+1}) - lambda_lb' (w - w_lb) - lambda_ub' (w_ub - w),
// so the KKT conditions that QpSolver::solve drives to zero are
//   stationarity       dL/dw_t = 0 (QpSolution::stationarity_residual),
//   primal feasibility dynamics residual and bound violation (QpSolution::primal_residual),
//   dual feasibility   lambda_lb, lambda_ub >= 0 (kept strictly positive by construction),
//   complementarity    lambda_lb (w - w_lb) = 0, lambda_ub (w_ub - w) = 0 (max product);
// with soft bounds, (w - w_lb) reads (w - w_lb + sigma_lb), and rho - lambda - gamma = 0,
// sigma gamma = 0 join them (gamma >= 0: the multiplier of sigma >= 0).
//
// Method: Mehrotra predictor-corrector on the KKT system with slack variables (an infeasible start is
// allowed). The Newton system is an equality-constrained LQ problem (the barrier adds a diagonal to
// Q_t and R_t), solved by a Riccati recursion: O(N) per iteration, one factorization and two
// back-substitutions. Preconditions (checked): every Q_t symmetric positive semi-definite (PSD is
// not checked, symmetry is), R_t > 0 or the problem otherwise strictly convex so that the Riccati
// pivots R_t + B_t' P B_t stay positive; w_lb <= w_ub; the problem feasible (an infeasible one ends
// with QpStatus::kMaxIterations or kInfeasible, never with kSolved).
//
// No heap allocation in solve() once the solver and the solution were sized for N stages.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace uvswarm::flight {

using QpVec4 = Eigen::Matrix<double, 4, 1>;
using QpMat4 = Eigen::Matrix<double, 4, 4>;
using QpVec5 = Eigen::Matrix<double, 5, 1>;  ///< A stage variable w_t = [u_t, x_{t+1}].

/// One stage t of the problem: dynamics into x_{t+1}, the cost of (u_t, x_{t+1}), the boxes of both.
struct QpStage {
  QpMat4 A = QpMat4::Identity();  ///< State transition x_t -> x_{t+1}.
  QpVec4 B = QpVec4::Zero();      ///< Input column: x_{t+1} += B u_t.
  QpMat4 Q = QpMat4::Zero();      ///< Hessian of the cost of x_{t+1}; symmetric PSD.
  QpVec4 q = QpVec4::Zero();      ///< Gradient of the cost of x_{t+1} at x_{t+1} = 0.
  double R = 1.0;                 ///< Hessian of the cost of u_t; > 0 for strict convexity.
  double r = 0.0;                 ///< Gradient of the cost of u_t at u_t = 0.
  QpVec5 w_lb = QpVec5::Constant(-INFINITY);  ///< Lower bounds of [u_t, x_{t+1}]; -inf: none.
  QpVec5 w_ub = QpVec5::Constant(INFINITY);   ///< Upper bounds of [u_t, x_{t+1}]; +inf: none.
  QpVec5 soft_weight = QpVec5::Zero();         ///< L1 weight of violating a bound (> 0: soft); 0: hard.
};

/// The whole problem: the initial state and N stages.
struct QpProblem {
  QpVec4 x0 = QpVec4::Zero();   ///< Initial state x_0 (fixed, not a variable).
  std::vector<QpStage> stages;  ///< Stages t = 0 .. N-1; N >= 1.
};

enum class QpStatus {
  kSolved,          ///< All four KKT tolerances of QpSettings met.
  kMaxIterations,   ///< QpSettings::max_iterations reached first (the best iterate is returned).
  kInfeasible,      ///< The multipliers diverged (> QpSettings::divergence): the boxes cannot all hold.
  kNumericalError,  ///< A Riccati pivot was not positive or a residual not finite.
};

const char* to_string(QpStatus status);

struct QpSettings {
  int max_iterations = 50;             ///< Newton iterations at most (each: 1 factorization, 2 solves).
  double tol_stationarity = 1e-8;      ///< max |dL/dw| <= tol * (1 + max |q_t|, |r_t|).
  double tol_feasibility = 1e-9;       ///< max dynamics residual and bound violation <= tol * (1 + max |x0|, finite |bound|).
  double tol_complementarity = 1e-9;   ///< max lambda * slack <= tol * (1 + max |q_t|, |r_t|).
  double step_fraction = 0.995;        ///< Fraction of the step to the boundary taken (keeps iterates interior).
  double initial_slack = 1.0;          ///< Cold start: slacks at least this far from their bound (scale of the bounds).
  double divergence = 1e12;            ///< A multiplier above this declares the problem infeasible.
};

/// Primal and dual solution, with what the solver measured on it.
struct QpSolution {
  std::vector<double> u;          ///< Inputs u_0 .. u_{N-1}.
  std::vector<QpVec4> x;          ///< States x_0 .. x_N (x_0 = QpProblem::x0).
  std::vector<QpVec4> nu;         ///< Dynamics multipliers nu_0 .. nu_{N-1}.
  std::vector<QpVec5> lambda_lb;  ///< Lower-bound multipliers of w_t (>= 0; 0 where the bound is absent).
  std::vector<QpVec5> lambda_ub;  ///< Upper-bound multipliers of w_t (>= 0; 0 where the bound is absent).
  std::vector<QpVec5> sigma_lb;   ///< Violation of a soft lower bound (>= 0; 0 for hard bounds).
  std::vector<QpVec5> sigma_ub;   ///< Violation of a soft upper bound (>= 0; 0 for hard bounds).
  int iterations = 0;             ///< Newton iterations used.
  QpStatus status = QpStatus::kMaxIterations;
  double stationarity_residual = 0.0;    ///< max |dL/dw| at the returned point.
  double primal_residual = 0.0;          ///< max of the dynamics residual and the bound violation.
  double complementarity_residual = 0.0; ///< max lambda * slack (solver slacks).

  /// Sizes every array for N stages (allocates only when N grows).
  void resize(int num_stages);
  int num_stages() const { return static_cast<int>(u.size()); }
};

class QpSolver {
 public:
  /// A solver whose workspace holds up to `max_stages` stages (>= 1).
  explicit QpSolver(int max_stages, QpSettings settings = {});

  /// Solves `problem` into `solution` (resized to N stages; allocation-free if it already was).
  /// Cold start (`warm_start` false): inputs 0, states simulated from x0, multipliers 1. Warm start:
  /// `solution` holds a guess (e.g. the previous solution shifted by one step): its u, x are the
  /// initial primal point (slacks pushed at least `initial_slack` * 1e-2 inside), its multipliers the
  /// initial duals (raised to at least 1e-2). Returns solution.status.
  /// Precondition: 1 <= N <= max_stages; the stage preconditions of the file comment.
  QpStatus solve(const QpProblem& problem, QpSolution& solution, bool warm_start = false);

  const QpSettings& settings() const { return settings_; }
  int max_stages() const { return max_stages_; }

 private:
  // Both sides of every box are handled alike: side 0 is the lower bound (sign +1, gap w - w_lb),
  // side 1 the upper (sign -1, gap w_ub - w); slack s = sign (w - bound) + sigma.
  struct Side {
    std::vector<QpVec5> mask, soft, bound, rho;  // 1 if present; 1 if soft; bound (0 if absent); L1 weight.
    std::vector<QpVec5> s, sigma, gamma;         // Slack, violation, multiplier of sigma >= 0.
    std::vector<QpVec5> rs, rsig;                // Residuals sign (w - b) + sigma - s, rho - lambda - gamma.
    std::vector<QpVec5> inv_s, inv_omega, tau;   // 1/s; 1/omega (the barrier diagonal); tau (qp.cpp).
  };
  struct Direction {
    std::vector<QpVec5> dw;    // Step of w_t = [u_t, x_{t+1}].
    std::vector<QpVec4> dnu;   // Step of nu_t.
    std::vector<QpVec5> ds[2], dl[2], dsig[2], dgam[2];  // Steps of slack, lambda, sigma, gamma per side.
  };
  std::vector<QpVec5>& lambda(QpSolution& s, int side) { return side == 0 ? s.lambda_lb : s.lambda_ub; }
  const std::vector<QpVec5>& lambda(const QpSolution& s, int side) const { return side == 0 ? s.lambda_lb : s.lambda_ub; }
  void compute_residuals(const QpProblem& p, const QpSolution& s);
  bool factorize(const QpProblem& p, const QpSolution& s);
  void solve_newton(const QpProblem& p, const QpSolution& s, double sigma_mu, bool corrector, Direction& d);
  void lq_solve(const QpProblem& p, int n, const std::vector<QpVec5>& lin, const std::vector<QpVec4>& c,
                std::vector<QpVec5>& dw, std::vector<QpVec4>& dnu);
  double max_step(const QpSolution& s, const Direction& d) const;

  int max_stages_;
  QpSettings settings_;
  Side side_[2];
  std::vector<QpVec5> rd_;             // Stationarity dL/dw_t.
  std::vector<QpVec4> rp_;             // Dynamics A x_t + B u_t - x_{t+1}.
  // Riccati factorization of the Newton system.
  std::vector<QpMat4> P_;              // P_t, t = 1 .. N (index t).
  std::vector<QpVec4> K_;              // Feedback du_t = K_t' dx_t + k_t.
  std::vector<double> S_;              // Pivot R_t + D + B' P_{t+1} B.
  std::vector<QpVec5> D_;              // Barrier diagonal per stage variable.
  std::vector<QpVec5> qt_;             // Linear term of the Newton LQ problem.
  std::vector<QpVec4> pv_;             // Value-function gradients p_t, t = 1 .. N.
  std::vector<double> kff_;            // Feed-forward k_t.
  Direction aff_, cor_;
  std::vector<QpVec4> rc_;             // Dynamics residual of a Newton direction (refinement).
  std::vector<QpVec5> ref_dw_;         // Refinement correction of dw, dnu.
  std::vector<QpVec4> ref_dnu_;
  double refine_threshold_ = 0.0;      // Refine while the Newton stationarity residual exceeds this.
  bool refine_ = false;                // Refinement enabled in this iteration.
  bool any_soft_ = false;              // The problem has a soft bound.
};

}  // namespace uvswarm::flight
