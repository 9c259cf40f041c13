// Mehrotra predictor-corrector interior point with a Riccati solve of the Newton system (qp.hpp).
//
// Notation per stage and bound side (side 0: lower, sign +1; side 1: upper, sign -1):
//   s = sign (w - b) + sigma >= 0 (slack), lambda >= 0; soft sides also sigma >= 0 with gamma >= 0
//   and rho - lambda - gamma = 0. Hard sides keep sigma = 0 and gamma unused (masks).
// The Newton equations of a side, given dw:
//   ds - dsigma = rs + sign dw,  lambda ds + s dlambda = -rc1,  gamma dsigma + sigma dgamma = -rc2,
//   dlambda + dgamma = rsig,
// with rc1 = s lambda - sigma_mu (+ corrector term), rc2 = sigma gamma - sigma_mu (+ ...). Their
// solution: omega = s / lambda + sigma / gamma, tau = rs + rc1 / lambda - (rc2 + sigma rsig) / gamma,
//   dlambda = -(tau + sign dw) / omega,
// so the stationarity row gains D = 1 / omega on the diagonal and sign tau / omega in the linear
// term: an equality-constrained LQ problem in (dw, dnu), solved by a Riccati recursion. The other
// steps are recovered in the well-conditioned order (solve_newton): hard sides ds = rs + sign dw,
// dlambda = (-rc1 - lambda ds) / s; soft sides with lambda > gamma (the penalty active) through
// ds = (-rc1 - s dlambda) / lambda, otherwise through dsigma = (-rc2 - sigma (rsig - dlambda)) / gamma.
#include "uvswarm/flight/qp.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::flight {

namespace {
constexpr double kSign[2] = {1.0, -1.0};
}

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kNumericalError: return "numerical_error";
  }
  return "?";
}

void QpSolution::resize(int num_stages) {
  const auto n = static_cast<std::size_t>(num_stages);
  u.resize(n);
  x.resize(n + 1);
  nu.resize(n);
  lambda_lb.resize(n);
  lambda_ub.resize(n);
  sigma_lb.resize(n);
  sigma_ub.resize(n);
}

QpSolver::QpSolver(int max_stages, QpSettings settings) : max_stages_(max_stages), settings_(settings) {
  UVSWARM_CHECK(max_stages >= 1, "QpSolver needs room for at least one stage");
  UVSWARM_CHECK(settings.max_iterations >= 1 && settings.step_fraction > 0.0 && settings.step_fraction < 1.0 &&
                    settings.initial_slack > 0.0,
                "QpSettings: max_iterations >= 1, 0 < step_fraction < 1, initial_slack > 0");
  const auto n = static_cast<std::size_t>(max_stages);
  for (Side& sd : side_)
    for (auto* v : {&sd.mask, &sd.soft, &sd.bound, &sd.rho, &sd.s, &sd.sigma, &sd.gamma, &sd.rs, &sd.rsig, &sd.inv_s,
                    &sd.inv_omega, &sd.tau})
      v->resize(n);
  for (auto* v : {&rd_, &D_, &qt_, &ref_dw_}) v->resize(n);
  rp_.resize(n);
  rc_.resize(n);
  ref_dnu_.resize(n);
  P_.resize(n + 1);
  K_.resize(n);
  S_.resize(n);
  pv_.resize(n + 1);
  kff_.resize(n);
  for (Direction* d : {&aff_, &cor_}) {
    d->dw.resize(n);
    d->dnu.resize(n);
    for (int k = 0; k < 2; ++k)
      for (auto* v : {&d->ds[k], &d->dl[k], &d->dsig[k], &d->dgam[k]}) v->resize(n);
  }
}

