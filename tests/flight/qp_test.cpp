// The QP solver against the KKT conditions, measured independently of the solver's own residuals.
#include "uvswarm/flight/qp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace uvswarm::flight {
namespace {

// Exact discretisation of the jerk-integrator chain over h (the MPC's model), for realistic stages.
QpMat4 chain_A(double h) {
  QpMat4 a;
  a << 1, h, h * h / 2, h * h * h / 6, 0, 1, h, h * h / 2, 0, 0, 1, h, 0, 0, 0, 1;
  return a;
}
QpVec4 chain_B(double h) { return {h * h * h * h / 24, h * h * h / 6, h * h / 2, h}; }

// A random feasible instance: a random input sequence within its box is rolled out, and the state
// boxes are drawn around that rollout (some sides absent, some within 1e-3 of it), so a feasible
// point exists; Hessians are random PSD (some rank-deficient like the MPC's Q_v = 0).
QpProblem random_problem(std::mt19937_64& gen) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = uni(gen) < 0.7 ? 40 : 1 + static_cast<int>(uni(gen) * 40);
  QpProblem p;
  p.stages.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < 4; ++k) p.x0(k) = normal(gen);
  const double u_max = 0.5 + 40 * uni(gen);
  QpVec4 x = p.x0;
  const bool perturbed = uni(gen) < 0.3;
  for (auto& st : p.stages) {
    const double h = 0.01 + 0.3 * uni(gen);
    st.A = chain_A(h);
    st.B = chain_B(h);
    if (perturbed)
      for (int i = 0; i < 4; ++i) {
        st.B(i) += 0.05 * normal(gen);
        for (int j = 0; j < 4; ++j) st.A(i, j) += 0.05 * normal(gen);
      }
    QpMat4 m;
    for (int i = 0; i < 16; ++i) m(i) = normal(gen);
    if (uni(gen) < 0.5) {
      st.Q = (m * m.transpose()) * uni(gen);
    } else {  // Diagonal, some weights zero.
      st.Q.setZero();
      for (int k = 0; k < 4; ++k) st.Q(k, k) = uni(gen) < 0.3 ? 0.0 : 5 * uni(gen);
    }
    st.Q = 0.5 * (st.Q + st.Q.transpose());
    for (int k = 0; k < 4; ++k) st.q(k) = 10 * normal(gen);
    st.R = std::pow(10.0, -4 + 4 * uni(gen));
    st.r = normal(gen);
    // The feasible rollout and boxes around it.
    const double u = u_max * (2 * uni(gen) - 1);
    x = st.A * x + st.B * u;
    QpVec5 w;
    w << u, x;
    for (int k = 0; k < 5; ++k) {
      const double margin_lb = uni(gen) < 0.1 ? 1e-3 : 2 * uni(gen);
      const double margin_ub = uni(gen) < 0.1 ? 1e-3 : 2 * uni(gen);
      st.w_lb(k) = uni(gen) < 0.25 ? -INFINITY : w(k) - margin_lb;
      st.w_ub(k) = uni(gen) < 0.25 ? INFINITY : w(k) + margin_ub;
    }
    if (uni(gen) < 0.8) {  // Usually a symmetric input box, as in the MPC.
      st.w_lb(0) = -u_max;
      st.w_ub(0) = u_max;
    }
  }
  return p;
}

struct Kkt {
  double stationarity = 0, dynamics = 0, bound_violation = 0, min_multiplier = INFINITY, complementarity = 0;
  double scale_d = 1, scale_p = 1;
};

