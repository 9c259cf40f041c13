#include "uvswarm/sim/perception.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace uvswarm::sim {

using geometry::unrotate_yaw;

ObstacleIndex::ObstacleIndex(const world::World& w, double max_range_m) : world_(&w) {
  // Footprint boxes of every obstacle, inflated by the range.
  std::vector<Eigen::AlignedBox2d> boxes;
  for (const auto& c : w.cylinders)
    boxes.emplace_back(c.center_W.array() - (c.radius_m + max_range_m), c.center_W.array() + (c.radius_m + max_range_m));
  for (const auto& wall : w.walls) {
    const double r = 0.5 * wall.thickness_m + max_range_m;
    boxes.emplace_back(wall.a_W.cwiseMin(wall.b_W).array() - r, wall.a_W.cwiseMax(wall.b_W).array() + r);
  }
  if (boxes.empty()) return;
  Eigen::AlignedBox2d all;
  for (const auto& b : boxes) all.extend(b);
  cell_m_ = std::max(2.0, max_range_m / 2.0);
  origin_ = all.min();
  nx_ = static_cast<int>(std::ceil(all.sizes().x() / cell_m_)) + 1;
  ny_ = static_cast<int>(std::ceil(all.sizes().y() / cell_m_)) + 1;
  cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const int id = k < w.cylinders.size() ? static_cast<int>(k) : -1 - static_cast<int>(k - w.cylinders.size());
    const int x0 = static_cast<int>((boxes[k].min().x() - origin_.x()) / cell_m_);
    const int x1 = static_cast<int>((boxes[k].max().x() - origin_.x()) / cell_m_);
    const int y0 = static_cast<int>((boxes[k].min().y() - origin_.y()) / cell_m_);
    const int y1 = static_cast<int>((boxes[k].max().y() - origin_.y()) / cell_m_);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells_[static_cast<std::size_t>(y) * nx_ + x].push_back(id);
  }
}

const std::vector<int>& ObstacleIndex::candidates(const Vec3& p) const {
  if (cells_.empty()) return empty_;
  const double fx = std::floor((p.x() - origin_.x()) / cell_m_), fy = std::floor((p.y() - origin_.y()) / cell_m_);
  if (!(fx >= 0 && fy >= 0 && fx < nx_ && fy < ny_)) return empty_;
  return cells_[static_cast<std::size_t>(fy) * nx_ + static_cast<std::size_t>(fx)];
}

double ObstacleIndex::nearest_distance(const Vec3& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (int id : candidates(p))
    best = std::min(best, id >= 0 ? geometry::solid_distance(world_->cylinders[id], p)
                                  : geometry::solid_distance(world_->walls[-1 - id], p));
  return best;
}

void synthesize_neighbors(const NeighborPerception& cfg, int i, double t_s, const std::vector<Vec3>& p,
                          const std::vector<double>& yaw, const UniformGrid& grid, world::Rng& rng,
                          std::vector<agent::NeighborDetection>& out) {
  const bool noisy = cfg.model == NeighborModel::kNoisy;
  grid.for_each_within(p[i], cfg.range_m, [&](int j) {
    if (j == i) return;
    const Vec3 p_H = unrotate_yaw(yaw[i], p[j] - p[i]);
    geometry::Spherical s = geometry::to_spherical(p_H);
    if (std::abs(s.azimuth_rad) > 0.5 * cfg.fov_azimuth_rad + 1e-12) return;
    if (std::abs(s.elevation_rad) > 0.5 * cfg.fov_elevation_rad + 1e-12) return;
    if (!noisy) {
      out.push_back({j, p_H, t_s});
      return;
    }
    // Draw every number for every candidate so one detection's fate does not shift another's.
    const double drop = rng.uniform();
    const double nr = rng.normal(), na = rng.normal(), ne = rng.normal();
    if (drop < cfg.dropout) return;
    s.range_m = std::max(0.01, s.range_m + cfg.sigma_r_m * nr);
    s.azimuth_rad += cfg.sigma_azimuth_rad * na;
    s.elevation_rad = std::clamp(s.elevation_rad + cfg.sigma_elevation_rad * ne, -M_PI_2, M_PI_2);
    out.push_back({j, geometry::from_spherical(s), t_s});
  });
}

void synthesize_obstacles(const ObstaclePerception& cfg, const ObstacleIndex& index, const Vec3& p, double yaw,
                          double clearance_m, agent::SensorFrame& frame) {
  const world::World& w = index.world();
  for (int id : index.candidates(p)) {
    if (id >= 0) {
      const auto& c = w.cylinders[id];
      if (p.z() > c.height_m + clearance_m || geometry::surface_distance(c, p.head<2>()) > cfg.range_m) continue;
      const Vec3 rel(c.center_W.x() - p.x(), c.center_W.y() - p.y(), 0.0);
      frame.circles.push_back({unrotate_yaw(yaw, rel), c.radius_m});
    } else {
      const auto& wall = w.walls[-1 - id];
      if (p.z() > wall.height_m + clearance_m) continue;
      const Eigen::Vector2d q = geometry::closest_point_on_segment(wall.a_W, wall.b_W, p.head<2>());
      const Eigen::Vector2d away = p.head<2>() - q;
      const double dist = away.norm();
      if (dist <= 0.5 * wall.thickness_m || dist - 0.5 * wall.thickness_m > cfg.range_m) continue;
      const Eigen::Vector2d u = away / dist;
      const Eigen::Vector2d surface = q + 0.5 * wall.thickness_m * u;
      frame.lines.push_back({unrotate_yaw(yaw, Vec3(u.x(), u.y(), 0.0)),
                             unrotate_yaw(yaw, Vec3(surface.x() - p.x(), surface.y() - p.y(), 0.0))});
    }
  }
}

}  // namespace uvswarm::sim
