#include "uvswarm/agent/mission.hpp"

#include <algorithm>

namespace uvswarm::agent {

bool Mission::dwelt(double t_s) const {
  const double in_s = t_s - entered_t_s_, dwell = params_.goal_dwell_s;
  return in_s + 1e-9 >= dwell &&
         (t_s - closer_t_s_ + 1e-9 >= dwell / 3.0 || in_s + 1e-9 >= kDwellMaxFactor * dwell);
}

MissionOutput Mission::update(const MissionInput& in) {
  MissionOutput out;
  const auto& goals = params_.goals_W;
  out.has_goal = !goals.empty() && !in.landing;
  if (!out.has_goal) return out;
  const OwnState& own = in.own;
  const double radius = std::max(0.5 * params_.goal_radius_m, params_.goal_radius_m - params_.goal_margin_m);
  // Entered within the margin; an intermediate goal is then held within the full radius, the last
  // one within the margin.
  const double dist = (goals[goal_index_] - own.p_W).norm();
  const bool last = goal_index_ + 1 == static_cast<int>(goals.size());
  if (dist <= radius || (entered_t_s_ >= 0.0 && !last && dist <= params_.goal_radius_m)) {
    if (entered_t_s_ < 0.0) {
      entered_t_s_ = closer_t_s_ = in.t_s;
      closest_m_ = dist;
    } else if (dist < closest_m_ - kDwellCloser_m) {
      closest_m_ = dist;
      closer_t_s_ = in.t_s;
    }
    if (last) {
      final_reached_ = true;
    } else if (dwelt(in.t_s)) {
      ++goal_index_;
      entered_t_s_ = -1.0;
    }
  } else {
    entered_t_s_ = -1.0;
  }
  out.goal_W = goals[goal_index_];
  out.goal_H = geometry::unrotate_yaw(own.yaw_rad, goals[goal_index_] - own.p_W);
  return out;
}

}  // namespace uvswarm::agent
