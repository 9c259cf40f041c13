#include "uvswarm/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "uvswarm/world/random.hpp"

namespace uvswarm::world {

double nearest_obstacle_distance(const World& w, const Vec3& p_W) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : w.cylinders) best = std::min(best, geometry::solid_distance(c, p_W));
  for (const auto& wall : w.walls) best = std::min(best, geometry::solid_distance(wall, p_W));
  return best;
}

Forest generate_forest(const ForestSpec& spec, std::uint64_t seed) {
  Forest forest;
  const Vec2 size = spec.max_W - spec.min_W;
  forest.requested = static_cast<int>(std::lround(spec.density_per_m2 * size.x() * size.y()));
  Rng rng(seed, 0, kStreamForest);
  // Dart throwing: a fixed attempt budget per requested trunk keeps the run time bounded and
  // the result a pure function of (spec, seed).
  const int attempts = 200 * std::max(1, forest.requested);
  const double spacing2 = spec.min_spacing_m * spec.min_spacing_m;
  // A dart is checked only against the trunks in the spacing-sized cells (from min_W; clamped, which
  // keeps a pair nearer than the spacing in neighbouring cells) next to its own: O(1) per dart, not
  // O(trunks); the same decisions, so the same forest.
  const auto cell = [&](double offset_m) {
    return static_cast<std::int64_t>(std::clamp(std::floor(offset_m / spec.min_spacing_m), -1.0e6, 1.0e6));
  };
  const auto key = [](std::int64_t i, std::int64_t j) {
    return static_cast<std::uint64_t>(i + 2'000'000) * 4'000'037 + static_cast<std::uint64_t>(j + 2'000'000);
  };
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  for (int a = 0; a < attempts && static_cast<int>(forest.trunks.size()) < forest.requested; ++a) {
    const Vec2 c{spec.min_W.x() + rng.uniform() * size.x(), spec.min_W.y() + rng.uniform() * size.y()};
    const double r = spec.radius_min_m + rng.uniform() * (spec.radius_max_m - spec.radius_min_m);
    bool ok = true;
    for (const KeepOut& k : spec.keep_out)
      if ((c - k.center_W).norm() < k.radius_m + r) { ok = false; break; }
    const std::int64_t ci = cell(c.x() - spec.min_W.x()), cj = cell(c.y() - spec.min_W.y());
    for (std::int64_t i = ci - 1; ok && i <= ci + 1; ++i)
      for (std::int64_t j = cj - 1; ok && j <= cj + 1; ++j) {
        const auto it = cells.find(key(i, j));
        if (it == cells.end()) continue;
        for (const int n : it->second)
          if ((c - forest.trunks[static_cast<std::size_t>(n)].center_W).squaredNorm() < spacing2) { ok = false; break; }
      }
    if (ok) {
      cells[key(ci, cj)].push_back(static_cast<int>(forest.trunks.size()));
      forest.trunks.push_back({c, r, spec.height_m});
    }
  }
  return forest;
}

}  // namespace uvswarm::world
