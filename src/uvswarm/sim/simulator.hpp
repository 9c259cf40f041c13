// The simulator: truth state, the multi-rate schedule, sensor synthesis, the kinematic flight
// level, metrics. `Simulator` holds the immutable Scenario and the mutable SimState apart.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "uvswarm/agent/onboard.hpp"
#include "uvswarm/sim/flight_sim.hpp"
#include "uvswarm/sim/grid.hpp"
#include "uvswarm/sim/lidar_sensor.hpp"
#include "uvswarm/sim/perception.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/sim/thread_pool.hpp"
#include "uvswarm/sim/uv_sensor.hpp"

namespace uvswarm::sim {

/// Truth of every UAV, structure of arrays (index = agent id).
struct SimState {
  double t_s = 0.0;             ///< Simulated time, s.
  long tick = 0;                ///< Base ticks done.
  std::vector<Vec3> p_W;        ///< Positions, m.
  std::vector<Vec3> v_W;        ///< Velocities, m/s.
  std::vector<double> yaw_rad;  ///< Headings, rad.
  /// Tilts: the attitude of each body in its heading frame H (R_WB = Rz(yaw) R_HB). Identity at the
  /// kinematic level (level flight); at the full level the rigid body's, which the UV cameras and the
  /// laser are synthesized with.
  std::vector<Mat3> R_HB;
};

/// One row of metrics.csv.
struct MetricsRow {
  double t_s = 0.0;
  double mean_uav_distance_m = 0.0;    ///< Mean over all pairs, m.
  double min_uav_distance_m = 0.0;     ///< Minimum over all pairs, m.
  double mean_nearest_neighbor_m = 0.0;  ///< Mean over UAVs of the distance to the nearest other UAV, m.
  double min_obstacle_distance_m = 0.0;///< Minimum over UAVs of the distance to an obstacle solid, m.
  double deviation_energy = 0.0;       ///< Normalized alpha-lattice deviation energy.
  double order = 0.0;                  ///< SwarmLab order.
  std::optional<double> union_value;   ///< SwarmLab union (at the connectivity rate).
  std::optional<double> connectivity;  ///< lambda_2 / N (at the connectivity rate).
  double goal_reached_fraction = 0.0;  ///< Fraction of (UAV, goal) pairs reached so far.
};

/// The full flight level's part of a run's report (summary.json "flight_stack").
struct FlightSummary {
  int took_off = 0;                   ///< UAVs that reached their start altitude.
  int landed = 0;                     ///< UAVs that landed (after the final goal).
  double takeoff_time_max_s = 0.0;    ///< Latest take-off completion, s.
  double estimator_rmse_m = 0.0;      ///< 3D position RMSE of the onboard estimates against the truth (all UAVs, valid ticks), m.
  double estimator_horizontal_rmse_m = 0.0;  ///< Its horizontal part (dominated by the GNSS bias), m.
  double estimator_vertical_rmse_m = 0.0;    ///< Its vertical part, m.
  double estimator_velocity_rmse_mps = 0.0;  ///< 3D velocity RMSE, m/s.
  double estimator_bias_corrected_rmse_m = 0.0;  ///< Against truth + the GNSS bias of the moment (lateral): the estimator's own error, m.
  long mpc_solves = 0;                ///< Axis QPs solved (all UAVs).
  double mpc_mean_iterations = 0.0;   ///< Interior-point iterations per axis QP.
  int mpc_max_iterations = 0;
  long mpc_inexact = 0, mpc_failures = 0, mpc_softened = 0;
  long radio_messages = 0;            ///< Supervisor messages broadcast (flight.collision_avoidance; 0 otherwise).
  long avoidance_manoeuvres = 0;      ///< Manoeuvres the supervisors started.
};

/// What a finished run reports (summary.json).
struct RunSummary {
  int collisions_uav_uav = 0;        ///< Times a pair came closer than 2 body radii (a contact counts once).
  int collisions_uav_obstacle = 0;   ///< Times a UAV came closer than its body radius to an obstacle.
  int collisions_uav_ground = 0;     ///< Times a UAV in flight came down to the ground other than to land.
  double min_uav_distance_m = 0.0;   ///< Minimum pairwise distance over the run, m.
  double mean_uav_distance_m = 0.0;  ///< Time average of the mean pairwise distance, m.
  double min_obstacle_distance_m = 0.0;  ///< Minimum UAV-obstacle distance over the run, m (inf: none).
  double goal_reached_fraction = 0.0;    ///< Fraction of (UAV, goal) pairs reached.
  std::optional<double> time_to_goal_s;  ///< When the last UAV reached the last goal.
  double order = 0.0;                ///< Time average of the order metric.
  double deviation_energy = 0.0;     ///< Time average of the deviation energy.
  double lattice_spacing_m = 0.0;    ///< d used by the deviation energy, m.
  double settled_spacing_m = 0.0;    ///< Measured spacing: mean nearest-neighbor distance over the last 20 % of the run, m.
  std::optional<double> mean_horizontal_accel_mps2;  ///< Mean over UAVs of ∫|Δv_xy/dt| dt / airborne time (truth, per tick), m/s² (null: none airborne).
  std::optional<double> path_ratio;  ///< Mean over UAVs of horizontal path length / progress toward the goals, to the final goal or the end; 1: straight (null: no goals, or no UAV with >= 1 m of progress).
  double sim_time_s = 0.0;
  int numerical_warnings = 0;        ///< Non-finite commands replaced by hover (agent-ticks).
  long uv_frames = 0;                ///< UV camera frames taken (uvdar levels; all agents and cameras).
  long uv_frames_lost = 0;           ///< Of which lost (perception.neighbors.uvdar.frame_drop).
  long uv_frames_with_sun = 0;       ///< Of which had the sun's disk in view.
  long lidar_scans = 0;              ///< Laser scans synthesized (lidar level; all agents).
  long lidar_injected_garbage = 0;   ///< Of which replaced by garbage (perception.obstacles.lidar.garbage).
  agent::LidarCounts lidar;          ///< What the agents' extraction saw, summed (garbage_scans: the warnings).
  FlightSummary flight;              ///< Full flight level only.
  FaultCounts faults;                ///< What the scenario's faults injected (summary.json "faults").
  /// Per UAV that started a failsafe or missed a goal: why (summary.json "agents_why"), in agent order.
  struct AgentWhy {
    int agent = 0;
    int goals_reached = 0;
    std::string failsafe;             ///< to_string(Failsafe), or empty.
    double failsafe_t_s = -1.0;
    std::string why;                  ///< One line: "landed after position lost at 41.2 s", ...
  };
  std::vector<AgentWhy> agents_why;
  int cameras_doubted = 0;           ///< Doubts of the UV cameras over all UAVs (summary.json "self_check").
};

class Simulator;

/// Agent i's configuration as the simulator builds it: the scenario's, with (full flight) its own
/// take-off altitude and radio priority. A software-in-the-loop node resolves its agent with it.
agent::AgentConfig agent_config(const Scenario& scenario, int i);

/// What the simulator reads of an agent besides its command: the full flight level's estimate (for
/// the estimator's error against the truth) and the counters of the run's report.
struct AgentStatus {
  flight::FlightEstimate estimate;        ///< The estimate the command was made from (valid: full flight, initialised).
  std::optional<double> takeoff_done_s;   ///< Full flight: when the take-off was complete, s.
  std::optional<double> landed_s;         ///< Full flight: when it landed, s.
  bool landing = false;                   ///< Full flight: it is landing or has landed.
  flight::MpcStats mpc;                   ///< Full flight: the MPC's counters.
  long avoidance_manoeuvres = 0;          ///< The supervisor's manoeuvres.
  agent::LidarCounts lidar;               ///< The laser extraction's counts.
  agent::Failsafe failsafe = agent::Failsafe::kNone;  ///< The self-check's failsafe (health_monitor.hpp),
  double failsafe_t_s = -1.0;             ///< and when it started, s.
  double frame_jump_m = 0.0;              ///< Full flight: the largest jump of the odometry frame (FlightStack::frame_shift_W), m,
  double frame_jump_t_s = -1.0;           ///< and when, s.
  int cameras_doubts = 0;                 ///< The self-check's doubts of the UV cameras (Onboard::cameras_doubts).
};
/// The status of an in-process agent.
AgentStatus status_of(const agent::Onboard& a);

/// Runs the agents outside the simulator (software-in-the-loop: sim/ knows no transport). Each
/// tick the simulator hands over every agent's frame and takes back every agent's command of that
/// very tick, with its status: lockstep.
class AgentLink {
 public:
  virtual ~AgentLink() = default;
  /// Blocks until commands[i] and status[i] of every agent answer frames[i] of `tick`; throws
  /// std::runtime_error when an agent cannot answer.
  virtual void exchange(long tick, const std::vector<agent::SensorFrame>& frames, std::vector<agent::Command>& commands,
                        std::vector<AgentStatus>& status) = 0;
};

/// Receives outputs as the run goes (the recorder writes files; tests keep rows).
struct RunObserver {
  virtual ~RunObserver() = default;
  virtual void on_trajectory(const SimState&) {}
  /// Called right after on_trajectory, with read access to the whole simulation (every agent's
  /// onboard state and the sensors' truth): for recordings of what the agents perceived.
  virtual void on_sample(const Simulator&) {}
  virtual void on_metrics(const MetricsRow&) {}
  virtual void on_progress(double /*fraction*/) {}
};

class Simulator {
 public:
  /// `threads` >= 1. The scenario must outlive the simulator. With `link` (which must outlive it
  /// too), the agents are stepped through it instead of in process; `onboard(i)` then holds
  /// agent i unstepped, and observers get no on_sample.
  Simulator(const Scenario& scenario, int threads, AgentLink* link = nullptr);
  /// A temporary scenario would not outlive it: refused at compile time.
  Simulator(Scenario&& scenario, int threads, AgentLink* link = nullptr) = delete;