// Residuals of the KKT system at the current iterate (rd_, rp_, and per side rs, rsig).
void QpSolver::compute_residuals(const QpProblem& p, const QpSolution& s) {
  const int n = s.num_stages();
  for (int t = 0; t < n; ++t) {
    const QpStage& st = p.stages[t];
    const auto i = static_cast<std::size_t>(t);
    rp_[i] = st.A * s.x[i] + st.B * s.u[i] - s.x[i + 1];
    QpVec5 w;
    w << s.u[i], s.x[i + 1];
    // dL/du_t and dL/dx_{t+1}.
    QpVec5 g;
    g(0) = st.R * s.u[i] + st.r + st.B.dot(s.nu[i]);
    g.tail<4>() = st.Q * s.x[i + 1] + st.q - s.nu[i];
    if (t + 1 < n) g.tail<4>() += p.stages[i + 1].A.transpose() * s.nu[i + 1];
    rd_[i] = g - s.lambda_lb[i] + s.lambda_ub[i];
    for (int k = 0; k < 2; ++k) {
      Side& sd = side_[k];
      sd.rs[i] = sd.mask[i].cwiseProduct(kSign[k] * (w - sd.bound[i]) + sd.sigma[i] - sd.s[i]);
      sd.rsig[i] = sd.soft[i].cwiseProduct(sd.rho[i] - lambda(s, k)[i] - sd.gamma[i]);
    }
  }
}

// The barrier terms of the current iterate (1/s, 1/omega, D), then the Riccati factorization of the
// Newton system's LQ problem: P_t, feedback K_t and pivot S_t from the last stage back. False on a
// pivot that is not positive (the problem is not strictly convex along the dynamics).
bool QpSolver::factorize(const QpProblem& p, const QpSolution& s) {
  const int n = s.num_stages();
  for (int t = 0; t < n; ++t) {
    const auto i = static_cast<std::size_t>(t);
    D_[i].setZero();
    for (int k = 0; k < 2; ++k) {
      Side& sd = side_[k];
      const QpVec5& l = lambda(s, k)[i];
      for (int c = 0; c < 5; ++c) {
        if (sd.mask[i](c) == 0.0) {
          sd.inv_s[i](c) = 0.0;
          sd.inv_omega[i](c) = 0.0;
          continue;
        }
        sd.inv_s[i](c) = 1.0 / sd.s[i](c);
        // 1 / omega, omega = s / lambda + sigma / gamma (hard sides: lambda / s exactly).
        sd.inv_omega[i](c) = sd.soft[i](c) > 0.0 ? 1.0 / (sd.s[i](c) / l(c) + sd.sigma[i](c) / sd.gamma[i](c))
                                             : l(c) * sd.inv_s[i](c);
        D_[i](c) += sd.inv_omega[i](c);
      }
    }
  }
  const auto last = static_cast<std::size_t>(n - 1);
  P_[last + 1] = p.stages[last].Q;
  P_[last + 1].diagonal() += D_[last].tail<4>();
  for (int t = n - 1; t >= 0; --t) {
    const auto i = static_cast<std::size_t>(t);
    const QpStage& st = p.stages[i];
    const QpMat4& P = P_[i + 1];
    const QpVec4 PB = P * st.B;
    const double S = st.R + D_[i](0) + st.B.dot(PB);
    if (!(S > 0.0) || !std::isfinite(S)) return false;
    S_[i] = S;
    K_[i] = -(st.A.transpose() * PB) / S;
    if (t >= 1) {
      // P_t = Q~_t + A' P A - S K K' (Q~_t: the Hessian of x_t, from stage t-1).
      QpMat4 Pt = st.A.transpose() * (P * st.A) - S * K_[i] * K_[i].transpose();
      Pt += p.stages[i - 1].Q;
      Pt.diagonal() += D_[i - 1].tail<4>();
      P_[i] = 0.5 * (Pt + Pt.transpose());
    }
  }
  return true;
}

