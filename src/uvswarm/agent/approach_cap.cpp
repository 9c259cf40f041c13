#include "uvswarm/agent/approach_cap.hpp"

#include <algorithm>
#include <cmath>

namespace uvswarm::agent {

using geometry::Vec3;

double stopping_speed(double room_m, const ApproachCap& c) {
  const double a = c.decel_mps2, t = c.latency_s;
  return a * (std::sqrt(t * t + 2.0 * std::max(0.0, room_m) / a) - t);
}

Vec3 cap_approach(const Vec3& v_in_H, const Vec3& v_own_H, std::span<const ObstacleCircle> circles,
                  std::span<const ObstacleLine> lines, std::span<const swarm::Neighbor> neighbors,
                  const ApproachCap& c) {
  Vec3 v_H = v_in_H;
  auto cap = [&](Vec3 toward_H, double surface_m) {
    toward_H.z() = 0.0;
    const double n = toward_H.norm();
    if (n <= 1e-9) return;
    toward_H /= n;
    const double s_max = stopping_speed(surface_m - c.clearance_m, c);
    const double s = v_H.dot(toward_H);
    if (s > s_max) v_H -= (s - s_max) * toward_H;
  };
  // Every UAV runs this same rule: reciprocal, without talking.
  auto cap_neighbor = [&](const swarm::Neighbor& nb) {
    const double d = nb.x_m.norm();
    if (d <= 1e-9) return;
    const Vec3 n = nb.x_m / d;
    const double s_max = stopping_speed(d - c.neighbor_clearance_m, c);
    const Vec3 v_j = c.printed_neighbor_velocity ? Vec3(nb.v_mps + 2.0 * v_own_H) : nb.v_mps;
    const double a_i = v_H.dot(n), a_j = -v_j.dot(n);  // Our approach, and the neighbor's toward us.
    // The reciprocal half: both approaching, each sheds half the excess closing speed.
    const double reciprocal = a_i - 0.5 * std::max(0.0, a_i + a_j - s_max);
    // And never faster than the larger of our half of s_max and what the neighbor's approach leaves
    // of it: a neighbor that has stopped (pinned against a trunk, say) leaves the whole excess to us,
    // and its retreat is no room (it may stop any moment).
    const double alone = std::max(0.5 * s_max, s_max - std::max(0.0, a_j));
    const double a_max = std::min(reciprocal, alone);
    if (a_i > a_max) v_H -= (a_i - a_max) * n;
  };
  auto cap_obstacles = [&] {
    for (const ObstacleCircle& o : circles) cap(o.c_H, o.c_H.head<2>().norm() - o.radius_m);
    for (const ObstacleLine& l : lines) cap(l.p_nearest_H, l.p_nearest_H.head<2>().norm());
  };
  for (int pass = 0; pass < 2; ++pass) {
    cap_obstacles();
    if (c.neighbor_clearance_m > 0.0)
      for (const swarm::Neighbor& nb : neighbors) cap_neighbor(nb);
  }
  cap_obstacles();
  const double speed = v_H.norm();
  if (speed > c.max_speed_mps) v_H *= c.max_speed_mps / speed;
  return v_H;
}

}  // namespace uvswarm::agent
