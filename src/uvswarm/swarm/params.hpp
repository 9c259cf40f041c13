// Parameters of the bio-inspired swarming model (paper, section "Swarming Intelligence",
// eqs. (2)-(13)), with the weights and the goal law REFERENCE §1 calls for.
//
// The printed model is one setting away: `ModelParams::printed()` sets every weight to 1,
// the printed sign of eq. (2), the 1/|O| mean over obstacles and a constant-speed goal law.
#pragma once

#include <string_view>

namespace uvswarm::swarm {

/// How v_ij of eq. (2) is read.
enum class NeighborVelocity {
  /// v_ij = (x_ij[k] - x_ij[k-1])/dt + v_i[k-1]: the neighbor's own velocity, expressed in
  /// i's heading frame. The default: it is what eq. (11) does for virtual particles.
  kNeighbor,
  /// v_ij = (x_ij[k] - x_ij[k-1])/dt - v_i[k-1], as printed: v_j - 2 v_i. Oscillates.
  kPrinted,
};

/// How the separation terms -kappa(x_ij, R_n) x_ij of eq. (3) are combined.
enum class SeparationAggregation {
  kMean,  ///< Inside the 1/|N| mean, as printed: with many neighbors a near one is diluted.
  kSum,   ///< Summed outside the mean: each near neighbor pushes whole, however many there are.
};

/// Shape of the repulsion kappa(x, r) x of eqs. (3) and (5) near contact.
enum class RepulsionProfile {
  /// As printed: |kappa x| = sqrt(d) - d/sqrt(r) peaks at d = r/4 and falls to 0 at contact, so
  /// anything pulling harder than the peak pushes a UAV into what it should avoid.
  kPrinted,
  /// Held at its peak for d < r/4: the same curve outside r/4, never weaker closer in.
  kHoldPeak,
  /// kappa(x, r) times the unit vector (times 1 m): |.| = 1/sqrt(d) - 1/sqrt(r), equal to the
  /// printed form at d = 1 m, growing without bound toward contact.
  kUnit,
};

/// How `circulation_side` picks the side to slide round an obstacle on.
enum class CirculationSide {
  kCounterClockwise,  ///< Always counter-clockwise seen from above: every UAV turns the same way.
  kGoal,              ///< Toward the goal's side of the nearest obstacle, held while obstacles stay near.
};

/// How the per-obstacle terms of eq. (5) are combined.
enum class ObstacleAggregation {
  kMean,     ///< (1/|O|) sum over O, as printed: a near trunk is diluted by far ones.
  kSum,      ///< sum over O.
  kNearest,  ///< only the nearest virtual particle.
};

/// Goal attraction v_n of eq. (5): the paper only says "a simple attraction force".
/// v_n = goal_speed * unit(goal - p) * min(1, |goal - p| / goal_slow_radius).
struct GoalLaw {
  double speed_mps = 2.0;      ///< Speed of the attraction far from the goal, m/s (>= 0).
  double slow_radius_m = 0.0;  ///< Inside this distance the attraction falls linearly to 0, m (>= 0; 0: never slows).
};

struct ModelParams {
  double neighbor_radius_m = 8.0;  ///< R_n: observation radius; neighbors beyond it are ignored, m (> 0).
  double obstacle_radius_m = 5.0;  ///< R_o: obstacle detection radius, m (> 0).
  double rate_hz = 10.0;           ///< lambda: rate of direct localization and of the model, Hz (> 0).
  double max_speed_mps = 2.0;      ///< v_m: bound of the swarming velocity, m/s (> 0).

  double cohesion_weight = 1.0;    ///< Weight of x_ij in eq. (3) (dimensionless, >= 0).
  double alignment_weight = 1.0;   ///< Weight of v_ij/lambda in eq. (3) (>= 0).
  double separation_weight = 1.0;  ///< Weight w_s of -kappa(x_ij, R_n) x_ij in eq. (3) (>= 0).
  double obstacle_weight = 1.0;    ///< Weight of -kappa(x_iv, R_o) x_iv in eq. (5) (>= 0).
  double obstacle_velocity_weight = 1.0;  ///< Weight of v_iv/lambda in eq. (5) (>= 0).
  /// Weight of the circulation term (swarm::circulation_force): the goal's push into a near
  /// obstacle turned to its tangent, so a UAV slides round an obstacle that blocks its goal
  /// instead of stalling in front of it (>= 0; 0 as printed).
  double obstacle_circulation_weight = 0.0;
  CirculationSide circulation_side = CirculationSide::kCounterClockwise;  ///< Side of the circulation.
  /// With CirculationSide::kGoal, the side chosen at a wall is held while the wall stays within this
  /// distance and between the UAV and its goal, even out of R_o (circulation_side), m (>= 0; 0 as printed).
  double circulation_release_radius_m = 0.0;
  /// While a UAV slides along a wall (a line particle inside R_o, circulation side != 0), the part of
  /// its cohesion that pulls it back along the wall against that side is dropped (obstacle avoidance
  /// before flocking: Reynolds' prioritised acceleration allocation). Without it, two UAVs that met
  /// a long wall apart and chose its two ends held each other in front of it (false as printed).
  bool circulation_yields_cohesion = false;
  /// Stall: a circulation side held this long while the UAV moved less than
  /// circulation_stall_distance_m (horizontally) turns over (circulation_after_stall), s (0: never,
  /// as printed). Two UAVs that slid toward each other along a wall held each other there.
  double circulation_stall_time_s = 0.0;
  double circulation_stall_distance_m = 2.0;  ///< See circulation_stall_time_s, m (>= 0).
  double goal_weight = 1.0;        ///< Weight of v_n/lambda in eq. (5) (>= 0).

  NeighborVelocity neighbor_velocity = NeighborVelocity::kNeighbor;  ///< Reading of eq. (2).
  RepulsionProfile repulsion_profile = RepulsionProfile::kPrinted;  ///< Near-contact shape of both repulsions.
  SeparationAggregation separation_aggregation = SeparationAggregation::kMean;  ///< Combination in eq. (3).
  ObstacleAggregation obstacle_aggregation = ObstacleAggregation::kMean;  ///< Combination in eq. (5).
  GoalLaw goal;  ///< v_n.

  /// The model exactly as printed: unit weights, printed eq. (2), 1/|O| mean, v_n = v_m toward the goal.
  static ModelParams printed();
  /// The project's defaults, tuned by sweeps for safe passage (docs/swarm_model.md).
  static ModelParams tuned();
};

/// Pair equilibrium spacing d* of two agents under cohesion and separation alone, m. Printed
/// profile: w_c d = w_s kappa(d) d, i.e. d* = 1 / (w_c/w_s + 1/sqrt(R_n))^2 (hold_peak: the same
/// when d* >= R_n/4). Unit profile: w_c d = w_s kappa(d) (1 m), solved by bisection.
double pair_equilibrium_spacing_m(const ModelParams& p);

/// The separation weight that puts the pair equilibrium at `spacing_m` (0 < spacing_m < R_n):
/// w_s = w_c / (1/sqrt(d) - 1/sqrt(R_n)) (printed), w_c d / (1/sqrt(d) - 1/sqrt(R_n)) (unit).
double separation_weight_for_spacing(double spacing_m, double neighbor_radius_m, double cohesion_weight,
                                     RepulsionProfile profile = RepulsionProfile::kPrinted);

std::string_view to_string(NeighborVelocity v);
std::string_view to_string(ObstacleAggregation a);
std::string_view to_string(SeparationAggregation a);
std::string_view to_string(RepulsionProfile r);
std::string_view to_string(CirculationSide c);

}  // namespace uvswarm::swarm
