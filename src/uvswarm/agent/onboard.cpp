#include "uvswarm/agent/onboard.hpp"

#include <optional>
#include <utility>

namespace uvswarm::agent {

Onboard::Onboard(AgentConfig config)
    : config_(std::move(config)),
      own_state_(config_.own_state),
      neighbors_(config_.neighbors, config_.model),
      obstacles_(config_.obstacles),
      health_(config_.health),
      mission_(config_.mission),
      model_(config_.model),
      shaping_(config_.shaping, config_.model) {
  if (config_.supervisor) supervisor_.emplace(*config_.supervisor, config_.radio_id);
  if (config_.flight) flight_ = std::make_unique<FlightStack>(*config_.flight, config_.mission.takeoff_altitude_m);
  scan_neighbors_H_.reserve(64);
}

void Onboard::set_goals(std::vector<Vec3> goals_W) {
  config_.mission.goals_W = std::move(goals_W);
  mission_ = Mission(config_.mission);
}

const Command& Onboard::step(const SensorFrame& frame) {
  const double t_s = frame.t_s;
  // 1. Own state: the sample, or at the full flight level the estimator's output.
  const OwnState& sample = flight_ ? flight_->estimate(frame.flight) : frame.own;
  if (flight_ && flight_->frame_shift_W() != Vec3::Zero()) {
    // The estimator re-initialised (a GNSS jump): W moved, and what every stage keeps in it too.
    own_state_.shift(flight_->frame_shift_W());
    neighbors_.shift(flight_->frame_shift_W());
    model_.shift(flight_->frame_shift_W());
  }
  const OwnState& own = own_state_.push(t_s, sample);
  // 2. Neighbor perception: this tick's detections into the tracks.
  neighbors_.update({.frame = frame, .own = own_state_, .swarming = flight_ && flight_->swarming()});
  // 3. Obstacle perception: this tick's circles and lines (a scan: without our neighbors' returns).
  if (obstacles_.extracts(frame)) neighbors_.predict_H(frame.scan.t_s, own, scan_neighbors_H_);
  obstacles_.update({.frame = frame, .own = own, .neighbors_H = scan_neighbors_H_});
  // The self-check. At the full flight level a failure lands the UAV where it is (health_monitor.hpp):
  // without the laser or the cameras straight down (a sideways move would be blind to the obstacles
  // or the neighbors); without a position by the landing model, no pad (the relative senses still keep
  // it apart; a held position would drift with the dead reckoning, blind to the neighbors).
  const uvdar::Pipeline* pipeline = neighbors_.uvdar_pipeline();
  const bool uvdar = pipeline != nullptr;
  int markers = 0;
  for (int c = 0; uvdar && c < pipeline->cameras(); ++c) markers += static_cast<int>(pipeline->last_points(c).size());
  const lidar::Extractor* laser = obstacles_.lidar_extractor();
  // Not from the landing's final descent on: the UAV already goes straight down with its position
  // held, as every failsafe would have it (and its laser, a few centimetres up, may see nothing).
  if (!(flight_ && flight_->final_descent()))
    health_.update({.frame = frame, .circles = obstacles_.circles(),
                    .segments = laser ? std::span(laser->segments()) : std::span<const lidar::ExtractedSegment>(),
                    .tracks = uvdar ? std::span(neighbors_.uvdar_filter().tracks()) : std::span<const uvdar::NeighborTrack>(),
                    .confirm_hits = uvdar ? neighbors_.uvdar_filter().params().confirm_hits : 0,
                    .markers = markers,
                    .estimator = flight_ ? &flight_->estimator_state() : nullptr});
  if (flight_ && health_.failsafe() != Failsafe::kNone) {
    mission_.land_here();
    flight_->land_now(t_s, /*hold_position=*/health_.failsafe() != Failsafe::kPositionLost);
  }
  // (The opt-in supervisor: the radio's messages, our broadcast, the manoeuvre.)
  if (supervisor_) supervisor_->update({.t_s = t_s, .radio = frame.radio, .flight = flight_.get()});

  // 4-6 at the model's rate lambda (at the full flight level: once airborne).
  bool model_ran = false;
  if (model_.due(t_s) && (!flight_ || flight_->swarming())) {
    const bool full = flight_ != nullptr, landing = full && flight_->landing();
    // Cameras in doubt (health_monitor.hpp): stop where we are until a fix or the verdict.
    const bool stop = full && !landing && health_.cameras_doubted();
    const Vec3 v_own_H = geometry::unrotate_yaw(own.yaw_rad, own.v_W);
    // Stages 2 and 3 at this step: the neighbors and the obstacles' particles, in H.
    // Until the landing descends (over its pad) the UAV flies to the pad as to a goal, at its height:
    // the flight model, neighbors in 3D.
    const bool descending = landing && mission_.descending();
    const NeighborList& nb = neighbors_.list({.t_s = t_s, .own = own, .full_flight = full, .landing = descending});
    const auto& particles = obstacles_.particles({.own = own, .v_own_H = v_own_H});
    // 4. Mission: the goal.
    const MissionOutput goal = mission_.update({.t_s = t_s, .own = own, .landing = landing});
    // 5. Swarm model.
    const swarm::StepOutput& out = model_.run({.t_s = t_s, .p_W = own.p_W, .neighbors = nb.neighbors,
                                               .particles = particles, .goal_H = goal.goal_H, .has_goal = goal.has_goal,
                                               .landing = descending});
    // 6. Command shaping.
    shaping_.shape({.model = out, .own = own, .v_own_H = v_own_H, .circles = obstacles_.circles(),
                    .lines = obstacles_.lines(), .neighbors = nb.neighbors, .has_goal = goal.has_goal,
                    .goal_z_m = goal.goal_W.z(), .landing = landing,
                    .yield = stop ? std::optional<Yield>(Yield{.slow_factor = 0.0, .z_m = own.p_W.z()})
                             : supervisor_ ? supervisor_->yield(t_s, landing) : std::nullopt},
                   command_);
    if (landing) flight_->hold_descent(!mission_.descending());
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
