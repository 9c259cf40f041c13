// Sensor synthesis: the only place where the truth becomes what an agent senses.
#pragma once

#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/sim/grid.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::sim {

/// Static 2D grid over the obstacles: for any xy, the obstacles that may lie within
/// `max_range_m` of a point in that cell.
class ObstacleIndex {
 public:
  ObstacleIndex(const world::World& w, double max_range_m);

  /// Indices into cylinders (>= 0) and walls (encoded as -1 - wall index) near `p_W`.
  const std::vector<int>& candidates(const Vec3& p_W) const;

  /// Distance from p_W to the nearest obstacle solid within max_range (else +inf), m.
  double nearest_distance(const Vec3& p_W) const;

  const world::World& world() const { return *world_; }

 private:
  const world::World* world_;
  Eigen::Vector2d origin_{0, 0};
  double cell_m_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
  std::vector<int> empty_;
};

/// Neighbor detections of `observer` from the truth positions (ideal or noisy), appended to
/// `out`. `grid` is built on `p_W` with a cell >= the detection range.
void synthesize_neighbors(const NeighborPerception& cfg, int observer, double t_s,
                          const std::vector<Vec3>& p_W, const std::vector<double>& yaw_rad,
                          const UniformGrid& grid, world::Rng& rng, std::vector<agent::NeighborDetection>& out);

/// Obstacles within range of a UAV at p_W with heading yaw (the `known` level): circles for
/// cylinders and lines for walls, as cross-sections at the UAV's altitude. An obstacle whose top
/// is lower than `clearance_m` below the UAV is not reported (it is flown over).
void synthesize_obstacles(const ObstaclePerception& cfg, const ObstacleIndex& index, const Vec3& p_W,
                          double yaw_rad, double clearance_m, agent::SensorFrame& frame);

}  // namespace uvswarm::sim
