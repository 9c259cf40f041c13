#include "uvswarm/agent/onboard.hpp"

namespace uvswarm::agent {

namespace {

// The stages' parameters from the agent's configuration.
OwnStateParams own_state_params(const AgentConfig& c) { return {c.own_history_s, c.base_rate_hz}; }

NeighborPerceptionParams neighbor_params(const AgentConfig& c) {
  NeighborPerceptionParams p;
  p.tracker = c.tracker;
  p.uvdar = c.uvdar;
  p.uvdar_filter = c.uvdar_filter;
  p.uvdar_rate_hz = c.uvdar_rate_hz;
  p.uvdar_coast_s = c.uvdar_coast_s;
  p.uvdar_body_fixed = c.uvdar_body_fixed;
  return p;
}

ObstaclePerceptionParams obstacle_params(const AgentConfig& c) {
  ObstaclePerceptionParams p;
  p.margin_m = c.obstacle_margin_m;
  if (c.flight) {
    p.braking_margin_factor = c.flight->braking_margin_factor;
    p.braking_decel_mps2 = c.flight->constraints.horizontal.a_max;
  }
  p.lidar = c.lidar;
  p.lidar_hold_s = c.lidar_hold_s;
  p.lidar_body_fixed = c.lidar_body_fixed;
  return p;
}

MissionParams mission_params(const AgentConfig& c) {
  return {c.goals_W, c.goal_radius_m, c.goal_margin_m, c.goal_dwell_s, c.takeoff_altitude_m};
}

ShapingParams shaping_params(const AgentConfig& c) {
  ShapingParams p;
  if (c.flight && c.flight->approach_decel_fraction > 0.0) {
    const FlightStackConfig& fc = *c.flight;
    p.approach_decel_mps2 = fc.approach_decel_fraction * fc.constraints.horizontal.a_max;
    p.approach_latency_s = fc.approach_latency_s;
    p.approach_clearance_m = fc.approach_clearance_m;
    p.approach_neighbor_clearance_m = fc.approach_neighbor_clearance_m;
  }
  p.altitude_band_m = c.altitude_band_m;
  p.min_altitude_m = c.min_altitude_m;
  return p;
}

}  // namespace

Onboard::Onboard(AgentConfig config)
    : config_(std::move(config)),
      own_state_(own_state_params(config_)),
      neighbors_(neighbor_params(config_), config_.model),
      obstacles_(obstacle_params(config_)),
      mission_(mission_params(config_)),
      model_(config_.model),
      shaping_(shaping_params(config_), config_.model) {
  if (config_.supervisor) supervisor_.emplace(*config_.supervisor, config_.radio_id);
  if (config_.flight) flight_ = std::make_unique<FlightStack>(*config_.flight, config_.takeoff_altitude_m);
  scan_neighbors_H_.reserve(64);
}

const Command& Onboard::step(const SensorFrame& frame) {
  const double t_s = frame.t_s;
  // 1. Own state: the sample, or at the full flight level the estimator's output.
  const OwnState& own = own_state_.push(t_s, flight_ ? flight_->estimate(frame.flight) : frame.own);
  // 2. Neighbor perception: this tick's detections into the tracks.
  neighbors_.update({.frame = frame, .own = own_state_, .swarming = flight_ && flight_->swarming()});
  // 3. Obstacle perception: this tick's circles and lines (a scan: without our neighbors' returns).
  if (obstacles_.extracts(frame)) neighbors_.predict_H(frame.scan.t_s, own, scan_neighbors_H_);
  obstacles_.update({.frame = frame, .own = own, .neighbors_H = scan_neighbors_H_});
  // (The opt-in supervisor: the radio's messages, our broadcast, the manoeuvre.)
  if (supervisor_) supervisor_->update({.t_s = t_s, .radio = frame.radio, .flight = flight_.get()});

  // 4-6 at the model's rate lambda (at the full flight level: once airborne).
  bool model_ran = false;
  if (model_.due(t_s) && (!flight_ || flight_->swarming())) {
    const bool full = flight_ != nullptr, landing = full && flight_->landing();
    const Vec3 v_own_H = geometry::unrotate_yaw(own.yaw_rad, own.v_W);
    const NeighborList& nb = neighbors_.list({.t_s = t_s, .own = own, .full_flight = full, .landing = landing});
    const auto& particles = obstacles_.particles({.own = own, .v_own_H = v_own_H});
    // 4. Mission: the goal.
    const MissionOutput goal = mission_.update({.t_s = t_s, .own = own, .landing = landing});
    // 5. Swarm model.
    const swarm::StepOutput& out = model_.run({.t_s = t_s, .p_W = own.p_W, .neighbors = nb.neighbors,
                                               .particles = particles, .goal_H = goal.goal_H, .has_goal = goal.has_goal});
    // 6. Command shaping.
    shaping_.shape({.model = out, .own = own, .v_own_H = v_own_H, .circles = obstacles_.circles(),
                    .lines = obstacles_.lines(), .neighbors = nb.neighbors, .has_goal = goal.has_goal,
                    .goal_z_m = goal.goal_W.z(), .landing = landing,
                    .yield = supervisor_ ? supervisor_->yield(t_s, landing) : std::nullopt},
                   command_);
    model_ran = true;
  }
  // 7. Flight stack: land once the final goal was reached and dwelt at; the motors.
  if (flight_) {
    if (mission_.landing_due(t_s)) flight_->request_landing(t_s);
    flight_->control(t_s, command_, model_ran, command_.throttle);
  }
  return command_;
}

}  // namespace uvswarm::agent
