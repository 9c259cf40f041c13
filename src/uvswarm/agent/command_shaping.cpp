#include "uvswarm/agent/command_shaping.hpp"

#include <algorithm>

namespace uvswarm::agent {

using geometry::rotate_yaw;

CommandShaping::CommandShaping(const ShapingParams& params, const swarm::ModelParams& model)
    : params_(params), max_speed_mps_(model.max_speed_mps), rate_hz_(model.rate_hz) {
  if (params_.approach_decel_mps2 > 0.0) {
    ApproachCap c;
    c.decel_mps2 = params_.approach_decel_mps2;
    c.latency_s = params_.approach_latency_s;
    c.clearance_m = params_.approach_clearance_m;
    c.neighbor_clearance_m = params_.approach_neighbor_clearance_m;
    c.max_speed_mps = model.max_speed_mps;
    c.printed_neighbor_velocity = model.neighbor_velocity == swarm::NeighborVelocity::kPrinted;
    approach_ = c;
  }
}

void CommandShaping::shape(const ShapingInput& in, Command& out) const {
  const OwnState& own = in.own;
  Vec3 v_H = in.model.v_mps;
  // 1. Yield.
  if (in.yield) {
    v_H.head<2>() *= in.yield->slow_factor;
    v_H.z() = std::clamp(in.yield->z_m - own.p_W.z(), -max_speed_mps_, max_speed_mps_);
  }
  // 2. Approach cap.
  if (approach_) v_H = cap_approach(v_H, in.v_own_H, in.circles, in.lines, in.neighbors, *approach_);
  out.v_ref_W = rotate_yaw(own.yaw_rad, v_H);
  constexpr double k = 1.0;  // 1/s: the vertical speed allowed per metre of room left (3 and 4).
  double& vz = out.v_ref_W.z();
  // 3. Altitude band: outside it, no vertical velocity away from it; near its edge, slow toward it.
  if (params_.altitude_band_m > 0.0 && in.has_goal && !in.yield) {
    const double dz = own.p_W.z() - in.goal_z_m;
    const double room_up = params_.altitude_band_m - dz, room_down = params_.altitude_band_m + dz;
    vz = std::clamp(vz, -std::max(0.0, k * room_down), std::max(0.0, k * room_up));
    if (room_up < 0.0) vz = std::min(vz, k * room_up);
    if (room_down < 0.0) vz = std::max(vz, -k * room_down);
  }
  // 4. Floor: the same ramp toward it, and back up from below it.
  if (params_.min_altitude_m > 0.0 && !in.landing) {
    const double room = own.p_W.z() - params_.min_altitude_m;
    vz = std::max(vz, -k * room);
  }
  // 5. r_k = r_{k-1} + r_d, r_{k-1} the own position estimate; r_d = v / lambda (eq. (8)) of the
  //    shaped velocity: the MPC flies through r_k, so a limit on v_ref_W alone does not hold.
  const bool shaped = out.v_ref_W != rotate_yaw(own.yaw_rad, in.model.v_mps);
  out.p_ref_W = own.p_W + (shaped ? Vec3(out.v_ref_W / rate_hz_) : rotate_yaw(own.yaw_rad, in.model.r_d_m));
  out.yaw_ref_rad = own.yaw_rad;
}

}  // namespace uvswarm::agent
