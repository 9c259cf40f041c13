#include "uvswarm/swarm/params.hpp"

#include <cmath>

namespace uvswarm::swarm {

ModelParams ModelParams::printed() {
  ModelParams p;
  p.cohesion_weight = p.alignment_weight = p.separation_weight = 1.0;
  p.obstacle_weight = p.obstacle_velocity_weight = p.goal_weight = 1.0;
  p.obstacle_circulation_weight = 0.0;
  p.neighbor_velocity = NeighborVelocity::kPrinted;
  p.obstacle_aggregation = ObstacleAggregation::kMean;
  p.separation_aggregation = SeparationAggregation::kMean;
  p.repulsion_profile = RepulsionProfile::kPrinted;
  p.goal.speed_mps = p.max_speed_mps;
  p.goal.slow_radius_m = 0.0;
  return p;
}

ModelParams ModelParams::tuned() {
  // Found by `tools/tune_model.py` and the sweeps in docs/swarm_model.md: the five paper
  // scenarios, ideal and noisy neighbors, seeds 1-40, no collision, every goal reached.
  ModelParams p;
  p.neighbor_velocity = NeighborVelocity::kNeighbor;
  p.repulsion_profile = RepulsionProfile::kUnit;
  p.separation_aggregation = SeparationAggregation::kSum;
  p.obstacle_aggregation = ObstacleAggregation::kSum;
  p.obstacle_radius_m = 1.5;
  p.cohesion_weight = 0.5;
  p.alignment_weight = 1.0;
  p.separation_weight = separation_weight_for_spacing(4.0, p.neighbor_radius_m, p.cohesion_weight, p.repulsion_profile);
  p.obstacle_weight = 30.0;
  p.obstacle_velocity_weight = 3.0;
  p.obstacle_circulation_weight = 3.0;
  p.circulation_side = CirculationSide::kGoal;
  p.circulation_release_radius_m = 3.0;
  p.circulation_yields_cohesion = true;
  p.circulation_stall_time_s = 15.0;
  p.circulation_stall_distance_m = 2.0;
  p.goal_weight = 10.0;
  p.goal.speed_mps = p.max_speed_mps;
  p.goal.slow_radius_m = 3.0;
  return p;
}

double pair_equilibrium_spacing_m(const ModelParams& p) {
  if (p.repulsion_profile != RepulsionProfile::kUnit) {
    const double s = p.cohesion_weight / p.separation_weight + 1.0 / std::sqrt(p.neighbor_radius_m);
    return 1.0 / (s * s);
  }
  // w_c d - w_s (1/sqrt(d) - 1/sqrt(R)) rises monotonically from -inf to w_c R on (0, R].
  double lo = 1e-9, hi = p.neighbor_radius_m;
  for (int k = 0; k < 200; ++k) {
    const double d = 0.5 * (lo + hi);
    const double g = p.cohesion_weight * d - p.separation_weight * (1.0 / std::sqrt(d) - 1.0 / std::sqrt(p.neighbor_radius_m));
    (g < 0 ? lo : hi) = d;
  }
  return 0.5 * (lo + hi);
}

double separation_weight_for_spacing(double spacing_m, double neighbor_radius_m, double cohesion_weight,
                                     RepulsionProfile profile) {
  const double kappa = 1.0 / std::sqrt(spacing_m) - 1.0 / std::sqrt(neighbor_radius_m);
  return profile == RepulsionProfile::kUnit ? cohesion_weight * spacing_m / kappa : cohesion_weight / kappa;
}

std::string_view to_string(NeighborVelocity v) {
  return v == NeighborVelocity::kPrinted ? "printed" : "neighbor";
}

std::string_view to_string(SeparationAggregation a) {
  return a == SeparationAggregation::kSum ? "sum" : "mean";
}

std::string_view to_string(CirculationSide c) {
  return c == CirculationSide::kGoal ? "goal" : "ccw";
}

std::string_view to_string(RepulsionProfile r) {
  switch (r) {
    case RepulsionProfile::kPrinted: return "printed";
    case RepulsionProfile::kHoldPeak: return "hold_peak";
    case RepulsionProfile::kUnit: return "unit";
  }
  return "?";
}

std::string_view to_string(ObstacleAggregation a) {
  switch (a) {
    case ObstacleAggregation::kMean: return "mean";
    case ObstacleAggregation::kSum: return "sum";
    case ObstacleAggregation::kNearest: return "nearest";
  }
  return "?";
}

}  // namespace uvswarm::swarm
