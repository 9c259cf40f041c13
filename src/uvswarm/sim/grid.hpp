// Uniform grid for fixed-radius neighbor queries over points (cell = query radius).
// Rebuilt every tick by counting sort into flat arrays: no allocation once capacities settle.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::sim {

using geometry::Vec3;

class UniformGrid {
 public:
  /// Sorts `points` into cells of edge `cell_m` (> 0). Points must stay alive and unchanged
  /// until the next build.
  void build(const std::vector<Vec3>& points, double cell_m);

  /// Calls fn(j) for every point j within `radius_m` (<= cell edge) of `p` (including any point
  /// at p itself). Order is deterministic (by cell, then by index).
  template <class Fn>
  void for_each_within(const Vec3& p, double radius_m, Fn&& fn) const {
    const double r2 = radius_m * radius_m;
    const int cx = cell_coord(p.x(), 0), cy = cell_coord(p.y(), 1), cz = cell_coord(p.z(), 2);
    for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, dims_[2] - 1); ++z)
      for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, dims_[1] - 1); ++y)
        for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, dims_[0] - 1); ++x) {
          const std::size_t c = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
          for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
            const std::uint32_t j = order_[k];
            if (((*points_)[j] - p).squaredNorm() <= r2) fn(static_cast<int>(j));
          }
        }
  }

 private:
  int cell_coord(double v, int axis) const {
    const int c = static_cast<int>(std::floor((v - origin_[axis]) * inv_cell_));
    return std::clamp(c, 0, dims_[axis] - 1);
  }

  const std::vector<Vec3>* points_ = nullptr;
  double origin_[3] = {0, 0, 0};
  double inv_cell_ = 1.0;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> start_;  // Prefix sums of cell counts (size cells + 1).
  std::vector<std::uint32_t> order_;  // Point indices sorted by cell.
  std::vector<std::uint32_t> cell_of_;
};

}  // namespace uvswarm::sim
