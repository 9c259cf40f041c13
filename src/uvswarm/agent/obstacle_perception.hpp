// Stage 3 of Onboard::step (figure 5): obstacle perception. The obstacles around the UAV as circles
// (trunks) and lines (walls' faces) in H, and at each model step their virtual swarm particles
// (eqs. (10)-(13)), the obstacles inflated first.
//
// The source is one of:
//  - the known level: SensorFrame::circles/lines, replaced whenever a new output arrives;
//  - the 2D laser (params.lidar set): every fresh scan goes through a lidar::Extractor, with the
//    neighbors' estimated positions (their returns are not obstacles) and the own height (the
//    ground); its circles and segments replace the obstacles. A garbage scan keeps the last usable
//    scan's obstacles for lidar_hold_s, then drops them: a single bad revolution must not make the
//    obstacles vanish, and stale ones must not stay forever. docs/lidar.md.
// Inflation: by margin_m (the UAV's own radius: the model's UAVs are points), and with a braking
// margin by braking_margin_factor times the horizontal stopping distance v^2 / (2 a) at the own speed.
// An obstacle nearer than its inflated size keeps its particle a little in front of us, so it still
// pushes us out along the right direction.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/lidar/extraction.hpp"
#include "uvswarm/swarm/model.hpp"

namespace uvswarm::agent {

struct ObstaclePerceptionParams {
  double margin_m = 0.0;  ///< Obstacles are inflated by this much (the UAV's own radius), m (>= 0).
  /// Also inflated by this times the horizontal braking distance v^2 / (2 braking_decel_mps2) at the own
  /// speed (>= 0; 0: off; the full flight level: the MPC's horizontal a_max, docs/flight.md "Integration").
  double braking_margin_factor = 0.0;
  double braking_decel_mps2 = 0.0;  ///< m/s^2 (> 0 when braking_margin_factor > 0).
  /// 2D laser onboard (the lidar level): the scans go through this extraction and its circles and
  /// segments are the obstacles (SensorFrame::circles/lines unused). Null: the known level. Shared
  /// and immutable, like NeighborPerceptionParams::uvdar.
  std::shared_ptr<const lidar::ExtractorParams> lidar;
  /// A garbage scan (lidar::ScanStats::garbage) keeps the previous scan's obstacles for at most this
  /// long, then they are dropped, s (>= 0).
  double lidar_hold_s = 0.5;
  /// The laser is fixed to the body (true: its scan plane tilts with it, undone with the own AHRS
  /// tilt, OwnState::R_HB) or on a level, stabilized mount (false).
  bool lidar_body_fixed = false;
};

/// What the onboard extraction saw over the run (the lidar level).
struct LidarCounts {
  long scans = 0;            ///< Scans extracted.
  long garbage_scans = 0;    ///< Of which unusable (warnings: all NaN, all out of range, a bad header...).
  long invalid_returns = 0;  ///< NaN, too-close and out-of-range beams, summed over the scans.
  long neighbor_groups = 0;  ///< Point groups dropped as tracked neighbors.
  long circles = 0;          ///< Circles output, summed over the scans.
  long lines = 0;            ///< Lines output, summed over the scans.
};

/// Input of every tick.
struct ObstacleInput {
  const SensorFrame& frame;            ///< Its circles and lines (known) or its scan (lidar).
  const OwnState& own;                 ///< The own state now (height and tilt for the scan).
  std::span<const Vec3> neighbors_H;   ///< Lidar, a fresh scan: the neighbors at the scan's time, in H.
};

/// Input of a model step.
struct ParticleInput {
  const OwnState& own;   ///< The own state now (its speed sets the braking margin).
  const Vec3& v_own_H;   ///< The own velocity in H (the particles' velocities are relative to it), m/s.
};

class ObstaclePerception {
 public:
  explicit ObstaclePerception(const ObstaclePerceptionParams& params);

  /// True when update() will extract this frame's scan (then it wants ObstacleInput::neighbors_H).
  bool extracts(const SensorFrame& frame) const { return extractor_ && frame.scan.fresh; }
  /// Takes this tick's obstacle output, if any.
  void update(const ObstacleInput& in);
  /// Output of a model step: the obstacles' virtual particles, in H (kept as last_particles()).
  const std::vector<swarm::VirtualParticle>& particles(const ParticleInput& in);

  /// The obstacles perceived last (as perceived: not inflated), in H.
  const std::vector<ObstacleCircle>& circles() const { return circles_; }
  const std::vector<ObstacleLine>& lines() const { return lines_; }
  const std::vector<swarm::VirtualParticle>& last_particles() const { return particles_; }
  /// The laser extraction (null without lidar) and its counts.
  const lidar::Extractor* lidar_extractor() const { return extractor_.get(); }
  const LidarCounts& lidar_counts() const { return counts_; }

 private:
  void extract(const ObstacleInput& in);

  ObstaclePerceptionParams params_;
  std::unique_ptr<lidar::Extractor> extractor_;
  std::vector<ObstacleCircle> circles_;
  std::vector<ObstacleLine> lines_;
  std::vector<swarm::VirtualParticle> particles_;
  LidarCounts counts_;
  double lidar_good_t_s_ = -1e300;  // Time of the last usable scan.
};

}  // namespace uvswarm::agent
