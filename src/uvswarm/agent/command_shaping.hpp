// Stage 6 of Onboard::step (figure 5): command shaping. Every limit the onboard software applies to
// the swarm model's velocity v_i, in one function, CommandShaping::shape, in this order:
//
//  1. Yield (the opt-in collision-avoidance supervisor, collision_supervisor.hpp): horizontal velocity
//     scaled by its slow factor, vertical velocity toward the yield altitude (bounded by v_m). First,
//     so that the climb is capped like any other motion.
//  2. Approach cap (full flight, approach_decel_mps2 > 0; agent::cap_approach): the velocity toward
//     each perceived obstacle and neighbor at most the speed from which braking at approach_decel_mps2
//     after approach_latency_s stops approach_clearance_m from the obstacle's surface (neighbors: the
//     reciprocal share of approach_neighbor_clearance_m); tangential motion untouched, the result
//     bounded by v_m. Rotated to W: Command::v_ref_W.
//  3. Altitude band (altitude_band_m > 0, a goal, not yielding): no vertical velocity away from the
//     band of +- altitude_band_m around the goal's altitude, and near its edge at most 1/s times the
//     room left: a UAV's own propellers hide a neighbor more than ~10 deg above its cameras' horizon
//     (tests/sim/uv_sensor_test.cpp), so a swarm that spreads vertically goes blind upward.
//  4. Floor (min_altitude_m > 0, not landing): no descent faster than 1/s times the height left above
//     min_altitude_m, and back up from below it: a UAV pushed down to a few decimetres can no longer
//     tell a trunk from the ground in its tilted laser scan.
//  5. The setpoint r_k = own position + r_d (figure 5; eq. (8)): r_d = v / lambda of the velocity after
//     1 to 4 (the model's own r_d when they left it unchanged). The MPC flies through r_k: a limit
//     that shaped v_ref_W alone would not hold (the band did not: docs/flight.md).
//
// Stateless: the output depends on this step's input only.
#pragma once

#include <optional>
#include <span>

#include "uvswarm/agent/approach_cap.hpp"
#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/swarm/model.hpp"

namespace uvswarm::agent {

struct ShapingParams {
  /// Approach cap: the braking deceleration assumed, m/s^2 (0: off; the full flight level: a fraction
  /// of the MPC's horizontal a_max, flight.approach_decel).
  double approach_decel_mps2 = 0.0;
  double approach_latency_s = 0.3;             ///< Time before braking starts, s (>= 0).
  double approach_clearance_m = 0.8;           ///< Stop this far from an obstacle's surface, m (>= 0).
  double approach_neighbor_clearance_m = 1.6;  ///< Two UAVs stop this far apart, m (0: neighbors not capped).
  /// Altitude band: the commanded velocity never takes the UAV further than this above or below the
  /// current goal's altitude, m (0: off).
  double altitude_band_m = 0.0;
  /// Floor: while swarming, the commanded velocity never takes the UAV below this height above the
  /// ground (its own altitude estimate), m (0: off).
  double min_altitude_m = 0.0;
};

/// The supervisor's manoeuvre in force (collision_supervisor.hpp).
struct Yield {
  double slow_factor = 1.0;  ///< Horizontal velocity scaled by this.
  double z_m = 0.0;          ///< Altitude to climb to, in W, m.
};

/// Input of a model step.
struct ShapingInput {
  const swarm::StepOutput& model;            ///< The model's output: v_i and r_d, in H.
  const OwnState& own;                       ///< The own state now.
  const Vec3& v_own_H;                       ///< The own velocity in H, m/s.
  std::span<const ObstacleCircle> circles;   ///< Obstacle perception's circles and lines, in H (not inflated).
  std::span<const ObstacleLine> lines;
  std::span<const swarm::Neighbor> neighbors;  ///< Neighbor perception's list, in H.
  bool has_goal = false;                     ///< The mission's goal,
  double goal_z_m = 0.0;                     ///< and its altitude in W, m.
  bool landing = false;                      ///< Full flight: we are landing.
  std::optional<Yield> yield;                ///< The supervisor's manoeuvre, if one is in force.
};

class CommandShaping {
 public:
  /// `model`: v_m, lambda and the reading of neighbor velocities of the swarm model.
  CommandShaping(const ShapingParams& params, const swarm::ModelParams& model);

  /// Output: Command::v_ref_W, p_ref_W and yaw_ref_rad (the heading held); throttle untouched.
  void shape(const ShapingInput& in, Command& out) const;

  const ShapingParams& params() const { return params_; }

 private:
  ShapingParams params_;
  std::optional<ApproachCap> approach_;  // From params_ and the model, when approach_decel_mps2 > 0.
  double max_speed_mps_;
  double rate_hz_;
};

}  // namespace uvswarm::agent
