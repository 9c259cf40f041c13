#include "uvswarm/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "uvswarm/world/dart_grid.hpp"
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
  // A dart is checked only against the trunks in the cells next to its own (world/dart_grid.hpp).
  DartGrid<2> grid(spec.min_spacing_m);
  for (int a = 0; a < attempts && static_cast<int>(forest.trunks.size()) < forest.requested; ++a) {
    const Vec2 c{spec.min_W.x() + rng.uniform() * size.x(), spec.min_W.y() + rng.uniform() * size.y()};
    const double r = spec.radius_min_m + rng.uniform() * (spec.radius_max_m - spec.radius_min_m);
    bool ok = true;
    for (const KeepOut& k : spec.keep_out) {
      const double dx = c.x() - k.center_W.x(), dy = c.y() - k.center_W.y();
      if (std::sqrt(dx * dx + dy * dy) < k.radius_m + r) { ok = false; break; }
    }
    const DartGrid<2>::Cell cell = grid.cell(c - spec.min_W);
    ok = ok && !grid.any_near(cell, [&](int n) {
      // Written out (the same sums as Eigen's norms), here and above: this runs for every dart, and
      // Eigen's expression templates cost many calls each in an instrumented build (fuzzing).
      const Vec2& t = forest.trunks[static_cast<std::size_t>(n)].center_W;
      const double dx = c.x() - t.x(), dy = c.y() - t.y();
      return dx * dx + dy * dy < spacing2;
    });
    if (ok) {
      grid.insert(cell, static_cast<int>(forest.trunks.size()));
      forest.trunks.push_back({c, r, spec.height_m});
    }
  }
  return forest;
}

}  // namespace uvswarm::world
