#include "uvswarm/sim/metrics.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <Spectra/MatOp/SparseSymShiftSolve.h>
#include <Spectra/SymEigsShiftSolver.h>
#include <limits>
#include <numeric>

namespace uvswarm::sim::metrics {

PairStats pair_distances(const std::vector<Vec3>& p) {
  PairStats s{std::numeric_limits<double>::infinity(), 0.0};
  const std::size_t n = p.size();
  if (n < 2) return s;
  double sum = 0.0, min2 = std::numeric_limits<double>::infinity();
  std::vector<double> nearest2(n, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d2 = (p[i] - p[j]).squaredNorm();
      min2 = std::min(min2, d2);
      nearest2[i] = std::min(nearest2[i], d2);
      nearest2[j] = std::min(nearest2[j], d2);
      sum += std::sqrt(d2);
    }
  s.min_m = std::sqrt(min2);
  for (double d2 : nearest2) s.mean_nearest_m += std::sqrt(d2) / static_cast<double>(n);
  s.mean_m = sum / (0.5 * static_cast<double>(n) * static_cast<double>(n - 1));
  return s;
}

namespace {
Vec3 unit_or_zero(const Vec3& v) {
  const double n = v.norm();
  return n > 1e-6 ? Vec3(v / n) : Vec3::Zero();
}
}  // namespace

double order(const std::vector<Vec3>& p, const std::vector<Vec3>& v, double radius_m, const UniformGrid& grid) {
  double total = 0.0;
  int counted = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 ui = unit_or_zero(v[i]);
    double sum = 0.0;
    int k = 0;
    grid.for_each_within(p[i], radius_m, [&](int j) {
      if (j == static_cast<int>(i)) return;
      sum += ui.dot(unit_or_zero(v[j]));
      ++k;
    });
    if (k > 0) {
      total += sum / k;
      ++counted;
    }
  }
  return counted > 0 ? total / counted : 0.0;
}

double deviation_energy(const std::vector<Vec3>& p, double d_m, const UniformGrid& grid) {
  const double r = 1.2 * d_m;
  double sum = 0.0;
  long edges = 0;  // Directed pairs (i, j) with j in N_i; |E| counts each undirected edge once.
  for (std::size_t i = 0; i < p.size(); ++i)
    grid.for_each_within(p[i], r, [&](int j) {
      if (j == static_cast<int>(i)) return;
      const double e = (p[j] - p[i]).norm() - d_m;
      sum += e * e;
      ++edges;
    });
  return sum / (static_cast<double>(edges / 2) + 1.0) / (d_m * d_m);
}

int components(const std::vector<Vec3>& p, double radius_m, const UniformGrid& grid) {
  std::vector<int> parent(p.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  int count = static_cast<int>(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    grid.for_each_within(p[i], radius_m, [&](int j) {
      const int a = find(static_cast<int>(i)), b = find(j);
      if (a != b) {
        parent[std::max(a, b)] = std::min(a, b);
        --count;
      }
    });
  return count;
}

double union_metric(int n, int comps) {
  return n <= 1 ? 1.0 : static_cast<double>(n - comps) / static_cast<double>(n - 1);
}

double connectivity(const std::vector<Vec3>& p, double radius_m, const UniformGrid& grid, int comps, int dense_below) {
  const int n = static_cast<int>(p.size());
  if (n < 2 || comps > 1) return 0.0;
  if (n < dense_below) {
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
      grid.for_each_within(p[i], radius_m, [&](int j) {
        if (j == i) return;
        L(i, j) = -1.0;
        L(i, i) += 1.0;
      });
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(L, Eigen::EigenvaluesOnly);
    return std::max(0.0, solver.eigenvalues()[1]) / n;  // Ascending order: [0] is the zero mode.
  }
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> degree(n, 0.0);
  for (int i = 0; i < n; ++i)
    grid.for_each_within(p[i], radius_m, [&](int j) {
      if (j == i) return;
      entries.emplace_back(i, j, -1.0);
      degree[i] += 1.0;
    });
  for (int i = 0; i < n; ++i) entries.emplace_back(i, i, degree[i]);
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(entries.begin(), entries.end());
  // L is positive semi-definite with one zero eigenvalue (connected): the two eigenvalues nearest
  // a small negative shift are 0 and lambda_2, and L - shift I is positive definite.
  constexpr double kShift = -1e-3;
  Spectra::SparseSymShiftSolve<double> op(L);
  Spectra::SymEigsShiftSolver<Spectra::SparseSymShiftSolve<double>> eigs(op, 2, std::min(n, 20), kShift);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
  if (eigs.info() != Spectra::CompInfo::Successful) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd values = eigs.eigenvalues();
  return std::max(0.0, values.maxCoeff()) / n;
}

}  // namespace uvswarm::sim::metrics