// One Newton direction on the factorization: the right-hand side with centring sigma_mu (and the
// Mehrotra second-order terms from aff_ when `corrector`), the Riccati solve for (dw, dnu), then
// the steps of slacks and multipliers (file comment), then iterative refinement.
void QpSolver::solve_newton(const QpProblem& p, const QpSolution& s, double sigma_mu, bool corrector,
                            Direction& d) {
  const int n = s.num_stages();
  for (int t = 0; t < n; ++t) {
    const auto i = static_cast<std::size_t>(t);
    qt_[i] = rd_[i];
    for (int k = 0; k < 2; ++k) {
      Side& sd = side_[k];
      const QpVec5& l = lambda(s, k)[i];
      for (int c = 0; c < 5; ++c) {
        if (sd.mask[i](c) == 0.0) {
          d.dl[k][i](c) = 0.0;
          d.dgam[k][i](c) = 0.0;
          sd.tau[i](c) = 0.0;
          continue;
        }
        double rc1 = sd.s[i](c) * l(c) - sigma_mu, rc2 = 0.0;
        if (corrector) rc1 += aff_.ds[k][i](c) * aff_.dl[k][i](c);
        double tau;
        if (sd.soft[i](c) > 0.0) {
          rc2 = sd.sigma[i](c) * sd.gamma[i](c) - sigma_mu;
          if (corrector) rc2 += aff_.dsig[k][i](c) * aff_.dgam[k][i](c);
          tau = sd.rs[i](c) + rc1 / l(c) - (rc2 + sd.sigma[i](c) * sd.rsig[i](c)) / sd.gamma[i](c);
          qt_[i](c) += kSign[k] * tau * sd.inv_omega[i](c);
        } else {
          tau = 0.0;
          qt_[i](c) += kSign[k] * (rc1 + l(c) * sd.rs[i](c)) * sd.inv_s[i](c);
        }
        // Kept for the steps below.
        sd.tau[i](c) = tau;
        d.dl[k][i](c) = rc1;
        d.dgam[k][i](c) = rc2;
      }
    }
  }
  lq_solve(p, n, qt_, rp_, d.dw, d.dnu);
  for (int t = 0; t < n; ++t) {
    const auto i = static_cast<std::size_t>(t);
    for (int k = 0; k < 2; ++k) {
      Side& sd = side_[k];
      const QpVec5& l = lambda(s, k)[i];
      for (int c = 0; c < 5; ++c) {
        if (sd.mask[i](c) == 0.0) {
          d.ds[k][i](c) = d.dl[k][i](c) = d.dsig[k][i](c) = d.dgam[k][i](c) = 0.0;
          continue;
        }
        const double rc1 = d.dl[k][i](c), rc2 = d.dgam[k][i](c), sdw = kSign[k] * d.dw[i](c);
        if (sd.soft[i](c) == 0.0) {
          d.ds[k][i](c) = sd.rs[i](c) + sdw;
          d.dl[k][i](c) = (-rc1 - l(c) * d.ds[k][i](c)) * sd.inv_s[i](c);
          d.dsig[k][i](c) = d.dgam[k][i](c) = 0.0;
          continue;
        }
        const double dl = -(sd.tau[i](c) + sdw) * sd.inv_omega[i](c);
        d.dl[k][i](c) = dl;
        d.dgam[k][i](c) = sd.rsig[i](c) - dl;
        if (l(c) > sd.gamma[i](c)) {
          d.ds[k][i](c) = (-rc1 - sd.s[i](c) * dl) / l(c);
          d.dsig[k][i](c) = d.ds[k][i](c) - sd.rs[i](c) - sdw;
        } else {
          d.dsig[k][i](c) = (-rc2 - sd.sigma[i](c) * (sd.rsig[i](c) - dl)) / sd.gamma[i](c);
          d.ds[k][i](c) = sd.rs[i](c) + sdw + d.dsig[k][i](c);
        }
      }
    }
  }
  // Iterative refinement (of the corrector, once mu <= 1e-3 scale). With active bounds the barrier
  // diagonal grows like 1/slack and the Riccati solve loses digits in the multiplier steps; the residual of the unreduced Newton system's
  // stationarity row, formed from moderate quantities, is accurate, so solving for a correction
  // with it as right-hand side recovers them (the other rows hold by construction).
  for (int pass = 0; pass < (corrector && refine_ ? 2 : 0); ++pass) {
    double worst = 0.0;
    for (int t = 0; t < n; ++t) {
      const auto i = static_cast<std::size_t>(t);
      const QpStage& st = p.stages[i];
      QpVec5 e;
      e(0) = st.R * d.dw[i](0) + st.B.dot(d.dnu[i]);
      e.tail<4>() = st.Q * d.dw[i].tail<4>() - d.dnu[i];
      if (t + 1 < n) e.tail<4>() += p.stages[i + 1].A.transpose() * d.dnu[i + 1];
      e += rd_[i] - d.dl[0][i] + d.dl[1][i];
      qt_[i] = e;
      worst = std::max(worst, e.cwiseAbs().maxCoeff());
    }
    if (worst <= refine_threshold_) break;
    for (int t = 0; t < n; ++t) {
      const auto i = static_cast<std::size_t>(t);
      const QpStage& st = p.stages[i];
      const QpVec4 dx = t > 0 ? QpVec4(d.dw[i - 1].tail<4>()) : QpVec4::Zero();
      rc_[i] = st.A * dx + st.B * d.dw[i](0) - d.dw[i].tail<4>() + rp_[i];
    }
    lq_solve(p, n, qt_, rc_, ref_dw_, ref_dnu_);
    for (int t = 0; t < n; ++t) {
      const auto i = static_cast<std::size_t>(t);
      d.dw[i] += ref_dw_[i];
      d.dnu[i] += ref_dnu_[i];
      for (int k = 0; k < 2; ++k) {
        Side& sd = side_[k];
        const QpVec5& l = lambda(s, k)[i];
        for (int c = 0; c < 5; ++c) {
          if (sd.mask[i](c) == 0.0) continue;
          const double sdw = kSign[k] * ref_dw_[i](c);
          if (sd.soft[i](c) == 0.0) {
            d.ds[k][i](c) += sdw;
            d.dl[k][i](c) -= l(c) * sdw * sd.inv_s[i](c);
            continue;
          }
          const double dl = -sdw * sd.inv_omega[i](c);
          double ds, dsig;
          if (l(c) > sd.gamma[i](c)) {
            ds = -sd.s[i](c) * dl / l(c);
            dsig = ds - sdw;
          } else {
            dsig = sd.sigma[i](c) * dl / sd.gamma[i](c);
            ds = sdw + dsig;
          }
          d.dl[k][i](c) += dl;
          d.dgam[k][i](c) -= dl;
          d.ds[k][i](c) += ds;
          d.dsig[k][i](c) += dsig;
        }
      }
    }
  }
}

