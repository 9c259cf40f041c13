#include "uvswarm/swarm/model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uvswarm::swarm {

namespace {
constexpr double kMinDistance_m = 1e-9;  // Below this a relative position has no direction.

// kappa of eq. (4) as a function of the distance d > 0.
double kappa_at(double d_m, double r_m) { return std::max(0.0, 1.0 / std::sqrt(d_m) - 1.0 / std::sqrt(r_m)); }
}  // namespace

double kappa(const Vec3& x, double r_m) {
  const double d = x.norm();
  return d <= 0.0 ? std::numeric_limits<double>::infinity() : kappa_at(d, r_m);
}

Vec3 repulsion(const Vec3& x, double r_m, RepulsionProfile profile) {
  const double d = x.norm();
  if (d >= r_m || d < kMinDistance_m) return Vec3::Zero();
  const Vec3 direction = x / d;
  if (profile == RepulsionProfile::kUnit) return kappa_at(d, r_m) * direction;
  // kappa(d_eff) d_eff along x's direction; hold_peak keeps d_eff at the peak r/4 closer in.
  const double d_eff = profile == RepulsionProfile::kHoldPeak ? std::max(d, 0.25 * r_m) : d;
  return kappa_at(d_eff, r_m) * d_eff * direction;
}

Vec3 neighbor_velocity(const Vec3& x_now_m, const Vec3& x_prev_m, double dt_s, const Vec3& v_own_prev_mps,
                       NeighborVelocity reading) {
  const Vec3 finite_difference = (x_now_m - x_prev_m) / dt_s;
  return reading == NeighborVelocity::kPrinted ? Vec3(finite_difference - v_own_prev_mps)
                                               : Vec3(finite_difference + v_own_prev_mps);
}

VirtualParticle circle_particle(const Vec3& c_m, double radius_m, const Vec3& v_i_mps) {
  const double dist = c_m.norm();
  const Vec3 mu = c_m / dist;
  const double ratio = radius_m / dist;
  return {(1.0 - ratio) * c_m, ratio * (v_i_mps - mu * mu.dot(v_i_mps))};
}

VirtualParticle line_particle(const Vec3& n, const Vec3& p_hat_m, const Vec3& v_i_mps) {
  // P = I - n n^T projects onto the line's plane; (I - P) p = n n^T p.
  const Vec3 x = n * n.dot(p_hat_m);
  const Vec3 v = (v_i_mps - n * n.dot(v_i_mps)) / p_hat_m.norm();
  return {x, v, true};
}

VirtualParticle line_particle(const Vec3& n, std::span<const Vec3> points_m, const Vec3& v_i_mps) {
  const Vec3* nearest = &points_m.front();
  for (const Vec3& q : points_m)
    if (q.squaredNorm() < nearest->squaredNorm()) nearest = &q;
  return line_particle(n, *nearest, v_i_mps);
}

Vec3 boids_force(std::span<const Neighbor> neighbors, const ModelParams& p) {
  Vec3 mean_terms = Vec3::Zero(), separation = Vec3::Zero();
  int count = 0, flock = 0;
  for (const Neighbor& nb : neighbors) {
    const double d = nb.x_m.norm();
    // A coincident neighbor gives no direction to separate along: skip it (kappa is infinite).
    if (d >= p.neighbor_radius_m || d < kMinDistance_m) continue;
    if (nb.flock) {
      mean_terms += p.cohesion_weight * nb.x_m + p.alignment_weight * nb.v_mps / p.rate_hz;
      ++flock;
    }
    separation -= p.separation_weight * repulsion(nb.x_m, p.neighbor_radius_m, p.repulsion_profile);
    ++count;
  }
  if (count == 0) return Vec3::Zero();
  if (p.separation_aggregation == SeparationAggregation::kSum)
    return (flock > 0 ? Vec3(mean_terms / flock) : Vec3::Zero()) + separation;
  return (mean_terms + separation) / count;
}

namespace {
// One virtual particle's term of eq. (5), with the circulation extension.
Vec3 particle_term(const VirtualParticle& vp, const ModelParams& p) {
  return p.obstacle_velocity_weight * vp.v_mps / p.rate_hz -
         p.obstacle_weight * repulsion(vp.x_m, p.obstacle_radius_m, p.repulsion_profile);
}
}  // namespace

