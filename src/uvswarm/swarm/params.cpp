#include "uvswarm/swarm/params.hpp"

#include <cmath>

namespace uvswarm::swarm {

ModelParams ModelParams::printed() {
  ModelParams p;
  p.cohesion_weight = p.alignment_weight = p.separation_weight = 1.0;
  p.obstacle_weight = p.obstacle_velocity_weight = p.goal_weight = 1.0;
  p.neighbor_velocity = NeighborVelocity::kPrinted;
  p.obstacle_aggregation = ObstacleAggregation::kMean;
  p.separation_aggregation = SeparationAggregation::kMean;
  p.goal.speed_mps = p.max_speed_mps;
  p.goal.slow_radius_m = 0.0;
  return p;
}

ModelParams ModelParams::tuned() {
  ModelParams p;  // The values and the sweeps behind them: docs/swarm_model.md.
  p.neighbor_velocity = NeighborVelocity::kNeighbor;
  p.obstacle_aggregation = ObstacleAggregation::kSum;
  p.separation_aggregation = SeparationAggregation::kSum;
  p.cohesion_weight = 1.0;
  p.alignment_weight = 1.0;
  p.separation_weight = separation_weight_for_spacing(3.0, p.neighbor_radius_m, p.cohesion_weight);
  p.obstacle_weight = 8.0;
  p.obstacle_velocity_weight = 1.0;
  p.goal_weight = 5.0;
  p.goal.speed_mps = p.max_speed_mps;
  p.goal.slow_radius_m = 3.0;
  return p;
}

double pair_equilibrium_spacing_m(const ModelParams& p) {
  const double s = p.cohesion_weight / p.separation_weight + 1.0 / std::sqrt(p.neighbor_radius_m);
  return 1.0 / (s * s);
}

double separation_weight_for_spacing(double spacing_m, double neighbor_radius_m, double cohesion_weight) {
  return cohesion_weight / (1.0 / std::sqrt(spacing_m) - 1.0 / std::sqrt(neighbor_radius_m));
}

std::string_view to_string(NeighborVelocity v) {
  return v == NeighborVelocity::kPrinted ? "printed" : "neighbor";
}

std::string_view to_string(SeparationAggregation a) {
  return a == SeparationAggregation::kSum ? "sum" : "mean";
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
