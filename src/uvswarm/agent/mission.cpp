#include "uvswarm/agent/mission.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::agent {

Vec3 landing_pad_offset(int index, double spacing_m) {
  UVSWARM_CHECK(index >= 0, "a pad index >= 0");
  // Axial coordinates (q, r): ring k starts at (0, -k) and walks its six sides of k steps each.
  static constexpr int kDq[6] = {1, 0, -1, -1, 0, 1}, kDr[6] = {0, 1, 1, 0, -1, -1};
  int q = 0, r = 0;
  if (index > 0) {
    int ring = 1, k = index;
    while (k > 6 * ring) k -= 6 * ring++;
    r = -ring;
    for (int step = 1; step < k; ++step) {
      const int side = (step - 1) / ring;
      q += kDq[side];
      r += kDr[side];
    }
  }
  return spacing_m * Vec3(q + 0.5 * r, 0.5 * std::sqrt(3.0) * r, 0.0);
}

Vec3 Mission::pad_W() const {
  Vec3 p = params_.goals_W.back() + *params_.landing_pad_offset_W;
  p.z() = params_.goals_W.back().z();
  return p;
}

bool Mission::over_pad(const OwnState& own) const {
  if (!params_.landing_pad_offset_W || params_.goals_W.empty()) return true;
  return (pad_W() - own.p_W).head<2>().norm() <= params_.landing_pad_radius_m;
}

bool Mission::dwelt(double t_s) const {
  const double in_s = t_s - entered_t_s_, dwell = params_.goal_dwell_s;
  return in_s + 1e-9 >= dwell &&
         (t_s - closer_t_s_ + 1e-9 >= dwell / 3.0 || in_s + 1e-9 >= kDwellMaxFactor * dwell);
}

MissionOutput Mission::update(const MissionInput& in) {
  MissionOutput out;
  const auto& goals = params_.goals_W;
  const OwnState& own = in.own;
  if (in.landing && over_pad(own)) descending_ = true;  // Without a pad: at once.
  if (in.landing && params_.landing_pad_offset_W && !goals.empty()) {
    out.has_goal = true;
    out.goal_W = pad_W();
    out.goal_H = geometry::unrotate_yaw(own.yaw_rad, out.goal_W - own.p_W);
    return out;
  }
  out.has_goal = !goals.empty() && !in.landing;
  if (!out.has_goal) return out;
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
