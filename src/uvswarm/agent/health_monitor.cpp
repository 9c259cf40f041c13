#include "uvswarm/agent/health_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::agent {

std::string to_string(Failsafe f) {
  switch (f) {
    case Failsafe::kNone: return "none";
    case Failsafe::kLaserLost: return "laser lost";
    case Failsafe::kPositionLost: return "position lost";
    case Failsafe::kCamerasLost: return "cameras lost";
  }
  return "?";
}

HealthMonitor::HealthMonitor(const HealthParams& params) : params_(params) {
  UVSWARM_CHECK(params_.laser_bad_scans >= 1 && params_.max_speed_mps > 0.0 && params_.position_lost_m > 0.0 &&
                    params_.wall_min_extent_m >= 0.0,
                "health: laser_bad_scans >= 1, max_speed_mps > 0, position_lost_m > 0, wall_min_extent_m >= 0");
}

void HealthMonitor::fail(Failsafe f, double t_s) {
  if (failsafe_ != Failsafe::kNone) return;
  failsafe_ = f;
  failsafe_t_s_ = t_s;
}

void HealthMonitor::update(const HealthInput& in) {
  const SensorFrame& frame = in.frame;
  if (frame.scan.fresh) {
    const lidar::LaserScan& s = frame.scan;
    bool any_value = false, any_return = false;
    for (float r : s.ranges_m) {
      if (std::isnan(r)) continue;
      any_value = true;
      any_return = any_return || r < std::numeric_limits<float>::infinity();
    }
    const bool impossible_empty = any_value && !any_return && obstacle_t_s_ &&
                                  obstacle_m_ + 2.0 * params_.max_speed_mps * (s.t_s - *obstacle_t_s_) < s.range_max_m;
    if (!any_value || impossible_empty) {
      if (++bad_scans_ >= params_.laser_bad_scans) fail(Failsafe::kLaserLost, s.t_s);
    } else {
      bad_scans_ = 0;
    }
    // The nearest of what cannot leave the scan plane: wall faces, and a forest's circles.
    double nearest = std::numeric_limits<double>::infinity();
    for (const lidar::ExtractedSegment& g : in.segments)
      if ((g.b_H - g.a_H).norm() >= params_.wall_min_extent_m) nearest = std::min(nearest, g.p_nearest_H.head<2>().norm());
    if (static_cast<int>(in.circles.size()) >= kForestCircles)
      for (const ObstacleCircle& c : in.circles) nearest = std::min(nearest, c.c_H.head<2>().norm() - c.radius_m);
    if (any_return && nearest < std::numeric_limits<double>::infinity()) {
      obstacle_t_s_ = s.t_s;
      obstacle_m_ = nearest;
    } else if (any_return) {
      obstacle_t_s_.reset();  // What we see now may all leave the plane.
    }
  }
  if (in.confirm_hits > 0) {
    int n = 0;
    bool arrived = false;  // A fix of any neighbor this tick.
    for (const uvdar::NeighborTrack& tr : in.tracks) {
      if (tr.id < 0 || tr.id >= kMaxIds) continue;
      Seen& s = seen_[static_cast<std::size_t>(tr.id)];
      if (tr.t_s != s.fix_t_s) {
        s = {tr.t_s, frame.t_s};
        arrived = true;
      }
      if (tr.hits >= in.confirm_hits && frame.t_s - s.arrived_t_s <= kFreshFix_s + 1e-9) ++n;
    }
    if (in.markers > 0) marker_t_s_ = frame.t_s;
    if (n == 0 && neighbors_fixed_ >= kCrowd && !crowd_lost_t_s_) crowd_lost_t_s_ = frame.t_s;
    if (arrived || n > 0) {
      crowd_lost_t_s_.reset();
      cameras_doubted_ = false;
    }
    if (crowd_lost_t_s_) {
      const double dark_s = frame.t_s - *crowd_lost_t_s_ + 1e-9;
      if (dark_s >= kCamerasLostAfter_s && !cameras_doubted_) {
        cameras_doubted_ = true;
        ++cameras_doubts_;
      }
      if (dark_s >= kCamerasLostAfter_s + kCamerasConfirm_s && frame.t_s - marker_t_s_ + 1e-9 >= kCamerasConfirm_s)
        fail(Failsafe::kCamerasLost, frame.t_s);
    }
    neighbors_fixed_ = n;
  }
  if (in.estimator) {
    const flight::EstimatorState& e = *in.estimator;
    if (frame.flight.gnss_fresh) {
      gnss_t_s_ = frame.t_s;
      sigma_v_mps_ = std::sqrt(std::max(e.axis[0].P(1, 1), e.axis[1].P(1, 1)));
      sigma_b_mps2_ = std::sqrt(std::max(e.axis[0].P(3, 3), e.axis[1].P(3, 3)));
    } else if (gnss_t_s_) {
      const double dt = frame.t_s - *gnss_t_s_;
      if (sigma_v_mps_ * dt + 0.5 * sigma_b_mps2_ * dt * dt > params_.position_lost_m)
        fail(Failsafe::kPositionLost, frame.t_s);
    }
  }
}

}  // namespace uvswarm::agent
