// The onboard self-check (between stages 3 and 4 of Onboard::step): what this UAV's own sensors say
// about themselves. A sensor the loop cannot fly on, found failed, starts the failsafe: the UAV lands
// where it is (Onboard; the reasons and measurements: docs/faults.md). Latched: a landing is final.
//
// Checks, each from a principle a reader can verify:
//  - the laser is lost after `laser_bad_scans` scans in a row that are no scan (no beam a range or a
//    REP 117 special: NaN throughout) or empty where the world cannot be: no return at all while
//    obstacles that cannot leave the scan plane were extracted, the nearest r m away at t_r, with
//    r + 2 v_max (t - t_r) < range_max (they cannot have left the laser's range, and span several
//    beams even there: 1600 per turn, 5.5 cm apart at 14 m). Which cannot leave the plane: a wall's
//    face (a segment wider than any neighbor, `wall_min_extent_m`: the extraction's own bound on a
//    neighbor's group), or `kForestCircles` separate circles. One or two circles, or a short segment,
//    may be neighbors the tracks missed, which leave the plane when the heights change (measured:
//    faultless runs lost single circles so, and a body-fixed laser a neighbor's 11 returns fitted as a
//    segment; docs/faults.md). An empty scan in open space is no fault: a laser that goes dark there is
//    found only once it should have shown an obstacle.
//  - the UV cameras are doubted when `kCrowd` or more confirmed neighbors, each with a fix arrived
//    within the last `kFreshFix_s` (three fix periods), all go without one at once and stay so for
//    `kCamerasLostAfter_s`: neighbors leave the view one by one (out of the field of view, behind a
//    trunk), not together within one fix period; blind cameras lose them all at the same instant.
//    A fix counts when it arrives, however old its stamp: late cameras (latency) still see. Doubted,
//    the UAV stops (Onboard); lost once no fix of any neighbor arrives and no camera shows a single
//    marker for `kCamerasConfirm_s` more, the time to decode a neighbor back in view (the decoder's
//    24-frame window, 0.4 s at 60 fps, plus a fix period) twice over. A fix ends the doubt; markers
//    without a fix keep it (dark cameras show none; a tilting body-fixed rig can show markers the
//    decoder cannot read for a while: docs/faults.md).
//  - the position is lost once dead reckoning since the last GNSS fix can be off by more than
//    `position_lost_m`: the drift bound sigma_v t + sigma_b t^2 / 2, with the estimator's own
//    velocity and accelerometer-bias standard deviations at that fix (laterally, the worse axis).
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/flight/estimator.hpp"
#include "uvswarm/lidar/extraction.hpp"
#include "uvswarm/uvdar/neighbor_filter.hpp"

namespace uvswarm::agent {

enum class Failsafe { kNone, kLaserLost, kPositionLost, kCamerasLost };
std::string to_string(Failsafe f);  ///< "none", "laser lost", "position lost", "cameras lost" (the summary's words).

struct HealthParams {
  int laser_bad_scans = 3;          ///< Scans in a row that lose the laser (>= 1).
  double max_speed_mps = 2.0;       ///< v_max of every UAV (the model's), m/s (> 0).
  /// The drift bound that loses the position, m (> 0): the goal margin, the navigation error the
  /// mission allows for (MissionParams::goal_margin_m at the full flight level).
  double position_lost_m = 1.0;
  /// A segment at least this wide is a wall's face, not a neighbor, m (the extraction's
  /// neighbor_max_extent_m).
  double wall_min_extent_m = 1.0;
};

struct HealthInput {
  const SensorFrame& frame;                            ///< This tick's samples (laser, GNSS).
  /// With a fresh scan, what ObstaclePerception extracted from it (in H).
  std::span<const ObstacleCircle> circles = {};
  std::span<const lidar::ExtractedSegment> segments = {};
  /// UVDAR: its neighbor tracks, confirmed or not, and the fixes that confirm one (0: no UVDAR).
  std::span<const uvdar::NeighborTrack> tracks = {};
  int confirm_hits = 0;
  int markers = 0;  ///< UVDAR: the points detected in the cameras' latest frames.
  const flight::EstimatorState* estimator = nullptr;   ///< Full flight: the estimator (its covariance).
};

class HealthMonitor {
 public:
  static constexpr int kForestCircles = 3;
  static constexpr int kCrowd = 2;
  static constexpr double kFreshFix_s = 0.3;
  static constexpr double kCamerasLostAfter_s = 0.5;
  static constexpr double kCamerasConfirm_s = 1.0;
  static constexpr int kMaxIds = 64;  ///< Blink IDs followed (the codebooks hold at most 14).
  explicit HealthMonitor(const HealthParams& params);
  void update(const HealthInput& in);
  /// The first failure found (kNone: none yet) and when, s.
  Failsafe failsafe() const { return failsafe_; }
  double failsafe_t_s() const { return failsafe_t_s_; }
  /// The cameras are doubted (not yet lost): the UAV should stop where it is.
  bool cameras_doubted() const { return cameras_doubted_; }
  /// How often the cameras were doubted.
  int cameras_doubts() const { return cameras_doubts_; }

 private:
  void fail(Failsafe f, double t_s);
  HealthParams params_;
  Failsafe failsafe_ = Failsafe::kNone;
  double failsafe_t_s_ = -1.0;
  int bad_scans_ = 0;
  std::optional<double> obstacle_t_s_;  // The last scan with an obstacle, s,
  double obstacle_m_ = 0.0;             // and its nearest, m.
  struct Seen { double fix_t_s = -1e300, arrived_t_s = -1e300; };  // A track's last fix: stamp, arrival.
  std::array<Seen, kMaxIds> seen_{};
  int neighbors_fixed_ = 0;            // Last tick's confirmed neighbors with a fresh fix,
  std::optional<double> crowd_lost_t_s_;  // and when a crowd of them went without at once, s.
  bool cameras_doubted_ = false;
  double marker_t_s_ = -1e300;           // The last tick a camera showed a marker, s.
  int cameras_doubts_ = 0;
  std::optional<double> gnss_t_s_;     // The last GNSS fix, s,
  double sigma_v_mps_ = 0.0;           // and the estimate's velocity std then (worse lateral axis),
  double sigma_b_mps2_ = 0.0;          // and accelerometer-bias std.
};

}  // namespace uvswarm::agent
