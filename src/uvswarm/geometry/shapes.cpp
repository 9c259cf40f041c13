#include "uvswarm/geometry/shapes.hpp"

#include <algorithm>

namespace uvswarm::geometry {

Vec2 closest_point_on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

double surface_distance(const Cylinder& c, const Vec2& p_W) {
  return (p_W - c.center_W).norm() - c.radius_m;
}

double surface_distance(const Wall& w, const Vec2& p_W) {
  return (p_W - closest_point_on_segment(w.a_W, w.b_W, p_W)).norm() - 0.5 * w.thickness_m;
}

namespace {
// Combines a horizontal signed distance with the vertical extent [0, height].
double combine(double horizontal_m, double z_m, double height_m) {
  const double above_m = z_m - height_m;
  if (above_m <= 0.0) return horizontal_m;
  if (horizontal_m <= 0.0) return above_m;
  return std::hypot(horizontal_m, above_m);
}
}  // namespace

double solid_distance(const Cylinder& c, const Vec3& p_W) {
  return combine(surface_distance(c, p_W.head<2>()), p_W.z(), c.height_m);
}

double solid_distance(const Wall& w, const Vec3& p_W) {
  return combine(surface_distance(w, p_W.head<2>()), p_W.z(), w.height_m);
}

}  // namespace uvswarm::geometry
