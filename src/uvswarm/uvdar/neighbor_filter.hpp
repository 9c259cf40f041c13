// Tracking: one Kalman filter per neighbor ID, fed with UVDAR's relative fixes.
//
// The state of each track is the neighbor's position and velocity in the observer's odometry frame W
// (the frame of its own state estimate): a fix p_B taken when the observer was at (p_W, yaw) becomes
// p_W + Rz(yaw) p_B, with the covariance rotated likewise. Working in W compensates the observer's
// own motion (its estimate of it), so the filter's constant-velocity model describes the neighbor
// alone, and the velocity it estimates is the neighbor's velocity: what eq. (2) needs.
//
// Model: white-noise acceleration (accel_sigma_mps2). A track is confirmed after `confirm_hits`
// fixes, dropped `timeout_s` after its last fix; a fix whose Mahalanobis distance exceeds `gate_chi2`
// is rejected, and `reset_after_rejections` consecutive rejections of fixes with a range (bearing-only
// ones are only dropped) restart the track at the fix (the ID was right, the old track was not),
// keeping its hits: a confirmed neighbor stays one.
#pragma once

#include <vector>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::uvdar {

using geometry::Mat3;
using geometry::Vec3;

struct FilterParams {
  double accel_sigma_mps2 = 1.0;      ///< Std of the neighbor's acceleration (process noise), m/s^2.
  double initial_speed_sigma_mps = 2.0;  ///< Std of the velocity of a new track, m/s.
  int confirm_hits = 3;               ///< Fixes before a track is reported.
  double timeout_s = 3.0;             ///< Dropped this long after the last fix, s.
  double gate_chi2 = 30.0;            ///< Mahalanobis gate (3 dof) for a fix.
  int reset_after_rejections = 3;     ///< Consecutive rejected fixes that restart the track.
  double max_speed_mps = 10.0;        ///< Velocity estimates are clamped to this, m/s.
  bool decisive_reset = false;        ///< A rejected decisive fix (>= 3 markers) restarts the track at once, still confirmed.
};

struct NeighborTrack {
  int id = -1;
  Vec3 p_W = Vec3::Zero();          ///< Position estimate at t_s, m.
  Vec3 v_W = Vec3::Zero();          ///< Velocity estimate, m/s.
  Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Identity();  ///< Covariance of (p, v).
  double t_s = 0.0;                 ///< Time of the last fix, s.
  int hits = 0;                     ///< Fixes folded in.
  int rejections = 0;               ///< Consecutive rejected fixes.
};

class NeighborFilter {
 public:
  explicit NeighborFilter(FilterParams params = {});

  /// Folds in one fix of neighbor `id` taken at t_s: position z_W with covariance R_W (in W).
  /// Fixes of one ID must come in non-decreasing time. A `decisive` fix (one the ranging pins down
  /// without ambiguity: >= 3 markers) that the gate rejects restarts the track at once, still
  /// confirmed, when params.decisive_reset: the track was wrong, not the neighbor.
  /// A fix with a nonzero `bearing_W` (the ray's direction in W) is bearing-only (one marker: its
  /// range is the ranging's prior): it starts a track like any fix, but updates one only across the ray,
  /// and one the gate rejects is dropped: it neither restarts the track nor counts toward a restart.
  void update(int id, const Vec3& z_W, const Mat3& R_W, double t_s, bool decisive = false,
              const Vec3& bearing_W = Vec3::Zero());

  /// Drops tracks whose last fix is older than now - timeout.
  void prune(double now_s);
  /// The frame W moved by shift_W: every track moves with it.
  void shift(const Vec3& shift_W) {
    for (NeighborTrack& t : tracks_) t.p_W += shift_W;
  }

  /// All tracks (confirmed or not); use is_confirmed() to filter.
  const std::vector<NeighborTrack>& tracks() const { return tracks_; }
  bool is_confirmed(const NeighborTrack& t) const { return t.hits >= params_.confirm_hits; }
  const FilterParams& params() const { return params_; }

  void reserve(std::size_t n) { tracks_.reserve(n); }

 private:
  FilterParams params_;
  std::vector<NeighborTrack> tracks_;
};

}  // namespace uvswarm::uvdar