// The KKT residuals of a returned solution, computed from the problem's definition (qp.hpp).
Kkt kkt(const QpProblem& p, const QpSolution& s) {
  Kkt k;
  const int n = static_cast<int>(p.stages.size());
  k.scale_p = 1 + p.x0.cwiseAbs().maxCoeff();
  for (int t = 0; t < n; ++t) {
    const QpStage& st = p.stages[t];
    k.scale_d = std::max({k.scale_d, 1 + st.q.cwiseAbs().maxCoeff(), 1 + std::abs(st.r)});
    QpVec5 w;
    w << s.u[t], s.x[t + 1];
    QpVec5 g;
    g(0) = st.R * s.u[t] + st.r + st.B.dot(s.nu[t]);
    g.tail<4>() = st.Q * s.x[t + 1] + st.q - s.nu[t];
    if (t + 1 < n) g.tail<4>() += p.stages[t + 1].A.transpose() * s.nu[t + 1];
    g += -s.lambda_lb[t] + s.lambda_ub[t];
    k.stationarity = std::max(k.stationarity, g.cwiseAbs().maxCoeff());
    k.dynamics = std::max(k.dynamics, (st.A * s.x[t] + st.B * s.u[t] - s.x[t + 1]).cwiseAbs().maxCoeff());
    for (int i = 0; i < 5; ++i) {
      k.min_multiplier = std::min({k.min_multiplier, s.lambda_lb[t](i), s.lambda_ub[t](i)});
      if (std::isfinite(st.w_lb(i))) {
        k.scale_p = std::max(k.scale_p, 1 + std::abs(st.w_lb(i)));
        k.bound_violation = std::max(k.bound_violation, st.w_lb(i) - w(i));
        k.complementarity = std::max(k.complementarity, std::abs(s.lambda_lb[t](i) * (w(i) - st.w_lb(i))));
      } else {
        EXPECT_EQ(s.lambda_lb[t](i), 0.0);
      }
      if (std::isfinite(st.w_ub(i))) {
        k.scale_p = std::max(k.scale_p, 1 + std::abs(st.w_ub(i)));
        k.bound_violation = std::max(k.bound_violation, w(i) - st.w_ub(i));
        k.complementarity = std::max(k.complementarity, std::abs(s.lambda_ub[t](i) * (st.w_ub(i) - w(i))));
      } else {
        EXPECT_EQ(s.lambda_ub[t](i), 0.0);
      }
    }
  }
  return k;
}

// The tolerances this test holds the solver to (QpSettings defaults are 10x tighter on the
// solver's own residuals; these are on the returned point): stationarity and complementarity
// relative to 1 + the largest linear cost term, dynamics and bounds relative to 1 + the largest
// |x0| or finite bound; multipliers non-negative exactly (the iterates stay interior).
constexpr double kTolStationarity = 1e-7;
constexpr double kTolComplementarity = 1e-7;
constexpr double kTolPrimal = 1e-8;

TEST(QpSolver, MeetsKktTolerancesOnThousandRandomInstances) {
  std::mt19937_64 gen(20261214);
  QpSolver solver(40);
  QpSolution sol;
  int max_iterations = 0;
  long total_iterations = 0;
  for (int instance = 0; instance < 1000; ++instance) {
    const QpProblem p = random_problem(gen);
    ASSERT_EQ(solver.solve(p, sol), QpStatus::kSolved)
        << "instance " << instance << " after " << sol.iterations << " iterations: stationarity "
        << sol.stationarity_residual << ", primal " << sol.primal_residual << ", complementarity "
        << sol.complementarity_residual;
    const Kkt k = kkt(p, sol);
    EXPECT_LE(k.stationarity, kTolStationarity * k.scale_d) << "instance " << instance;
    EXPECT_LE(k.complementarity, kTolComplementarity * k.scale_d) << "instance " << instance;
    EXPECT_LE(k.dynamics, kTolPrimal * k.scale_p) << "instance " << instance;
    EXPECT_LE(k.bound_violation, kTolPrimal * k.scale_p) << "instance " << instance;
    EXPECT_GE(k.min_multiplier, 0.0) << "instance " << instance;
    max_iterations = std::max(max_iterations, sol.iterations);
    total_iterations += sol.iterations;
  }
  std::printf("QP random instances: mean %.1f, max %d iterations\n", total_iterations / 1000.0, max_iterations);
  EXPECT_LE(max_iterations, 40);
}

TEST(QpSolver, UnconstrainedProblemIsOneNewtonStep) {
  std::mt19937_64 gen(7);
  QpProblem p = random_problem(gen);
  for (auto& st : p.stages) {
    st.w_lb.setConstant(-INFINITY);
    st.w_ub.setConstant(INFINITY);
  }
  QpSolver solver(40);
  QpSolution sol;
  EXPECT_EQ(solver.solve(p, sol), QpStatus::kSolved);
  EXPECT_EQ(sol.iterations, 1);
  const Kkt k = kkt(p, sol);
  EXPECT_LE(k.stationarity, 1e-9 * k.scale_d);
}