// The LQ problem of a Newton system on the current factorization: stage linear terms `lin`
// (q~_t), dynamics offsets `c` (dx_{t+1} = A dx_t + B du_t + c_t, dx_0 = 0) -> steps dw, dnu.
void QpSolver::lq_solve(const QpProblem& p, int n, const std::vector<QpVec5>& lin, const std::vector<QpVec4>& c,
                        std::vector<QpVec5>& dw, std::vector<QpVec4>& dnu) {
  // Backward: value-function gradients p_t and feed-forward k_t.
  pv_[static_cast<std::size_t>(n)] = lin[static_cast<std::size_t>(n - 1)].tail<4>();
  for (int t = n - 1; t >= 0; --t) {
    const auto i = static_cast<std::size_t>(t);
    const QpStage& st = p.stages[i];
    const QpVec4 wv = P_[i + 1] * c[i] + pv_[i + 1];
    const double k = -(lin[i](0) + st.B.dot(wv)) / S_[i];
    kff_[i] = k;
    if (t >= 1) pv_[i] = lin[i - 1].tail<4>() + st.A.transpose() * wv - (S_[i] * k) * K_[i];
  }
  // Forward: dx_0 = 0, du_t = K_t' dx_t + k_t, dx_{t+1} = A dx_t + B du_t + c_t; dnu from the
  // value-function gradient.
  QpVec4 dx = QpVec4::Zero();
  for (int t = 0; t < n; ++t) {
    const auto i = static_cast<std::size_t>(t);
    const QpStage& st = p.stages[i];
    const double du = K_[i].dot(dx) + kff_[i];
    const QpVec4 dxn = st.A * dx + st.B * du + c[i];
    dw[i] << du, dxn;
    dnu[i] = P_[i + 1] * dxn + pv_[i + 1];
    dx = dxn;
  }
}

