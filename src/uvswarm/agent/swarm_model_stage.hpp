// Stage 5 of Onboard::step (figure 5): the swarm model (swarm::step) at its own rate lambda, with the
// memory it keeps between steps: the side obstacles are circulated on and its stall watch.
//
// Scheduling: the steps after the first fall on whole multiples of 1/lambda (the first comes when
// the UAV starts swarming, at any time at the full flight level), so every agent's model runs on the
// same ticks and recordings sample them all at once (sim/recorder.cpp).
// The circulation side is chosen from the goal as seen from the centroid of us and our neighbors
// within R_n (swarm::circulation_side), so that neighbors agree without talking, and turned over when
// held for circulation_stall_time without progress (swarm::circulation_after_stall).
//
// While the landing descends (full flight, over the UAV's pad: mission.hpp) the model only keeps the
// UAVs apart: separation within the pair spacing the model holds in flight
// (swarm::pair_equilibrium_spacing_m) and the pad as its goal, no cohesion and no alignment.
// Cohesion would draw a landing UAV toward the neighbors it sees landed, where the ones it cannot see
// (below it, out of its cameras' view) most likely are too; it has no one left to fly with.
#pragma once

#include <span>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/swarm/model.hpp"

namespace uvswarm::agent {

/// Introspection of the last model step (for recording and figures; not used by the loop).
struct ModelTrace {
  double t_s = -1.0;       ///< Time of the last model step, s (-1: none yet).
  swarm::StepOutput out;   ///< Forces and velocity of the last model step (in H).
  int neighbors = 0;       ///< Neighbors the model used.
  int obstacles = 0;       ///< Virtual particles the model used.
};

/// Input of a model step (all in H but the own position).
struct SwarmModelInput {
  double t_s = 0.0;                                   ///< Now, s.
  const Vec3& p_W;                                    ///< Own position, for the stall watch, m.
  std::span<const swarm::Neighbor> neighbors;         ///< Neighbor perception's list.
  std::span<const swarm::VirtualParticle> particles;  ///< Obstacle perception's particles.
  const Vec3& goal_H;                                 ///< The mission's goal, m.
  bool has_goal = false;
  bool landing = false;                               ///< Full flight: the landing descends (the landing model).
};

class SwarmModelStage {
 public:
  explicit SwarmModelStage(const swarm::ModelParams& params);

  /// A model step is due at t_s.
  bool due(double t_s) const { return t_s + 1e-9 >= next_t_s_; }
  /// Runs the model (output: forces, velocity v_i and r_d, in H; kept in trace()); schedules the next step.
  const swarm::StepOutput& run(const SwarmModelInput& in);

  /// The odometry frame moved by shift_W: the stall watch's start point moves with it.
  void shift(const Vec3& shift_W) { circulation_stall_.since_p_m += shift_W; }
  const swarm::ModelParams& params() const { return params_; }
  /// The model while landing: separation alone within the pair spacing (above).
  const swarm::ModelParams& landing_params() const { return landing_params_; }
  const ModelTrace& trace() const { return trace_; }

 private:
  swarm::ModelParams params_;
  swarm::ModelParams landing_params_;
  double next_t_s_ = -1.0;
  int circulation_sign_ = 0;                   // swarm::circulation_side's memory,
  swarm::CirculationStall circulation_stall_;  // and swarm::circulation_after_stall's.
  ModelTrace trace_;
};

}  // namespace uvswarm::agent
