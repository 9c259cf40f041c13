// Swarm metrics of REFERENCE §5, computed from the truth (positions and velocities in W).
#pragma once

#include <vector>

#include "uvswarm/sim/grid.hpp"

namespace uvswarm::sim::metrics {

struct PairStats {
  double min_m = 0.0;    ///< Minimum pairwise distance, m (+inf for fewer than 2 UAVs).
  double mean_m = 0.0;   ///< Mean over all pairs, m (0 for fewer than 2 UAVs).
  double mean_nearest_m = 0.0;  ///< Mean over UAVs of the distance to the nearest other UAV, m (0 below 2 UAVs).
};

/// Exact minimum and mean over all pairs (O(n^2); called at the metrics rate).
PairStats pair_distances(const std::vector<Vec3>& p_W);

/// SwarmLab order: (1/N') sum_i (1/|N_i|) sum_{j in N_i} v^_i . v^_j over the N' UAVs that have
/// neighbors within `radius_m` (v^ = 0 for a UAV at rest). 1 when every neighbor flies alike.
/// `grid` must be built on p_W with a cell >= radius_m. Returns 0 when no UAV has a neighbor.
double order(const std::vector<Vec3>& p_W, const std::vector<Vec3>& v_W, double radius_m, const UniformGrid& grid);

/// Olfati-Saber's alpha-lattice deviation energy normalized by d^2:
/// E = 1/(|E| + 1) sum_i sum_{j in N_i} (|q_j - q_i| - d)^2 / d^2, with N_i the UAVs within
/// 1.2 d (Olfati-Saber's interaction range ratio). 0 for a perfect lattice.
double deviation_energy(const std::vector<Vec3>& p_W, double d_m, const UniformGrid& grid);

/// Number of connected components of the graph with edges between UAVs within `radius_m`.
int components(const std::vector<Vec3>& p_W, double radius_m, const UniformGrid& grid);

/// SwarmLab union: (N - components) / (N - 1); 1 for a single UAV.
double union_metric(int n, int components);

/// Algebraic connectivity lambda_2 of that graph's Laplacian divided by N (0 when disconnected).
/// Below `dense_below` UAVs: all eigenvalues of the dense Laplacian (O(n^3)); from there on: the
/// two eigenvalues nearest a small negative shift of the sparse Laplacian, by shift-and-invert
/// Lanczos (Spectra), which costs a sparse factorization.
double connectivity(const std::vector<Vec3>& p_W, double radius_m, const UniformGrid& grid, int components,
                    int dense_below = 200);

}  // namespace uvswarm::sim::metrics