  /// Runs the whole scenario.
  RunSummary run(RunObserver* observer = nullptr);

  /// Advances one base tick (exposed for tests). With `sample`, calls its on_sample once every
  /// agent has decided for this tick and before anything moves: the state is still the one the
  /// agents sensed, so a recorder sees each estimate beside the truth of the same instant.
  void step(RunObserver* sample = nullptr);

  const Scenario& scenario() const { return sc_; }

  const SimState& state() const { return state_; }
  const agent::Onboard& onboard(int i) const { return agents_[i]; }
  /// The last sensor frame of agent i (for figures and tests). Its UV images (uvdar level) are
  /// there only after keep_uv_images(): by default each agent's are rendered into scratch memory.
  const agent::SensorFrame& sensor_frame(int i) const { return frames_[i]; }
  /// Keep every agent's UV frames rendered in its own buffers, for sensor_frame().
  void keep_uv_images() {
    if (uv_) uv_->keep_images(true);
  }
  /// The UV camera simulation (null unless neighbors are uvdar or uvdar-points).
  const UvSensorSim* uv_sensor() const { return uv_.get(); }
  /// The laser simulation (null unless obstacles are lidar).
  const LidarSensorSim* lidar_sensor() const { return lidar_.get(); }
  /// The rigid bodies and flight sensors (null unless flight is full).
  const FlightSim* flight_sim() const { return flight_.get(); }

