#include "uvswarm/agent/swarm_model_stage.hpp"

#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::agent {

namespace {
swarm::ModelParams landing_model(swarm::ModelParams p) {
  p.neighbor_radius_m = swarm::pair_equilibrium_spacing_m(p);
  p.cohesion_weight = 0.0;
  p.alignment_weight = 0.0;
  return p;
}
}  // namespace

SwarmModelStage::SwarmModelStage(const swarm::ModelParams& params) : params_(params), landing_params_(landing_model(params)) {
  UVSWARM_CHECK(params_.rate_hz > 0.0, "positive model rate");
}

const swarm::StepOutput& SwarmModelStage::run(const SwarmModelInput& in) {
  Vec3 centroid_H = Vec3::Zero();
  int group = 1;
  for (const swarm::Neighbor& nb : in.neighbors)
    if (nb.flock && nb.x_m.norm() < params_.neighbor_radius_m) {
      centroid_H += nb.x_m;
      ++group;
    }
  centroid_H /= group;
  circulation_sign_ = swarm::circulation_side(circulation_sign_, in.particles, in.goal_H - centroid_H, in.has_goal, params_);
  circulation_sign_ = swarm::circulation_after_stall(circulation_sign_, in.t_s, in.p_W, circulation_stall_, params_);
  trace_.out = swarm::step(in.neighbors, in.particles, in.goal_H, in.has_goal, in.landing ? landing_params_ : params_,
                           circulation_sign_);
  trace_.neighbors = static_cast<int>(in.neighbors.size());
  trace_.t_s = in.t_s;
  trace_.obstacles = static_cast<int>(in.particles.size());

  const double period = 1.0 / params_.rate_hz;
  next_t_s_ = next_t_s_ < 0.0 ? (std::floor(in.t_s / period + 1e-6) + 1.0) * period : next_t_s_ + period;
  if (next_t_s_ <= in.t_s) next_t_s_ = in.t_s + period;
  return trace_.out;
}

}  // namespace uvswarm::agent