Vec3 obstacle_force(std::span<const VirtualParticle> particles, const ModelParams& p) {
  Vec3 sum = Vec3::Zero();
  int count = 0;
  const VirtualParticle* nearest = nullptr;
  for (const VirtualParticle& vp : particles) {
    const double d = vp.x_m.norm();
    if (d >= p.obstacle_radius_m || d < kMinDistance_m) continue;
    if (nearest == nullptr || d < nearest->x_m.norm()) nearest = &vp;
    sum += particle_term(vp, p);
    ++count;
  }
  switch (p.obstacle_aggregation) {
    case ObstacleAggregation::kMean: return count > 0 ? Vec3(sum / count) : Vec3::Zero();
    case ObstacleAggregation::kSum: return sum;
    case ObstacleAggregation::kNearest: return nearest ? particle_term(*nearest, p) : Vec3::Zero();
  }
  return sum;
}

Vec3 circulation_force(std::span<const VirtualParticle> particles, const Vec3& goal_force, int sign,
                       const ModelParams& p) {
  Vec3 sum = Vec3::Zero();
  if (sign == 0 || p.obstacle_circulation_weight <= 0.0) return sum;
  const double peak = repulsion(Vec3(0.25 * p.obstacle_radius_m, 0, 0), p.obstacle_radius_m, RepulsionProfile::kPrinted).norm();
  for (const VirtualParticle& vp : particles) {
    const double d = vp.x_m.norm();
    if (d >= p.obstacle_radius_m || d < kMinDistance_m) continue;
    const Vec3 toward = vp.x_m / d;
    const double blocked = goal_force.dot(toward);  // The goal's push into this obstacle.
    if (blocked <= 0.0) continue;
    const Vec3 tangent_ccw(toward.y(), -toward.x(), 0.0);  // z x (-toward)
    const double horizontal = tangent_ccw.norm();
    if (horizontal < 1e-9) continue;
    const double proximity = std::min(1.0, repulsion(vp.x_m, p.obstacle_radius_m, p.repulsion_profile).norm() / peak);
    sum += (sign * p.obstacle_circulation_weight * proximity * blocked / horizontal) * tangent_ccw;
  }
  return sum;
}

int circulation_side(int previous_sign, std::span<const VirtualParticle> particles, const Vec3& goal_m,
                     bool has_goal, const ModelParams& p) {
  const VirtualParticle* nearest = nullptr;
  double nearest_m = std::numeric_limits<double>::infinity();
  for (const VirtualParticle& vp : particles) {
    const double d = vp.x_m.norm();
    if (d < kMinDistance_m || d >= nearest_m) continue;
    nearest = &vp;
    nearest_m = d;
  }
  if (nearest == nullptr) return 0;
  const bool inside = nearest_m < p.obstacle_radius_m;
  if (p.circulation_side == CirculationSide::kCounterClockwise) return inside ? 1 : 0;
  // Counter-clockwise tangent of the push away from the nearest particle: z x (-x).
  const Vec3 toward = nearest->x_m / nearest_m;
  const Vec3 tangent_ccw(toward.y(), -toward.x(), 0.0);
  const double goal_norm = goal_m.norm();
  const bool goal = has_goal && goal_norm > 0.0;
  if (!inside) {
    // A wall still between us and the goal keeps the side held (ModelParams::circulation_release_radius_m),
    // whether or not it is the nearest particle: at a wall's end the laser makes the end a circle.
    constexpr double kBlockedCosine = 0.5;  // The goal within 60 degrees of the wall's direction.
    if (previous_sign == 0 || !goal) return 0;
    for (const VirtualParticle& vp : particles) {
      const double d = vp.x_m.norm();
      if (vp.line && d >= kMinDistance_m && d < p.circulation_release_radius_m &&
          goal_m.dot(vp.x_m) / (goal_norm * d) > kBlockedCosine)
        return previous_sign;
    }
    return 0;
  }
  if (!goal) return previous_sign != 0 ? previous_sign : 1;
  const double sine = tangent_ccw.dot(goal_m) / goal_norm;  // > 0: the goal on the counter-clockwise side.
  if (previous_sign != 0) {
    constexpr double kTurnSine = 0.4;
    return nearest->line && sine * previous_sign < -kTurnSine ? -previous_sign : previous_sign;
  }
  // Clockwise only when the goal lies clearly on that side: a tie goes counter-clockwise, so UAVs
  // meeting an obstacle head on agree.
  constexpr double kMinSine = 0.25;
  return sine < -kMinSine ? -1 : 1;
}

