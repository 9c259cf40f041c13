// The swarming model as pure functions of one agent's observations (paper eqs. (2)-(13)).
//
// Every vector is expressed in the observing agent i's heading frame H (origin at i, z up,
// x along i's heading); positions are relative to i, velocities are *not* relative (they are
// the velocity of the thing observed, expressed in H), except where stated.
#pragma once

#include <span>

#include "uvswarm/geometry/types.hpp"
#include "uvswarm/swarm/params.hpp"

namespace uvswarm::swarm {

using geometry::Vec3;

/// kappa(x, r) = max(0, 1/sqrt(|x|) - 1/sqrt(r)) (eq. (4)); +inf at |x| = 0.
double kappa(const Vec3& x, double r_m);

/// The repulsion vector kappa(x, r) x of eqs. (3) and (5) (pointing *toward* x; the model
/// subtracts it), shaped near contact by `profile`. Zero for |x| >= r or |x| = 0.
Vec3 repulsion(const Vec3& x, double r_m, RepulsionProfile profile);

/// One detected neighbor j as agent i sees it.
struct Neighbor {
  Vec3 x_m;    ///< x_ij: position of j relative to i, in H_i, m.
  Vec3 v_mps;  ///< v_ij: velocity term of eq. (3), in H_i, m/s (see `neighbor_velocity`).
  bool flock = true;  ///< In cohesion and alignment too (false: in the separation only).
};

/// A virtual swarm particle standing for an obstacle (eqs. (10)-(13)).
struct VirtualParticle {
  Vec3 x_m;    ///< x_iv: position relative to i, in H_i, m.
  Vec3 v_mps;  ///< v_iv: velocity of the particle, in H_i, m/s.
  bool line = false;  ///< Of a line obstacle (a wall's face), not of a circle (circulation_side).
};

/// v_ij of eq. (2) from two successive relative positions taken `dt_s` apart and i's own
/// velocity v_i[k-1] (in H_i). Precondition: dt_s > 0.
Vec3 neighbor_velocity(const Vec3& x_now_m, const Vec3& x_prev_m, double dt_s, const Vec3& v_own_prev_mps,
                       NeighborVelocity reading);

/// Virtual particle of a circular obstacle with centre `c_m` (in H_i; the cross-section at i's
/// altitude, so c_m.z() = 0 for a vertical trunk) and radius `radius_m`, for own velocity `v_i_mps`
/// (eqs. (10)-(11)). Precondition: |c_m| > 0.
VirtualParticle circle_particle(const Vec3& c_m, double radius_m, const Vec3& v_i_mps);

/// Virtual particle of a line obstacle with unit normal `n` and nearest observed point `p_hat_m`
/// (eqs. (12)-(13)); the 1/|p_hat| factor is kept as printed. Precondition: |p_hat_m| > 0.
VirtualParticle line_particle(const Vec3& n, const Vec3& p_hat_m, const Vec3& v_i_mps);

/// Virtual particle of a line given by an observed point set `points_m` (eq. (13): p_hat is the
/// point of the set nearest to i). Precondition: `points_m` not empty.
VirtualParticle line_particle(const Vec3& n, std::span<const Vec3> points_m, const Vec3& v_i_mps);

/// f_b of eq. (3): Boids cohesion, alignment and separation over the neighbors inside R_n
/// (0 when there are none).
Vec3 boids_force(std::span<const Neighbor> neighbors, const ModelParams& p);

/// The obstacle part of f_n (eq. (5) without the goal term), over the particles inside R_o.
Vec3 obstacle_force(std::span<const VirtualParticle> particles, const ModelParams& p);

/// The circulation extension of the navigation rule: for each particle inside R_o, the part of
/// `goal_force` that pushes into it, turned to the horizontal tangent on side `sign` (+1:
/// counter-clockwise seen from above, -1: clockwise, 0: none), times the circulation weight and a
/// proximity factor (the repulsion over its peak, at most 1). A UAV whose goal lies behind an
/// obstacle slides round it instead of stalling; bounded by the goal's own strength per obstacle.
Vec3 circulation_force(std::span<const VirtualParticle> particles, const Vec3& goal_force, int sign,
                       const ModelParams& p);

/// The side to circulate obstacles on, with memory (the caller keeps it between steps):
/// 0 while no particle is inside R_o; otherwise +1 (counter-clockwise seen from above) for
/// CirculationSide::kCounterClockwise. For kGoal, when the first particle comes inside R_o: -1
/// (clockwise) if `goal_m` lies clearly (more than asin(0.25) = 14.5 degrees) on the clockwise side
/// of the nearest particle, else +1; then `previous_sign` is held while any particle stays inside
/// R_o, so a UAV does not turn back and forth in front of a wall it is sliding along. Walls are
/// long, so for a line particle two more rules: the side is also held while a line particle (the
/// nearest or not: the laser makes a wall's end a circle) within `circulation_release_radius_m`
/// still stands between the UAV and its goal
/// (a UAV that drifts just out of R_o in front of a wall does not choose again, maybe the other
/// way, when it comes back), and it turns over when the goal lies clearly (more than asin(0.4) =
/// 23.6 degrees) on the other side (a UAV that met a wall's end head on and chose the outer side
/// turns back toward the gap beside it). Passing the goal as seen from the centroid of the UAV and
/// its neighbors (as agent::Onboard does) makes neighbors choose alike.
int circulation_side(int previous_sign, std::span<const VirtualParticle> particles, const Vec3& goal_m,
                     bool has_goal, const ModelParams& p);

/// The part of the cohesion of eq. (3) (as boids_force counts it) that pulls i back along the
/// nearest wall inside R_o against circulation side `sign`: (c·t) t with t the horizontal tangent of
/// that line particle on side `sign`, when c·t < 0; else 0 (also for sign 0, no line particle inside
/// R_o, or no neighbor inside R_n). step() subtracts it from f_b when
/// ModelParams::circulation_yields_cohesion is set and there is a goal.
Vec3 cohesion_against_circulation(std::span<const Neighbor> neighbors, std::span<const VirtualParticle> particles,
                                  int sign, const ModelParams& p);

/// Memory of circulation_after_stall (the caller keeps it between steps).
struct CirculationStall {
  int sign = 0;            ///< The side being watched (0: none).
  double since_t_s = 0.0;  ///< When the watch started, s.
  Vec3 since_p_m = Vec3::Zero();  ///< Where the UAV was then (any fixed frame, e.g. its odometry), m.
};

/// The side to use after a stall check: `sign` (circulation_side's choice) unless the same nonzero
/// side has been held for ModelParams::circulation_stall_time_s while the UAV (at `p_m` at time
/// `t_s`, in the frame of the memory) moved less than circulation_stall_distance_m horizontally: then
/// -sign (the caller passes it back as circulation_side's previous sign, so it is held). Each window
/// restarts when the side changes or is checked. Off (returns `sign`) with a stall time of 0.
int circulation_after_stall(int sign, double t_s, const Vec3& p_m, CirculationStall& memory, const ModelParams& p);

/// Goal attraction v_n for a goal at `goal_m` relative to i (in H_i), m/s.
Vec3 goal_velocity(const Vec3& goal_m, const ModelParams& p);

/// Swarming velocity of eqs. (6)-(7): gamma(f) f/|f|, gamma(f) = min(v_m, lambda |f|); 0 for f = 0.
Vec3 swarming_velocity(const Vec3& f, const ModelParams& p);

/// Everything one step of the model produces.
struct StepOutput {
  Vec3 f_b;       ///< Boids force (eq. (3)), m.
  Vec3 f_n;       ///< Navigation force (eq. (5)), m.
  Vec3 f;         ///< Steering force f = f_b + f_n, m.
  Vec3 v_mps;     ///< Swarming velocity v_i (eq. (6)), in H_i, m/s.
  Vec3 r_d_m;     ///< Position setpoint increment r_d = v_i/lambda (eq. (8)), in H_i, m.
};

/// One step of the whole model. `has_goal` false drops the goal term.
StepOutput step(std::span<const Neighbor> neighbors, std::span<const VirtualParticle> obstacles,
                const Vec3& goal_m, bool has_goal, const ModelParams& p, int circulation_sign = 1);

}  // namespace uvswarm::swarm
