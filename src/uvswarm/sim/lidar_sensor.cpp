#include "uvswarm/sim/lidar_sensor.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace uvswarm::sim {

namespace {
lidar::ScannerParams scanner_params(const Scenario& sc) {
  lidar::ScannerParams p = sc.obstacles.lidar.scanner;
  p.range_max_m = sc.obstacles.range_m;
  return p;
}
}  // namespace

LidarSensorSim::LidarSensorSim(const Scenario& sc, const ObstacleIndex& obstacles)
    : sc_(sc), obstacles_(obstacles), scanner_(scanner_params(sc)) {
  const int n = sc.swarm.count;
  for (int i = 0; i < n; ++i) rng_.emplace_back(sc.seed, static_cast<std::uint64_t>(i), world::kStreamObstacleNoise);
  scans_.assign(static_cast<std::size_t>(n), 0);
  garbage_.assign(static_cast<std::size_t>(n), 0);
  fault_.assign(static_cast<std::size_t>(n), 0);
}

double LidarSensorSim::query_radius_m() const {
  const auto& l = sc_.obstacles.lidar;
  return scanner_.params().range_max_m + l.body_radius_m + l.body_height_m + 0.1;
}

void LidarSensorSim::sense(int i, double t_s, const std::vector<Vec3>& p_W, const std::vector<double>& yaw_rad,
                           const Mat3& R_HB, const UniformGrid& grid, agent::SensorFrame& frame) {
  lidar::LaserScan& scan = frame.scan;
  scan.fresh = true;
  scan.t_s = t_s;
  scan.roll_rad = 0.0;
  scan.pitch_rad = 0.0;
  const lidar::Tilt tilt = lidar::tilt_of(R_HB);
  const lidar::ScanPose pose{p_W[i], yaw_rad[i], tilt.roll_rad, tilt.pitch_rad};
  auto cast = scanner_.begin(pose, scan.ranges_m);
  const world::World& w = obstacles_.world();
  for (int id : obstacles_.candidates(p_W[i])) {
    if (id >= 0) cast.add(w.cylinders[id]);
    else cast.add(w.walls[-1 - id]);
  }
  cast.add_ground();
  const auto& l = sc_.obstacles.lidar;
  grid.for_each_within(p_W[i], query_radius_m(), [&](int j) {
    if (j != i) cast.add_body(p_W[j], l.body_radius_m, l.body_height_m);
  });
  world::Rng& rng = rng_[static_cast<std::size_t>(i)];
  lidar::measure(scanner_.params(), rng, scan.ranges_m);
  // Fault injection: one uniform per scan, drawn whether or not the scan is replaced.
  ++scans_[static_cast<std::size_t>(i)];
  if (rng.uniform() < l.garbage) {
    std::fill(scan.ranges_m.begin(), scan.ranges_m.end(), std::numeric_limits<float>::quiet_NaN());
    ++garbage_[static_cast<std::size_t>(i)];
  }
  // The laser fault: the scan is cast and measured as ever (the stream goes on), then replaced.
  if (sc_.faults.laser && sc_.faults.laser->window.contains(t_s)) {
    const float r = sc_.faults.laser->mode == LaserFaultMode::kNone ? std::numeric_limits<float>::infinity()
                                                                    : std::numeric_limits<float>::quiet_NaN();
    std::fill(scan.ranges_m.begin(), scan.ranges_m.end(), r);
    ++fault_[static_cast<std::size_t>(i)];
  }
}

long LidarSensorSim::scans() const { return std::accumulate(scans_.begin(), scans_.end(), 0L); }
long LidarSensorSim::garbage_scans() const { return std::accumulate(garbage_.begin(), garbage_.end(), 0L); }
long LidarSensorSim::fault_scans() const { return std::accumulate(fault_.begin(), fault_.end(), 0L); }

}  // namespace uvswarm::sim