int circulation_after_stall(int sign, double t_s, const Vec3& p_m, CirculationStall& memory, const ModelParams& p) {
  if (p.circulation_stall_time_s <= 0.0 || sign == 0 || sign != memory.sign) {
    memory = {sign, t_s, p_m};
    return sign;
  }
  if (t_s - memory.since_t_s < p.circulation_stall_time_s) return sign;
  const bool stalled = (p_m - memory.since_p_m).head<2>().norm() < p.circulation_stall_distance_m;
  const int out = stalled ? -sign : sign;
  memory = {out, t_s, p_m};
  return out;
}

Vec3 goal_velocity(const Vec3& goal_m, const ModelParams& p) {
  const double dist = goal_m.norm();
  if (dist <= 0.0) return Vec3::Zero();
  double speed = p.goal.speed_mps;
  if (p.goal.slow_radius_m > 0.0 && dist < p.goal.slow_radius_m) speed *= dist / p.goal.slow_radius_m;
  return speed * goal_m / dist;
}

Vec3 swarming_velocity(const Vec3& f, const ModelParams& p) {
  const double norm = f.norm();
  if (!(norm > 0.0)) return Vec3::Zero();
  return std::min(p.max_speed_mps, p.rate_hz * norm) * f / norm;
}

Vec3 cohesion_against_circulation(std::span<const Neighbor> neighbors, std::span<const VirtualParticle> particles,
                                   int sign, const ModelParams& p) {
  if (sign == 0) return Vec3::Zero();
  const VirtualParticle* wall = nullptr;
  for (const VirtualParticle& vp : particles) {
    const double d = vp.x_m.norm();
    if (!vp.line || d >= p.obstacle_radius_m || d < kMinDistance_m) continue;
    if (wall == nullptr || d < wall->x_m.norm()) wall = &vp;
  }
  if (wall == nullptr) return Vec3::Zero();
  const Vec3 toward = wall->x_m.normalized();
  Vec3 along(sign * toward.y(), -sign * toward.x(), 0.0);  // the circulation's direction (z x -toward, signed)
  const double horizontal = along.norm();
  if (horizontal < 1e-9) return Vec3::Zero();
  along /= horizontal;
  // The cohesion part of eq. (3), as boids_force counts it.
  Vec3 cohesion = Vec3::Zero();
  int count = 0;
  for (const Neighbor& nb : neighbors) {
    const double d = nb.x_m.norm();
    if (d >= p.neighbor_radius_m || d < kMinDistance_m) continue;
    if (nb.flock) cohesion += p.cohesion_weight * nb.x_m;
    if (nb.flock || p.separation_aggregation != SeparationAggregation::kSum) ++count;
  }
  if (count == 0) return Vec3::Zero();
  const double back = (cohesion / count).dot(along);
  return back < 0.0 ? Vec3(back * along) : Vec3::Zero();
}

StepOutput step(std::span<const Neighbor> neighbors, std::span<const VirtualParticle> obstacles,
                const Vec3& goal_m, bool has_goal, const ModelParams& p, int circulation_sign) {
  StepOutput out;
  out.f_b = boids_force(neighbors, p);
  if (p.circulation_yields_cohesion && has_goal)
    out.f_b -= cohesion_against_circulation(neighbors, obstacles, circulation_sign, p);
  out.f_n = obstacle_force(obstacles, p);
  if (has_goal) {
    const Vec3 goal_force = p.goal_weight * goal_velocity(goal_m, p) / p.rate_hz;
    out.f_n += goal_force + circulation_force(obstacles, goal_force, circulation_sign, p);
  }
  out.f = out.f_b + out.f_n;
  out.v_mps = swarming_velocity(out.f, p);
  out.r_d_m = out.v_mps / p.rate_hz;
  return out;
}

}  // namespace uvswarm::swarm