TEST(QpSolver, WarmStartFromTheSolutionConvergesFast) {
  std::mt19937_64 gen(11);
  QpSolver solver(40);
  QpSolution sol;
  for (int i = 0; i < 20; ++i) {
    const QpProblem p = random_problem(gen);
    ASSERT_EQ(solver.solve(p, sol), QpStatus::kSolved);
    const int cold = sol.iterations;
    ASSERT_EQ(solver.solve(p, sol, true), QpStatus::kSolved);
    EXPECT_LE(sol.iterations, cold) << "instance " << i;
  }
}

TEST(QpSolver, SoftBoxesAreAnExactPenalty) {
  // Feasible instances: with a weight above the hard solution's multipliers, the soft problem has
  // the hard solution (no violation). Infeasible ones: solved, with the violation the box needs.
  std::mt19937_64 gen(3);
  QpSolver solver(40);
  QpSolution hard, soft;
  for (int i = 0; i < 100; ++i) {
    QpProblem p = random_problem(gen);
    ASSERT_EQ(solver.solve(p, hard), QpStatus::kSolved);
    double lambda_max = 0;
    for (std::size_t t = 0; t < p.stages.size(); ++t)
      lambda_max = std::max({lambda_max, hard.lambda_lb[t].maxCoeff(), hard.lambda_ub[t].maxCoeff()});
    for (auto& st : p.stages) st.soft_weight << 0, 2 * lambda_max + 1, 2 * lambda_max + 1, 2 * lambda_max + 1, 2 * lambda_max + 1;
    ASSERT_EQ(solver.solve(p, soft), QpStatus::kSolved) << "instance " << i;
    for (std::size_t t = 0; t < p.stages.size(); ++t) {
      // Both meet stationarity to 1e-8 of the gradient scale; with R_t down to 1e-4 an input is
      // determined only to about that over R_t.
      EXPECT_NEAR(soft.u[t], hard.u[t], 1e-3 * (1 + std::abs(hard.u[t]))) << "instance " << i;
      EXPECT_LE(soft.sigma_lb[t].maxCoeff(), 1e-7) << "instance " << i;
      EXPECT_LE(soft.sigma_ub[t].maxCoeff(), 1e-7) << "instance " << i;
    }
  }
  // Initial acceleration 2.5 above a box of 2 that one 0.01 s step cannot reach: violation 0.5 at
  // node 1 (less a snap's worth), none from node 3 on.
  QpProblem p;
  p.stages.resize(10);
  for (std::size_t t = 0; t < p.stages.size(); ++t) {
    QpStage& st = p.stages[t];
    st.A = chain_A(t == 0 ? 0.01 : 0.2);
    st.B = chain_B(t == 0 ? 0.01 : 0.2);
    st.Q = QpVec4(1, 0, 0.03, 0.03).asDiagonal();
    st.R = 1e-6;
    st.w_lb << -40, -INFINITY, -INFINITY, -2, -INFINITY;
    st.w_ub << 40, INFINITY, INFINITY, 2, INFINITY;
    st.soft_weight << 0, 0, 0, 1e3, 0;
  }
  p.x0 << 0, 0, 2.5, 0;
  ASSERT_EQ(solver.solve(p, soft), QpStatus::kSolved);
  EXPECT_NEAR(soft.sigma_ub[0](3), 2.5 - 40 * 0.01 * 0.01 / 2 - 2.0, 1e-6);
  for (std::size_t t = 2; t < p.stages.size(); ++t) EXPECT_LE(soft.sigma_ub[t](3), 1e-7) << "stage " << t;
  EXPECT_GE(soft.lambda_ub[0](3), 0.0);
}

TEST(QpSolver, InfeasibleBoxesAreNotReportedSolved) {
  // A double integrator-like chain that must reach a velocity its input cannot produce.
  QpProblem p;
  p.stages.resize(10);
  for (auto& st : p.stages) {
    st.A = chain_A(0.1);
    st.B = chain_B(0.1);
    st.Q = QpMat4::Identity();
    st.w_lb << -1, -INFINITY, -INFINITY, -INFINITY, -INFINITY;
    st.w_ub << 1, INFINITY, INFINITY, INFINITY, INFINITY;
  }
  p.stages.back().w_lb(2) = 100.0;  // Velocity >= 100 after 1 s with |snap| <= 1.
  QpSolver solver(40);
  QpSolution sol;
  EXPECT_NE(solver.solve(p, sol), QpStatus::kSolved);
}

}  // namespace
}  // namespace uvswarm::flight
