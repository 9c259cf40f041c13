#include "uvswarm/agent/neighbor_tracker.hpp"

#include <algorithm>

namespace uvswarm::agent {

void NeighborTracker::update(const NeighborDetection& det, const OwnState& own) {
  const Vec3 z_W = own.p_W + geometry::rotate_yaw(own.yaw_rad, det.p_H);
  auto it = std::find_if(tracks_.begin(), tracks_.end(), [&](const Track& t) { return t.id == det.id; });
  if (it == tracks_.end()) {
    // First sighting: the velocity is unknown, and eq. (2) starts it at zero.
    tracks_.push_back({det.id, z_W, Vec3::Zero(), det.t_s, 1});
    return;
  }
  Track& t = *it;
  const double dt = det.t_s - t.t_s;
  if (dt <= 0.0) return;  // Out-of-order or duplicate sample.
  const Vec3 predicted = t.p_W + t.v_W * dt;
  const Vec3 residual = z_W - predicted;
  // The first update after a sighting takes the finite difference whole: there is no prior.
  const double alpha = t.hits == 1 ? 1.0 : params_.alpha;
  const double beta = t.hits == 1 ? 1.0 : params_.beta;
  t.p_W = predicted + alpha * residual;
  t.v_W += (beta / dt) * residual;
  const double speed = t.v_W.norm();
  if (speed > params_.max_speed_mps) t.v_W *= params_.max_speed_mps / speed;
  t.t_s = det.t_s;
  ++t.hits;
}

void NeighborTracker::prune(double now_s) {
  std::erase_if(tracks_, [&](const Track& t) { return now_s - t.t_s > params_.timeout_s; });
}

}  // namespace uvswarm::agent
