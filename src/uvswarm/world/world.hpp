// The static world: the ground plane z = 0, vertical cylinders and walls.
#pragma once

#include <cstdint>
#include <vector>

#include "uvswarm/geometry/shapes.hpp"

namespace uvswarm::world {

using geometry::Cylinder;
using geometry::Vec2;
using geometry::Vec3;
using geometry::Wall;

/// Obstacles of one scenario, fixed for the whole run.
struct World {
  std::vector<Cylinder> cylinders;  ///< Vertical cylinders (trunks), world frame.
  std::vector<Wall> walls;          ///< Walls, world frame.
};

/// Distance from `p_W` to the nearest obstacle solid, m (+inf without obstacles). Brute force:
/// the simulator uses `ObstacleIndex` instead.
double nearest_obstacle_distance(const World& w, const Vec3& p_W);

/// A circular keep-out area of the forest generator (start region, goals).
struct KeepOut {
  Vec2 center_W;   ///< m.
  double radius_m; ///< m (>= 0).
};

/// Parameters of the random forest: trunks placed uniformly in an axis-aligned rectangle by
/// dart throwing with a minimum centre-to-centre spacing, until the density is reached.
struct ForestSpec {
  Vec2 min_W{0, 0};                ///< Lower corner of the forest's rectangle, m.
  Vec2 max_W{10, 10};              ///< Upper corner, m (> min_W in both axes).
  double density_per_m2 = 0.05;    ///< Trunks per square metre of the rectangle (> 0).
  double min_spacing_m = 3.0;      ///< Minimum distance between trunk centres, m (> 2 radius_max_m).
  double radius_min_m = 0.15;      ///< Smallest trunk radius, m (> 0).
  double radius_max_m = 0.3;       ///< Largest trunk radius, m (>= radius_min_m).
  double height_m = 20.0;          ///< Trunk height, m (> 0).
  std::vector<KeepOut> keep_out;   ///< Areas kept free of trunks (a trunk's surface stays outside).
};

/// Result of forest generation.
struct Forest {
  std::vector<Cylinder> trunks;  ///< The trunks placed.
  int requested = 0;             ///< round(density * area): how many were asked for.
};

/// Places the forest deterministically from `seed`. Fewer trunks than requested are placed when
/// the spacing leaves no room (see Forest::requested); the caller decides if that is an error.
Forest generate_forest(const ForestSpec& spec, std::uint64_t seed);

}  // namespace uvswarm::world