// Largest alpha (capped at 1e3) keeping slacks, multipliers, violations and their multipliers
// non-negative along the direction.
double QpSolver::max_step(const QpSolution& s, const Direction& d) const {
  double alpha = 1e3;
  // alpha <= -v / dv where dv < 0, i.e. v + alpha dv >= 0; division only where it binds.
  const auto limit = [&alpha](const QpVec5& v, const QpVec5& dv) {
    for (int k = 0; k < 5; ++k)
      if (v(k) + alpha * dv(k) < 0.0) alpha = -v(k) / dv(k);
  };
  for (int t = 0; t < s.num_stages(); ++t) {
    const auto i = static_cast<std::size_t>(t);
    for (int k = 0; k < 2; ++k) {
      limit(side_[k].s[i], d.ds[k][i]);
      limit(lambda(s, k)[i], d.dl[k][i]);
      if (!any_soft_) continue;
      limit(side_[k].sigma[i], d.dsig[k][i]);
      limit(side_[k].gamma[i], d.dgam[k][i]);
    }
  }
  return alpha;
}

QpStatus QpSolver::solve(const QpProblem& p, QpSolution& s, bool warm_start) {
  const int n = static_cast<int>(p.stages.size());
  UVSWARM_CHECK(n >= 1 && n <= max_stages_, "QpSolver::solve: number of stages outside 1 .. max_stages");
  s.resize(n);
  s.x[0] = p.x0;

  // Bounds, masks and the scales of the tolerances.
  double scale_d = 1.0, scale_p = 1.0 + p.x0.cwiseAbs().maxCoeff();
  int num_ineq = 0;
  any_soft_ = false;
  for (int t = 0; t < n; ++t) {
    const auto i = static_cast<std::size_t>(t);
    const QpStage& st = p.stages[i];
    UVSWARM_CHECK((st.Q - st.Q.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + st.Q.cwiseAbs().maxCoeff()),
                  "QpSolver::solve: a stage Hessian Q_t is not symmetric");
    UVSWARM_CHECK((st.w_lb.array() <= st.w_ub.array()).all(), "QpSolver::solve: a lower bound exceeds its upper bound");
    UVSWARM_CHECK((st.soft_weight.array() >= 0.0).all(), "QpSolver::solve: a soft weight is negative");
    scale_d = std::max({scale_d, 1.0 + st.q.cwiseAbs().maxCoeff(), 1.0 + std::abs(st.r)});
    for (int k = 0; k < 2; ++k) {
      Side& sd = side_[k];
      const QpVec5& b = k == 0 ? st.w_lb : st.w_ub;
      for (int c = 0; c < 5; ++c) {
        const bool has = std::isfinite(b(c));
        const bool soft = has && st.soft_weight(c) > 0.0;
        sd.mask[i](c) = has ? 1.0 : 0.0;
        sd.soft[i](c) = soft ? 1.0 : 0.0;
        sd.bound[i](c) = has ? b(c) : 0.0;
        sd.rho[i](c) = soft ? st.soft_weight(c) : 0.0;
        if (has) scale_p = std::max(scale_p, 1.0 + std::abs(b(c)));
        num_ineq += static_cast<int>(has) + static_cast<int>(soft);
        any_soft_ = any_soft_ || soft;
      }
    }
  }

  // Initial point. Cold: inputs 0 (clipped into their box), states rolled out, nu 0, multipliers 1.
  // Both: slacks at least `floor` inside their bounds (soft bounds by a violation sigma where the
  // point lies outside), gamma = rho - lambda.
  const double floor = warm_start ? 1e-2 * settings_.initial_slack : settings_.initial_slack;
  for (int t = 0; t < n; ++t) {
    const auto i = static_cast<std::size_t>(t);
    const QpStage& st = p.stages[i];
    if (!warm_start) {
      double u = 0.0;
      if (side_[0].mask[i](0) > 0.0) u = std::max(u, side_[0].bound[i](0));
      if (side_[1].mask[i](0) > 0.0) u = std::min(u, side_[1].bound[i](0));
      s.u[i] = u;
      s.x[i + 1] = st.A * s.x[i] + st.B * u;
      s.nu[i].setZero();
      s.lambda_lb[i] = side_[0].mask[i];
      s.lambda_ub[i] = side_[1].mask[i];
    } else {
      s.lambda_lb[i] = side_[0].mask[i].cwiseProduct(s.lambda_lb[i].cwiseMax(1e-2));
      s.lambda_ub[i] = side_[1].mask[i].cwiseProduct(s.lambda_ub[i].cwiseMax(1e-2));
    }
    QpVec5 w;
    w << s.u[i], s.x[i + 1];
    for (int k = 0; k < 2; ++k) {
      Side& sd = side_[k];
      QpVec5& l = lambda(s, k)[i];
      for (int c = 0; c < 5; ++c) {
        if (sd.mask[i](c) == 0.0) {
          sd.s[i](c) = 1.0;
          sd.sigma[i](c) = 0.0;
          sd.gamma[i](c) = 1.0;
          continue;
        }
        const double gap = kSign[k] * (w(c) - sd.bound[i](c));
        if (sd.soft[i](c) > 0.0) {
          // gamma = rho - lambda (dual feasible); sigma covers the violation of the initial point,
          // plus 1 / gamma so that sigma gamma >= 1 like s lambda.
          l(c) = std::min(l(c), 0.5 * sd.rho[i](c));
          sd.gamma[i](c) = sd.rho[i](c) - l(c);
          sd.sigma[i](c) = std::max(0.0, -gap) + 1.0 / sd.gamma[i](c);
        } else {
          sd.sigma[i](c) = 0.0;
          sd.gamma[i](c) = 1.0;
        }
        sd.s[i](c) = std::max(gap + sd.sigma[i](c), floor);
      }
    }
  }

  const double tol_d = settings_.tol_stationarity * scale_d;
  const double tol_p = settings_.tol_feasibility * scale_p;
  const double tol_c = settings_.tol_complementarity * scale_d;
  refine_threshold_ = 0.1 * tol_d;
  s.status = QpStatus::kMaxIterations;
  for (int iter = 0;; ++iter) {
    // Measure the KKT conditions at the current point.
    compute_residuals(p, s);
    double stat = 0.0, prim = 0.0, comp = 0.0, mu = 0.0, lambda_max = 0.0;
    for (int t = 0; t < n; ++t) {
      const auto i = static_cast<std::size_t>(t);
      QpVec5 w;
      w << s.u[i], s.x[i + 1];
      stat = std::max(stat, rd_[i].cwiseAbs().maxCoeff());
      prim = std::max(prim, rp_[i].cwiseAbs().maxCoeff());
      for (int k = 0; k < 2; ++k) {
        const Side& sd = side_[k];
        const QpVec5& l = lambda(s, k)[i];
        const QpVec5 gap = sd.mask[i].cwiseProduct(kSign[k] * (w - sd.bound[i]) + sd.sigma[i]);
        prim = std::max({prim, sd.rs[i].cwiseAbs().maxCoeff(), (-gap).maxCoeff()});
        const QpVec5 c1 = sd.s[i].cwiseProduct(l);
        mu += c1.sum();
        comp = std::max({comp, c1.maxCoeff(), l.cwiseProduct(gap).cwiseAbs().maxCoeff()});
        if (any_soft_) {
          const QpVec5 c2 = sd.sigma[i].cwiseProduct(sd.gamma[i]);
          stat = std::max(stat, sd.rsig[i].cwiseAbs().maxCoeff());
          mu += c2.sum();
          comp = std::max(comp, c2.maxCoeff());
        }
        lambda_max = std::max(lambda_max, l.maxCoeff());
      }
    }
    s.stationarity_residual = stat;
    s.primal_residual = prim;
    s.complementarity_residual = comp;
    s.iterations = iter;
    if (!std::isfinite(stat + prim + comp)) {
      s.status = QpStatus::kNumericalError;
      break;
    }
    if (stat <= tol_d && prim <= tol_p && comp <= tol_c) {
      s.status = QpStatus::kSolved;
      break;
    }
    if (lambda_max > settings_.divergence) {
      s.status = QpStatus::kInfeasible;
      break;
    }
    if (iter == settings_.max_iterations) break;
    mu = num_ineq > 0 ? mu / num_ineq : 0.0;
    // Refine the corrector's direction once the barrier is steep (refinement comment below).
    refine_ = mu <= 1e-3 * scale_d;

    if (!factorize(p, s)) {
      s.status = QpStatus::kNumericalError;
      break;
    }
    // Predictor (affine scaling), then the centring parameter sigma = (mu_aff / mu)^3.
    solve_newton(p, s, 0.0, false, aff_);
    double sigma_mu = 0.0;
    if (num_ineq > 0) {
      const double a = std::min(1.0, max_step(s, aff_));
      double mu_aff = 0.0;
      for (int t = 0; t < n; ++t) {
        const auto i = static_cast<std::size_t>(t);
        for (int k = 0; k < 2; ++k) {
          const Side& sd = side_[k];
          mu_aff += (sd.s[i] + a * aff_.ds[k][i]).dot(lambda(s, k)[i] + a * aff_.dl[k][i]) +
                    (sd.sigma[i] + a * aff_.dsig[k][i]).dot(sd.gamma[i] + a * aff_.dgam[k][i]);
        }
      }
      mu_aff /= num_ineq;
      const double ratio = mu > 0.0 ? mu_aff / mu : 0.0;
      sigma_mu = ratio * ratio * ratio * mu;
    }
    // Corrector (centring + second-order term), then the step.
    solve_newton(p, s, sigma_mu, true, cor_);
    const double alpha = std::min(1.0, settings_.step_fraction * max_step(s, cor_));
    for (int t = 0; t < n; ++t) {
      const auto i = static_cast<std::size_t>(t);
      s.u[i] += alpha * cor_.dw[i](0);
      s.x[i + 1] += alpha * cor_.dw[i].tail<4>();
      s.nu[i] += alpha * cor_.dnu[i];
      for (int k = 0; k < 2; ++k) {
        Side& sd = side_[k];
        sd.s[i] += alpha * cor_.ds[k][i];
        lambda(s, k)[i] += alpha * cor_.dl[k][i];
        sd.sigma[i] += alpha * cor_.dsig[k][i];
        sd.gamma[i] += alpha * cor_.dgam[k][i];
      }
    }
  }
  for (int t = 0; t < n; ++t) {
    const auto i = static_cast<std::size_t>(t);
    s.sigma_lb[i] = side_[0].sigma[i];
    s.sigma_ub[i] = side_[1].sigma[i];
  }
  return s.status;
}

}  // namespace uvswarm::flight