 private:
  void sense_and_decide(int begin, int end, bool neighbor_tick, bool obstacle_tick);
  // The numerical-fault guard, and (full flight) the estimate's error: agent i's command of this tick.
  void accept_command(int i, agent::Command cmd, const flight::FlightEstimate* estimate);
  void fly(int begin, int end);
  void check_contacts();
  void track_smoothness();  // After check_contacts: this tick's goal progress closes the legs.
  MetricsRow compute_metrics(bool costly);
  double goal_reached_fraction() const;  // (UAV, goal) pairs reached so far / all pairs (1 without goals).

  const Scenario& sc_;
  ThreadPool pool_;
  ObstacleIndex obstacles_;
  SimState state_;
  std::vector<agent::Onboard> agents_;
  std::vector<agent::SensorFrame> frames_;
  std::vector<agent::Command> commands_;
  AgentLink* link_ = nullptr;               // Software-in-the-loop: the agents are elsewhere.
  std::vector<agent::Command> remote_commands_;
  std::vector<AgentStatus> remote_status_;  // The agents' status as of the last exchange.
  // flight.collision_avoidance: the supervisor's radio (an ideal broadcast: every message reaches every
  // other UAV one tick later). The only communication, and only when the scenario asks for it.
  std::vector<agent::PredictionMessage> radio_inbox_, radio_outbox_;
  long radio_messages_ = 0;
  void relay_radio();
  std::vector<world::Rng> neighbor_rng_;
  struct Pending { double deliver_t_s; agent::NeighborDetection det; };
  std::vector<std::vector<Pending>> pending_;   // Detections in flight (latency), per agent.
  std::vector<std::vector<agent::NeighborDetection>> scratch_;  // Per agent.
  UniformGrid perception_grid_, contact_grid_, metric_grid_, uv_grid_;
  std::unique_ptr<ObstacleIndex> uv_obstacles_;  // Obstacles within the UV cameras' range.
  std::unique_ptr<UvSensorSim> uv_;
  std::unique_ptr<LidarSensorSim> lidar_;
  UniformGrid lidar_grid_;  // Every UAV, on obstacle ticks at the lidar level (bodies in the scans).
  long neighbor_period_ticks_, obstacle_period_ticks_;
  std::unique_ptr<FlightSim> flight_;  // Full flight level.
  struct EstimateError { double p2 = 0, h2 = 0, z2 = 0, v2 = 0, c2 = 0; long n = 0; };
  std::vector<EstimateError> estimate_error_;  // Per agent.

  // Run bookkeeping.
  std::vector<int> goals_reached_;              // Per agent: goals of the sequence reached (truth).
  std::vector<char> in_obstacle_contact_;
  std::vector<char> on_ground_;                 // Per agent (truth): at rest on the ground,
  std::vector<int> ground_touches_;             // and how often it came down to it from flight.
  std::vector<std::uint64_t> uav_contacts_, uav_contacts_next_;  // Sorted pair keys in contact.
  std::vector<int> nonfinite_;             // Per agent: non-finite commands replaced.
  // Per agent, from the truth: the summary's smoothness (RunSummary::mean_horizontal_accel_mps2, path_ratio).
  struct Smoothness {
    Vec3 p_prev_W, v_prev_W;        // The truth one tick earlier, m, m/s.
    double accel_integral_mps = 0;  // ∫|a_h| dt over the airborne ticks, m/s.
    double airborne_s = 0;          // Their duration, s.
    double path_m = 0;              // Horizontal path length until the final goal, m.
    double progress_m = 0;          // Horizontal progress toward the goals over the closed legs, m.
    Vec3 leg_start_W;               // Where the open leg (goal `legs_closed`) began, m.
    int legs_closed = 0;            // Legs ended by reaching their goal.
  };
  std::vector<Smoothness> smoothness_;
  RunSummary summary_;
  double lattice_spacing_m_;
};

}  // namespace uvswarm::sim
