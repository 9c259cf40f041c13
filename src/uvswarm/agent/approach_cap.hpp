// The full flight level's approach-speed cap (ShapingParams::approach_decel_mps2), as a pure
// function of what the agent perceives: the model's velocity toward each perceived obstacle is capped
// so that braking at `decel_mps2` after `latency_s` stops `clearance_m` from its surface, and the
// approach toward each neighbor so that two UAVs running the same rule stop `neighbor_clearance_m`
// apart: each sheds half of the excess closing speed (reciprocal), and never approaches faster than
// the larger of its half and what the neighbor's own approach leaves, a neighbor's retreat counting
// as no room (it may be pinned against an obstacle, or about to be). Sideways motion is untouched.
#pragma once

#include <span>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/geometry/types.hpp"
#include "uvswarm/swarm/model.hpp"

namespace uvswarm::agent {

struct ApproachCap {
  double decel_mps2 = 1.0;            ///< Braking deceleration assumed, m/s^2 (> 0).
  double latency_s = 0.3;             ///< Time before braking starts, s (>= 0).
  double clearance_m = 0.8;           ///< Stop this far from an obstacle's surface, m.
  double neighbor_clearance_m = 1.6;  ///< Stop this far from a neighbor, m (0: neighbors not capped).
  double max_speed_mps = 2.0;         ///< The result's speed bound (v_m), m/s.
  /// Neighbors' velocities as the printed eq. (2) gives them (v_j - 2 v_i): add 2 v_i back.
  bool printed_neighbor_velocity = false;
};

/// Largest approach speed s with s latency + s^2 / (2 decel) <= room_m (0 for no room), m/s.
double stopping_speed(double room_m, const ApproachCap& c);

/// `v_H` (the model's velocity, in H) capped: obstacles then neighbors, twice over (a pass repairs
/// what one cap undid of another), then the obstacles once more, so that a neighbor that looks like
/// it rushes at us (a wrong track can) may push us aside but never into an obstacle (measured:
/// docs/flight.md, "Why the onboard rules are what they are").
/// The result is bounded by max_speed_mps (giving way to a fast neighbor adds speed; scaling down
/// keeps every obstacle cap). `v_own_H`: our own velocity (printed reading only).
geometry::Vec3 cap_approach(const geometry::Vec3& v_H, const geometry::Vec3& v_own_H,
                            std::span<const ObstacleCircle> circles, std::span<const ObstacleLine> lines,
                            std::span<const swarm::Neighbor> neighbors, const ApproachCap& c);

}  // namespace uvswarm::agent
