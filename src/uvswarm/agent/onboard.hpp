// One UAV's whole onboard software: direct localization -> neighbor tracks, obstacle
// perception -> virtual particles, the swarming model, goal navigation -> flight command (at the
// full flight level: own-state estimation first, and the flight stack down to motor throttles).
//
// The boundary of the no-communication invariant (DESIGN §2): `step` takes this agent's own
// SensorFrame and returns its own Command. This target links geometry, swarm, uvdar, lidar and flight
// only (of flight, never the truth's dynamics or the sensor models); it cannot
// see the simulator, the world's truth or another agent (tests/agent/onboard_test.cpp checks it).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "uvswarm/agent/approach_cap.hpp"
#include "uvswarm/agent/collision_supervisor.hpp"
#include "uvswarm/agent/flight_stack.hpp"
#include "uvswarm/agent/neighbor_tracker.hpp"
#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/lidar/extraction.hpp"
#include "uvswarm/swarm/model.hpp"
#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/uvdar/pipeline.hpp"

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

/// What the onboard extraction saw over the run (the lidar level).
struct LidarCounts {
  long scans = 0;            ///< Scans extracted.
  long garbage_scans = 0;    ///< Of which unusable (warnings: all NaN, all out of range, a bad header...).
  long invalid_returns = 0;  ///< NaN, too-close and out-of-range beams, summed over the scans.
  long neighbor_groups = 0;  ///< Point groups dropped as tracked neighbors.
  long circles = 0;          ///< Circles output, summed over the scans.
  long lines = 0;            ///< Lines output, summed over the scans.
};

/// Introspection of the last model step (for recording and figures; not used by the loop).
struct ModelTrace {
  double t_s = -1.0;       ///< Time of the last model step, s (-1: none yet).
  swarm::StepOutput out;   ///< Forces and velocity of the last model step (in H).
  int neighbors = 0;       ///< Neighbors the model used.
  int obstacles = 0;       ///< Virtual particles the model used.
};

class Onboard {
 public:
  explicit Onboard(AgentConfig config);

  /// Processes this tick's sensor frame; returns the command to hold until the next call.
  /// Precondition: frames come in non-decreasing t_s.
  const Command& step(const SensorFrame& frame);

  /// Index of the goal the agent is heading to (== goals.size() - 1 once the last is reached).
  int goal_index() const { return goal_index_; }
  /// True once the last goal was reached (never true without goals).
  bool final_goal_reached() const { return final_reached_; }
  const ModelTrace& trace() const { return trace_; }
  /// What the model saw at its last step (for recordings, figures and tests): the neighbors (in H)
  /// with the IDs they were perceived under, and the obstacles' virtual particles (in H).
  const std::vector<swarm::Neighbor>& model_neighbors() const { return neighbors_; }
  const std::vector<int>& model_neighbor_ids() const { return neighbor_ids_; }
  const std::vector<swarm::VirtualParticle>& model_particles() const { return particles_; }
  const AgentConfig& config() const { return config_; }
  /// The UVDAR pipeline and its neighbor filter (null / empty without UVDAR).
  const uvdar::Pipeline* uvdar_pipeline() const { return pipeline_.get(); }
  const uvdar::NeighborFilter& uvdar_filter() const { return filter_; }
  /// The laser extraction (null without lidar) and its counts.
  const lidar::Extractor* lidar_extractor() const { return extractor_.get(); }
  const LidarCounts& lidar_counts() const { return lidar_counts_; }
  /// The flight stack (null at the kinematic level).
  const FlightStack* flight_stack() const { return flight_.get(); }
  /// The supervisor's message broadcast at this step (null when none: not due, or no supervisor).
  const PredictionMessage* broadcast() const { return broadcast_fresh_ ? &broadcast_ : nullptr; }
  /// Avoidance manoeuvres the supervisor started (conflicts after a quiet spell), and whether one is on.
  long avoidance_manoeuvres() const { return avoidance_manoeuvres_; }
  bool avoiding(double t_s) const { return t_s < avoid_until_s_; }
  /// The own state the last step used (the estimate at the full flight level).
  const OwnState& own() const { return own_; }

 private:
  const OwnState& own_at(double t_s) const;
  void run_model(const SensorFrame& frame);
  void extract_obstacles(const SensorFrame& frame);
  void remember_grounded(bool landing);  // Full flight: landed neighbors.
  // Calls f(id, p_W, v_W, t_s, coast_s) for each neighbor track the agent trusts: the UVDAR filter's
  // confirmed tracks (coasting uvdar_coast_s), else the direct-localization tracker's (tracker_coast_s).
  template <class F>
  void for_each_track(double tracker_coast_s, F&& f) const;

  AgentConfig config_;
  std::optional<ApproachCap> approach_cap_;  // Full flight with flight.approach_decel > 0 (from config_).
  NeighborTracker tracker_;
  std::unique_ptr<uvdar::Pipeline> pipeline_;
  uvdar::NeighborFilter filter_;
  double next_uvdar_t_s_ = -1.0;
  std::vector<double> history_t_s_;       // Ring buffer of own-state times.
  std::vector<OwnState> history_;         // Ring buffer of own states.
  std::size_t history_next_ = 0, history_size_ = 0;
  std::vector<ObstacleCircle> circles_;   // Last obstacle perception output.
  std::vector<ObstacleLine> lines_;
  std::unique_ptr<lidar::Extractor> extractor_;
  LidarCounts lidar_counts_;
  std::vector<Vec3> neighbors_scan_H_;   // Scratch: neighbor estimates at the scan's time, in H.
  double lidar_good_t_s_ = -1e300;       // Time of the last usable scan.
  std::vector<swarm::Neighbor> neighbors_;           // Scratch, reused every model step.
  std::vector<int> neighbor_ids_;                    // Their IDs (parallel to neighbors_).
  struct Grounded { int id; Vec3 p_W; };
  std::vector<Grounded> grounded_;                   // Neighbors seen resting on the ground (full flight).
  double swarm_start_t_s_ = -1.0;                    // When we started swarming (full flight; -1: not yet), s.
  std::vector<swarm::VirtualParticle> particles_;    // Scratch.
  double next_model_t_s_ = -1.0;
  // The supervisor (config_.supervisor): latest message heard per sender, our own last broadcast,
  // and the manoeuvre in force.
  void supervise(const SensorFrame& frame);
  std::vector<PredictionMessage> heard_;
  PredictionMessage broadcast_;
  bool broadcast_fresh_ = false;
  double next_broadcast_t_s_ = -1.0;
  double avoid_until_s_ = -1.0;
  double avoid_z_m_ = 0.0;
  long avoidance_manoeuvres_ = 0;
  int circulation_sign_ = 0;        // Side obstacles are circulated on (swarm::circulation_side).
  swarm::CirculationStall circulation_stall_;  // Stall watch of that side (swarm::circulation_after_stall).
  int goal_index_ = 0;
  double goal_entered_t_s_ = -1.0;  // When we entered the current goal's radius (-1: outside).
  double goal_closest_m_ = 0.0;     // Our closest estimated distance to it since then, m,
  double goal_closer_t_s_ = -1.0;   // and when it last improved by 0.1 m, s.
  bool dwelt(double t_s) const;     // The dwell at the current (intermediate) goal is over.
  bool final_reached_ = false;
  Command command_;
  ModelTrace trace_;
  std::unique_ptr<FlightStack> flight_;  // Full flight level.
  OwnState own_;                         // This tick's own state (frame.own, or the estimate).
};

}  // namespace uvswarm::agent
