// One UAV's whole onboard software, a pipeline of stages in the order of the paper's figure 5
// (DESIGN §3; docs/ARCHITECTURE.md §3), each in its own file with its parameters, state and typed
// input and output:
//
//   1. own state            own_state_stage.hpp      the sample or the estimate (FlightStack::estimate); a ring for delayed detections
//   2. neighbor perception  neighbor_perception.hpp  direct localization or UVDAR -> tracks in W -> the model's neighbors in H, with IDs
//   3. obstacle perception  obstacle_perception.hpp  known circles and lines, or the laser's extraction -> inflated -> virtual particles
//      (self-check)         health_monitor.hpp       a lost laser, position or camera set starts the failsafe: land where it is (full flight)
//   4. mission              mission.hpp              the goal sequence; the take-off altitude, landing after the final goal
//   5. swarm model          swarm_model_stage.hpp    swarm::step at lambda, with the circulation side's memory
//   6. command shaping      command_shaping.hpp      every limit on the model's velocity, in one documented order -> Command
//   7. flight stack         flight_stack.hpp         (full flight) MPC, SO(3), autopilot -> Command::throttle
// (and, opt-in, the collision-avoidance supervisor's radio: collision_supervisor.hpp). Stages 1-3 run
// every tick, 4-6 at the model's rate (at the full flight level once airborne), 7 every tick.
//
// The boundary of the no-communication invariant (DESIGN §2): `step` takes this agent's own
// SensorFrame and returns its own Command. This target links geometry, swarm, uvdar, lidar and flight
// only (of flight, never the truth's dynamics or the sensor models); it cannot
// see the simulator, the world's truth or another agent (tests/agent/onboard_test.cpp checks it).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "uvswarm/agent/collision_supervisor.hpp"
#include "uvswarm/agent/command_shaping.hpp"
#include "uvswarm/agent/flight_stack.hpp"
#include "uvswarm/agent/health_monitor.hpp"
#include "uvswarm/agent/mission.hpp"
#include "uvswarm/agent/neighbor_perception.hpp"
#include "uvswarm/agent/obstacle_perception.hpp"
#include "uvswarm/agent/own_state_stage.hpp"
#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/agent/swarm_model_stage.hpp"
#include "uvswarm/swarm/model.hpp"

namespace uvswarm::agent {

/// Configuration of one agent, fixed at construction, grouped by stage.
struct AgentConfig {
  OwnStateParams own_state;            ///< 1. Own state.
  NeighborPerceptionParams neighbors;  ///< 2. Neighbor perception.
  ObstaclePerceptionParams obstacles;  ///< 3. Obstacle perception.
  HealthParams health;                 ///< The self-check (acts at the full flight level only).
  MissionParams mission;               ///< 4. Mission.
  swarm::ModelParams model;            ///< 5. The swarming model.
  ShapingParams shaping;               ///< 6. Command shaping.
  /// 7. The full flight level: SensorFrame::flight goes through this agent's estimator (its estimate is
  /// the own state; SensorFrame::own is unused), the shaped command through the MPC, SO(3) and
  /// autopilot to Command::throttle; take-off first, landing after the final goal (flight_stack.hpp).
  /// Shared and immutable, like NeighborPerceptionParams::uvdar. Null: the kinematic level.
  std::shared_ptr<const FlightStackConfig> flight;
  /// The optional collision-avoidance supervisor (communicates; full flight only): set to turn it on.
  std::optional<SupervisorParams> supervisor;
  int radio_id = -1;  ///< This UAV's priority in the supervisor's messages (the simulator: its index).
};

class Onboard {
 public:
  explicit Onboard(AgentConfig config);

  /// Processes this tick's sensor frame; returns the command to hold until the next call.
  /// Precondition: frames come in non-decreasing t_s.
  const Command& step(const SensorFrame& frame);

  /// Replaces the goal sequence (in the odometry frame W, m): the mission restarts at its first goal
  /// (a goal sent to a UAV in flight). Takes effect at the next model step; the other stages keep
  /// their state.
  void set_goals(std::vector<Vec3> goals_W);

  /// Index of the goal the agent is heading to (== goals.size() - 1 once the last is reached).
  int goal_index() const { return mission_.goal_index(); }
  /// True once the last goal was reached (never true without goals).
  bool final_goal_reached() const { return mission_.final_goal_reached(); }
  const ModelTrace& trace() const { return model_.trace(); }
  /// What the model saw at its last step (for recordings, figures and tests): the neighbors (in H)
  /// with the IDs they were perceived under, and the obstacles' virtual particles (in H).
  const std::vector<swarm::Neighbor>& model_neighbors() const { return neighbors_.last_list().neighbors; }
  const std::vector<int>& model_neighbor_ids() const { return neighbors_.last_list().ids; }
  const std::vector<swarm::VirtualParticle>& model_particles() const { return obstacles_.last_particles(); }
  /// The obstacles perceived last (not inflated), in H.
  const std::vector<ObstacleCircle>& obstacle_circles() const { return obstacles_.circles(); }
  const std::vector<ObstacleLine>& obstacle_lines() const { return obstacles_.lines(); }
  const AgentConfig& config() const { return config_; }
  /// The UVDAR pipeline and its neighbor filter (null / empty without UVDAR).
  const uvdar::Pipeline* uvdar_pipeline() const { return neighbors_.uvdar_pipeline(); }
  const uvdar::NeighborFilter& uvdar_filter() const { return neighbors_.uvdar_filter(); }
  /// The laser extraction (null without lidar) and its counts.
  const lidar::Extractor* lidar_extractor() const { return obstacles_.lidar_extractor(); }
  const LidarCounts& lidar_counts() const { return obstacles_.lidar_counts(); }
  /// The flight stack (null at the kinematic level).
  const FlightStack* flight_stack() const { return flight_.get(); }
  /// The supervisor's message broadcast at this step (null when none: not due, or no supervisor).
  const PredictionMessage* broadcast() const { return supervisor_ ? supervisor_->broadcast() : nullptr; }
  /// Avoidance manoeuvres the supervisor started (conflicts after a quiet spell), and whether one is on.
  long avoidance_manoeuvres() const { return supervisor_ ? supervisor_->manoeuvres() : 0; }
  bool avoiding(double t_s) const { return supervisor_ && supervisor_->avoiding(t_s); }
  /// The self-check's failsafe (kNone: none) and when it started, s.
  Failsafe failsafe() const { return health_.failsafe(); }
  double failsafe_t_s() const { return health_.failsafe_t_s(); }
  /// How often the self-check doubted the UV cameras (stopped the UAV until a fix or the verdict).
  int cameras_doubts() const { return health_.cameras_doubts(); }
  /// The own state the last step used (the estimate at the full flight level).
  const OwnState& own() const { return own_state_.own(); }

 private:
  AgentConfig config_;
  OwnStateStage own_state_;
  NeighborPerception neighbors_;
  ObstaclePerception obstacles_;
  HealthMonitor health_;
  Mission mission_;
  SwarmModelStage model_;
  CommandShaping shaping_;
  std::optional<Supervisor> supervisor_;
  std::unique_ptr<FlightStack> flight_;  // Full flight level.
  std::vector<Vec3> scan_neighbors_H_;   // Scratch: the neighbors at a scan's time, in H.
  Command command_;
};

}  // namespace uvswarm::agent
