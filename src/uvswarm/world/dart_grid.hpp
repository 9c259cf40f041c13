// The spatial hash of dart throwing (the forest's trunks, the swarm's start positions): cells of the
// spacing's size, so a dart that comes within the spacing of a placed item can only meet one in the
// 3^N cells around its own. O(1) per dart instead of O(items); the same decisions as checking every item.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace uvswarm::world {

template <int N>
class DartGrid {
 public:
  using Offset = Eigen::Matrix<double, N, 1>;
  using Cell = std::array<std::int64_t, N>;

  explicit DartGrid(double cell_m) : cell_m_(cell_m) {}

  /// The cell of an offset from the grid's origin, m. Clamped per axis (a pair nearer than the cell
  /// size still falls in neighbouring cells).
  Cell cell(const Offset& offset_m) const {
    Cell c;
    for (int a = 0; a < N; ++a)
      c[a] = static_cast<std::int64_t>(std::clamp(std::floor(offset_m[a] / cell_m_), -1.0e6, 1.0e6));
    return c;
  }

  void insert(const Cell& c, int item) { cells_[key(c)].push_back(item); }

  /// True when `hit(item)` holds for an item in the cells next to `c` (its own included).
  template <class Hit>
  bool any_near(const Cell& c, Hit&& hit) const {
    Cell n;
    return visit(c, n, 0, hit);
  }

 private:
  // One key per cell (a key shared by two cells only adds candidates).
  static std::uint64_t key(const Cell& c) {
    std::uint64_t k = 0;
    for (int a = 0; a < N; ++a) k = k * 4'000'037 + static_cast<std::uint64_t>(c[a] + 2'000'000);
    return k;
  }

  template <class Hit>
  bool visit(const Cell& c, Cell& n, int axis, Hit& hit) const {
    if (axis == N) {
      const auto it = cells_.find(key(n));
      return it != cells_.end() && std::any_of(it->second.begin(), it->second.end(), hit);
    }
    for (std::int64_t d = -1; d <= 1; ++d) {
      n[axis] = c[axis] + d;
      if (visit(c, n, axis + 1, hit)) return true;
    }
    return false;
  }

  double cell_m_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

}  // namespace uvswarm::world
