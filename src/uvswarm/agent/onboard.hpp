// One UAV's whole onboard software, a pipeline of stages in the order of the paper's figure 5
// (DESIGN §3; docs/ARCHITECTURE.md §3), each in its own file with its parameters, state and typed
// input and output:
//
//   1. own state            own_state_stage.hpp      the sample or the estimate (FlightStack::estimate); a ring for delayed detections
//   2. neighbor perception  neighbor_perception.hpp  direct localization or UVDAR -> tracks in W -> the model's neighbors in H, with IDs
//   3. obstacle perception  obstacle_perception.hpp  known circles and lines, or the laser's extraction -> inflated -> virtual particles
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
#include "uvswarm/agent/mission.hpp"
#include "uvswarm/agent/neighbor_perception.hpp"
#include "uvswarm/agent/obstacle_perception.hpp"
#include "uvswarm/agent/own_state_stage.hpp"
#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/agent/swarm_model_stage.hpp"
#include "uvswarm/swarm/model.hpp"

namespace uvswarm::agent {

/// Configuration of one agent, fixed at construction.
struct AgentConfig {
  swarm::ModelParams model;        ///< The swarming model.
  std::vector<Vec3> goals_W;       ///< Goal sequence in the odometry frame (may be empty), m.
  double goal_radius_m = 3.0;      ///< A goal counts as reached within this distance, m (> 0).
  /// A goal is entered only once the own estimate is this much inside goal_radius_m (its navigation
  /// error: with GNSS the estimate is metres off, and the goal counts from the truth), m (>= 0).
  double goal_margin_m = 0.0;
  /// Time from entering a goal before moving on to the next, s (>= 0), spent within goal_radius_m (not
  /// less the margin: a UAV at the edge of the crowd at the goal stays counted while it jostles; leaving
  /// the radius restarts it): the UAVs behind get there too before the first one leaves. At the last
  /// goal (then the UAV lands, at the full flight level) the dwell is within the margin. At an
  /// intermediate goal the dwell lasts on while we still get closer (by 0.1 m within the last third
  /// of it; at most three times as long): a UAV still on its way in goes on in, deeper than its
  /// estimate's error at best. (At the last goal, not: UAVs hovering on in the crowd there came closer,
  /// forest_9 seed 29 1.39 m against 1.75.)
  double goal_dwell_s = 3.0;
  TrackerParams tracker;           ///< Neighbor tracking.
  double obstacle_margin_m = 0.0;  ///< Obstacles are inflated by this much (the UAV's own radius) before
                                   ///< they become virtual particles, m (>= 0).
  /// Altitude band: the commanded velocity never takes the UAV further than this above or below the
  /// current goal's altitude, m (0: off). UVDAR sees neighbors only within about +-50 deg of the
  /// horizon (LED cones, lens, propellers), so a swarm that stacks vertically goes blind.
  double altitude_band_m = 0.0;
  /// Floor: while swarming, the commanded velocity never takes the UAV below this height above the
  /// ground (its own altitude estimate), m (0: off). The 3D model spreads a swarm vertically; a UAV
  /// pushed to a few decimetres can no longer tell a trunk from the ground in its tilted laser scan.
  double min_altitude_m = 0.0;
  /// How the sensors are mounted: fixed to the body (true: their measurements are tilted with it and
  /// taken to H with the own AHRS tilt, OwnState::R_HB) or on a level, stabilized mount (false).
  bool uvdar_body_fixed = false;
  bool lidar_body_fixed = false;
  /// The optional collision-avoidance supervisor (communicates; full flight only): set to turn it on.
  std::optional<SupervisorParams> supervisor;
  int radio_id = -1;  ///< This UAV's priority in the supervisor's messages (the simulator: its index).
  double own_history_s = 1.0;      ///< Own states kept to place delayed detections, s (>= 0).
  double base_rate_hz = 100.0;     ///< Rate at which `step` is called, Hz (> 0).
  /// UVDAR onboard (the uvdar and uvdar-points levels): the frames in SensorFrame::uv go through
  /// this pipeline, its fixes through `uvdar_filter`, and the filter's confirmed tracks are the
  /// neighbors. Without it, SensorFrame::neighbors and `tracker` are used.
  /// Shared and immutable: every agent of a swarm uses the same one, and a pointer keeps the per-agent
  /// state small (an inline config of ~1 KB per agent made the 1000-UAV tick 1.5x slower).
  std::shared_ptr<const uvdar::PipelineConfig> uvdar;
  uvdar::FilterParams uvdar_filter;
  double uvdar_rate_hz = 10.0;     ///< Rate of UVDAR fixes (lambda), Hz (> 0).
  /// A UVDAR track not refreshed is extrapolated with its velocity for at most this long, then held
  /// where it was last believed to be (until the filter's timeout drops it), s (>= 0): a neighbor
  /// hidden by a trunk or the own propellers stays an obstacle without drifting away on a noisy velocity.
  double uvdar_coast_s = 0.5;
  /// 2D laser onboard (the lidar obstacle level): every fresh SensorFrame::scan goes through this
  /// extraction, and its circles and segments are the obstacles (SensorFrame::circles/lines unused).
  /// Shared and immutable, like `uvdar`.
  std::shared_ptr<const lidar::ExtractorParams> lidar;
  /// A garbage scan (lidar::ScanStats::garbage) keeps the previous scan's obstacles for at most this
  /// long, then they are dropped, s (>= 0).
  double lidar_hold_s = 0.5;
  /// The full flight level: SensorFrame::flight goes through this agent's estimator (its estimate is the
  /// own state; SensorFrame::own is unused), the model's command through the MPC, SO(3) and autopilot
  /// to Command::throttle; take-off first, landing after the final goal (agent/flight_stack.hpp).
  /// Shared and immutable, like `uvdar`. Null: the kinematic level.
  std::shared_ptr<const FlightStackConfig> flight;
  double takeoff_altitude_m = 5.0;  ///< Full flight: the height to climb to before swarming (the start altitude), m.
};

class Onboard {
 public:
  explicit Onboard(AgentConfig config);

  /// Processes this tick's sensor frame; returns the command to hold until the next call.
  /// Precondition: frames come in non-decreasing t_s.
  const Command& step(const SensorFrame& frame);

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
  /// The own state the last step used (the estimate at the full flight level).
  const OwnState& own() const { return own_state_.own(); }

 private:
  AgentConfig config_;
  OwnStateStage own_state_;
  NeighborPerception neighbors_;
  ObstaclePerception obstacles_;
  Mission mission_;
  SwarmModelStage model_;
  CommandShaping shaping_;
  std::optional<Supervisor> supervisor_;
  std::unique_ptr<FlightStack> flight_;  // Full flight level.
  std::vector<Vec3> scan_neighbors_H_;   // Scratch: the neighbors at a scan's time, in H.
  Command command_;
};

}  // namespace uvswarm::agent
