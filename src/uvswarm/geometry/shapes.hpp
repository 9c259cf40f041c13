// Obstacle shapes of the world: vertical cylinders (tree trunks, poles) and walls
// (vertical slabs over a 2D segment). Both stand on the ground (z = 0).
#pragma once

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::geometry {

/// A vertical cylinder standing on the ground.
struct Cylinder {
  Vec2 center_W;     ///< Axis position in the world's xy plane, m.
  double radius_m;   ///< Radius, m (> 0).
  double height_m;   ///< Height above the ground, m (> 0).
};

/// A wall: the 2D segment a-b swept up from the ground, `thickness_m` thick
/// (centred on the segment). Its footprint is a stadium (a capsule in 2D).
struct Wall {
  Vec2 a_W;            ///< First end point of the centre line, m.
  Vec2 b_W;            ///< Second end point of the centre line, m.
  double thickness_m;  ///< Full thickness, m (> 0).
  double height_m;     ///< Height above the ground, m (> 0).
};

/// Closest point to `p` on the segment a-b (all in one 2D frame).
Vec2 closest_point_on_segment(const Vec2& a, const Vec2& b, const Vec2& p);

/// Signed distance in the horizontal plane from `p_W` to the cylinder's surface, m
/// (negative inside). Ignores height: see `horizontal_cross_section`.
double surface_distance(const Cylinder& c, const Vec2& p_W);

/// Signed distance in the horizontal plane from `p_W` to the wall's surface, m.
double surface_distance(const Wall& w, const Vec2& p_W);

/// Distance from a 3D point to the obstacle's solid, m: the horizontal surface distance
/// when z is within [0, height], otherwise the distance to the top face's footprint.
double solid_distance(const Cylinder& c, const Vec3& p_W);
double solid_distance(const Wall& w, const Vec3& p_W);

}  // namespace uvswarm::geometry
