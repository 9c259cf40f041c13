// Per-neighbor tracks built from direct-localization detections: relative position and the
// neighbor's velocity, as eq. (2) of the paper needs them.
//
// Tracks live in the observer's odometry frame W (own position and heading from its own
// self-localization), which compensates the observer's own motion. Each track is an alpha-beta
// filter; alpha = beta = 1 reproduces eq. (2)'s finite difference (with the "neighbor velocity"
// reading) exactly. Lower gains smooth the noise of direct localization.
#pragma once

#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"

namespace uvswarm::agent {

struct TrackerParams {
  double alpha = 0.5;       ///< Position gain of the alpha-beta filter, (0, 1].
  double beta = 0.1;        ///< Velocity gain, (0, 2].
  double timeout_s = 1.0;   ///< A track not updated for this long is dropped, s (> 0).
  double max_speed_mps = 10.0;  ///< Velocity estimates are clamped to this speed, m/s (> 0).
};

struct Track {
  int id = -1;
  Vec3 p_W = Vec3::Zero();   ///< Neighbor's estimated position in the odometry frame, m.
  Vec3 v_W = Vec3::Zero();   ///< Neighbor's estimated velocity in W, m/s.
  double t_s = 0.0;          ///< Time of the last update, s.
  int hits = 0;              ///< Number of updates so far.
};

class NeighborTracker {
 public:
  explicit NeighborTracker(const TrackerParams& params) : params_(params) {}

  /// Folds one detection in. `own_at_measurement` is the observer's own state at det.t_s.
  void update(const NeighborDetection& det, const OwnState& own_at_measurement);

  /// Drops tracks not updated since now_s - timeout.
  void prune(double now_s);
  /// The frame W moved by shift_W: every track moves with it.
  void shift(const Vec3& shift_W) {
    for (Track& t : tracks_) t.p_W += shift_W;
  }

  /// Current tracks; positions are as of each track's t_s (predict with v_W to a later time).
  const std::vector<Track>& tracks() const { return tracks_; }

  void reserve(std::size_t n) { tracks_.reserve(n); }

 private:
  TrackerParams params_;
  std::vector<Track> tracks_;
};

}  // namespace uvswarm::agent
