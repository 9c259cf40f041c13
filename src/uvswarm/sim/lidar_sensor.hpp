// The lidar obstacle level's sensor synthesis: each UAV's 2D laser scan cast from the truth
// (trunks, walls, the ground, the other UAVs' bodies) with lidar::Scanner, then measured with
// noise and dropouts from the UAV's own random stream (seed, agent, kStreamObstacleNoise). The
// scenario's laser fault (sim/faults.hpp) replaces the finished scans of its window.
#pragma once

#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/lidar/scanner.hpp"
#include "uvswarm/sim/grid.hpp"
#include "uvswarm/sim/perception.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::sim {

class LidarSensorSim {
 public:
  /// `obstacles` must outlive this object, built with a range >= the laser's maximum range.
  LidarSensorSim(const Scenario& sc, const ObstacleIndex& obstacles);

  /// Sizes each frame's scan (allocates: once, at construction of the simulator).
  void init_frame(agent::SensorFrame& frame) const { scanner_.init_scan(frame.scan); }

  /// Casts agent `i`'s scan at time t_s into frame.scan (fresh = true) from its true pose: position,
  /// heading and tilt R_HB (the scan plane is B's xy plane). The scan's roll/pitch fields stay 0:
  /// the driver reports ranges only; the onboard software takes the tilt from its own AHRS.
  /// `grid` holds every UAV at `p_W`, cell >= query_radius_m(). Thread-safe for distinct agents; no
  /// allocation.
  void sense(int i, double t_s, const std::vector<Vec3>& p_W, const std::vector<double>& yaw_rad, const Mat3& R_HB,
             const UniformGrid& grid, agent::SensorFrame& frame);

  /// Radius within which other UAVs may be hit, m.
  double query_radius_m() const;
  const lidar::Scanner& scanner() const { return scanner_; }
  /// Scans synthesized, and of those replaced by garbage (fault injection), over all agents.
  long scans() const;
  long garbage_scans() const;
  /// Scans replaced by the laser fault (faults.laser), over all agents.
  long fault_scans() const;

 private:
  const Scenario& sc_;
  const ObstacleIndex& obstacles_;
  lidar::Scanner scanner_;
  std::vector<world::Rng> rng_;     // Per agent.
  std::vector<long> scans_, garbage_, fault_;  // Per agent.
};

}  // namespace uvswarm::sim
