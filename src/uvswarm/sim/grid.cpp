#include "uvswarm/sim/grid.hpp"

#include <algorithm>

namespace uvswarm::sim {

void UniformGrid::build(const std::vector<Vec3>& points, double cell_m) {
  points_ = &points;
  const std::size_t n = points.size();
  Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
  if (n > 0) {
    lo = hi = points[0];
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  // Cap the cell count near the point count: a swarm spread thin gets bigger cells, which keeps
  // queries correct (radius <= cell edge still holds) and memory bounded.
  double cell = cell_m;
  const double max_cells = 8.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / cell) + 1.0;
    if (cells <= max_cells) break;
    cell *= 1.5;
  }
  inv_cell_ = 1.0 / cell;
  std::size_t total = 1;
  for (int a = 0; a < 3; ++a) {
    origin_[a] = lo[a];
    dims_[a] = static_cast<int>(std::floor((hi[a] - lo[a]) * inv_cell_)) + 1;
    total *= static_cast<std::size_t>(dims_[a]);
  }
  start_.reserve(static_cast<std::size_t>(max_cells) + 1);  // The cap bounds total: no allocation once warm.
  start_.assign(total + 1, 0);
  cell_of_.resize(n);
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = points[i];
    const std::size_t c =
        (static_cast<std::size_t>(cell_coord(p.z(), 2)) * dims_[1] + cell_coord(p.y(), 1)) * dims_[0] +
        cell_coord(p.x(), 0);
    cell_of_[i] = static_cast<std::uint32_t>(c);
    ++start_[c + 1];
  }
  for (std::size_t c = 0; c < total; ++c) start_[c + 1] += start_[c];
  // Stable placement: indices ascend within each cell.
  for (std::size_t i = 0; i < n; ++i) order_[start_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  // start_[c] now holds the end of cell c; shift back to get the starts.
  for (std::size_t c = total; c > 0; --c) start_[c] = start_[c - 1];
  start_[0] = 0;
}

}  // namespace uvswarm::sim
