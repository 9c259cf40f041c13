// The onboard half of the `full` flight level (docs/flight.md, "Integration"): one UAV's estimator,
// MPC tracker, SO(3) controller and autopilot, and its flight phases (on the ground, take-off,
// swarming, landing, landed).
//
// Per 10 ms tick, called by Onboard:
//   estimate(FlightSensors)  -> the own state (OwnState) the swarm model, the neighbor tracker and
//                               UVDAR tracking use (never the truth);
//   control(swarm Command)   -> MPC reference -> SO(3) -> autopilot -> motor throttles.
// The swarm model's setpoint r_k = r_{k-1} + r_d (Command::p_ref_W) and its velocity v_i become the
// MPC's reference trajectory r_k + v_i min(t - 1/lambda, T_lead) sampled at the horizon's node times:
// r_k is where the model wants the UAV one model period from now; the MPC flies through it at v_i and
// plans to stop T_lead (0.7 s) later, so the speed it reaches is one it can brake from within the
// horizon it is shown: not the plain setpoint r_k (REFERENCE), to which it brakes every period and
// crawls, nor an unbounded extrapolation, a speed it cannot brake from in the room the model leaves
// before a wall. The measurements: docs/flight.md, "Integration".
//
// Phases: kGround (motors idle) until the estimate is valid and `takeoff_delay_s` has passed; kTakeoff:
// the MPC's target is the take-off point at `takeoff_altitude_m` (the agent's start altitude, a
// mission parameter like the goals); kSwarm once within `takeoff_tolerance_m` of it and slower than
// 0.3 m/s; kLanding on request (Onboard: after the final goal was reached and dwelt): the swarm model
// keeps the UAV apart from its neighbors laterally and heads for its pad, the height follows a descent at `landing_speed_mps`
// to `touchdown_target_m` below the ground, and below `final_descent_height_m` the horizontal position
// is held where it was (no sliding touchdown); kLanded once the estimate has been within
// `touchdown_height_m` of the ground for `touchdown_time_s`: motors idle for good. The descent
// waits while hold_descent(true): the UAV flies to its landing pad at its height first.
// No heap allocation per tick (scratch sized at construction).
#pragma once

#include <optional>
#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/flight/autopilot.hpp"
#include "uvswarm/flight/estimator.hpp"
#include "uvswarm/flight/mpc.hpp"
#include "uvswarm/flight/so3_controller.hpp"

namespace uvswarm::agent {

/// Configuration of the onboard flight stack (shared by every agent of a swarm, immutable).
struct FlightStackConfig {
  flight::AirframeParams airframe = flight::f550();                     ///< What the controllers assume.
  flight::ConstraintSet constraints = flight::ConstraintSet::medium();  ///< The MPC's limits.
  flight::EstimatorParams estimator;        ///< altitude_from_range: whether the UAV carries a range finder.
  flight::MpcParams mpc;
  flight::RateControllerParams rate;
  double dt_s = 0.01;                       ///< Tick, s (the estimator's and the MPC's step).
  double model_period_s = 0.1;              ///< 1/lambda of the swarm model, s.
  double takeoff_delay_s = 1.0;             ///< On the ground with a valid estimate before climbing, s.
  double takeoff_tolerance_m = 0.3;         ///< Take-off done within this of the start altitude, m.
  double landing_speed_mps = 0.5;           ///< Descent speed of the landing, m/s (> 0).
  double touchdown_target_m = -0.3;         ///< Height the landing descends to (below the ground: the thrust drops), m.
  /// Below this estimated height the landing holds its horizontal position, m. Low: a neighbor landed
  /// d beside us enters the cameras' view (about 50 deg below the horizon) only below d tan 50 deg,
  /// 1.2 m for d = 1 m, and the separation needs the descent from there to act on it.
  double final_descent_height_m = 0.5;
  double touchdown_height_m = 0.15;         ///< Landed after `touchdown_time_s` below this estimated height, m.
  double touchdown_time_s = 1.0;            ///< s.
  bool land = true;                         ///< Land after the final goal (false: hover there).
  /// The MPC's reference follows the model's velocity for at most this long, then holds (see the file
  /// comment), s (> 0).
  double trajectory_lead_s = 0.7;
};

enum class FlightPhase { kGround, kTakeoff, kSwarm, kLanding, kLanded };

class FlightStack {
 public:
  FlightStack(const FlightStackConfig& config, double takeoff_altitude_m);

  /// Runs the estimator on this tick's samples; returns the own state (zero until valid).
  const OwnState& estimate(const flight::FlightSensors& sensors);
  /// Advances the phase and the controllers; `swarm` is the model's last command, `model_ran` whether
  /// it was updated this tick. Writes the motor throttles (idle on the ground).
  void control(double t_s, const Command& swarm, bool model_ran, flight::MotorVector& throttle);
  /// Starts the landing (from kSwarm; ignored otherwise or when the config says not to land).
  void request_landing(double t_s);
  /// The failsafe's landing: request_landing, at the fastest descent the MPC can brake from within
  /// final_descent_height_m, sqrt(2 a_max,z h) (1 m/s: the less time flown on a failed sensor the
  /// better); with `hold_position` the horizontal position held from now on (the final descent's
  /// hold at any height: the UAV stops and goes straight down).
  void land_now(double t_s, bool hold_position);
  /// While landing above final_descent_height_m: `hold` stops the descent at the height it has
  /// (Onboard: not yet over the landing pad, Mission::descending); false resumes it.
  void hold_descent(bool hold);

  /// How far the odometry frame W moved at this tick's estimate (an estimator axis re-initialised at
  /// a measurement outside its gate, e.g. a GNSS jump; zero otherwise), m. The stack shifts what it
  /// keeps in W; Onboard shifts the other stages' memories.
  const Vec3& frame_shift_W() const { return frame_shift_W_; }
  /// The largest such shift so far (m; 0: none) and when, s.
  double largest_frame_shift_m() const { return largest_shift_m_; }
  double largest_frame_shift_t_s() const { return largest_shift_t_s_; }
  FlightPhase phase() const { return phase_; }
  /// The swarm model drives the UAV (swarming or landing).
  bool swarming() const { return phase_ == FlightPhase::kSwarm || phase_ == FlightPhase::kLanding; }
  bool landing() const { return phase_ == FlightPhase::kLanding; }
  /// In the landing's final descent (below final_descent_height_m, straight down), or landed.
  bool final_descent() const { return (landing() && final_descent_) || phase_ == FlightPhase::kLanded; }
  const flight::FlightEstimate& flight_estimate() const { return estimate_; }
  const flight::MpcStats& mpc_stats() const { return mpc_.stats(); }
  /// The MPC's predicted positions step_s, 2 step_s, ... ahead (the supervisor's message), m.
  void predict_positions(double step_s, std::span<Vec3> out) const { mpc_.predict_positions(step_s, out); }
  const flight::EstimatorState& estimator_state() const { return estimator_state_; }
  std::optional<double> takeoff_done_s() const { return takeoff_done_s_; }
  std::optional<double> landed_s() const { return landed_s_; }

 private:
  void idle(flight::MotorVector& throttle);

  FlightStackConfig config_;
  double takeoff_altitude_m_;
  flight::Estimator estimator_;
  flight::So3Controller so3_;
  flight::Autopilot autopilot_;
  flight::MpcTracker mpc_;
  flight::EstimatorState estimator_state_;
  flight::FlightEstimate estimate_;
  flight::So3State so3_state_;
  flight::So3Output so3_out_;
  flight::AutopilotState autopilot_state_;
  flight::AutopilotOutput autopilot_out_;
  Vec3 gyro_B_ = Vec3::Zero();
  OwnState own_;
  FlightPhase phase_ = FlightPhase::kGround;
  double valid_since_s_ = -1.0;
  double touchdown_since_s_ = -1.0;
  double heading_rad_ = 0.0;         // Held from take-off on.
  Vec3 takeoff_W_ = Vec3::Zero();
  bool final_descent_ = false;       // Landing below final_descent_height_m: horizontal position held.
  Vec3 hold_W_ = Vec3::Zero();
  bool descent_held_ = false;        // hold_descent: the landing's height is held at held_z_m_.
  Vec3 frame_shift_W_ = Vec3::Zero();
  double largest_shift_m_ = 0.0, largest_shift_t_s_ = -1.0;
  double descent_mps_;               // The landing's descent speed (landing_speed_mps; land_now: faster).
  double held_z_m_ = 0.0;
  std::optional<double> takeoff_done_s_, landed_s_;
  std::vector<Vec3> samples_W_;      // Scratch: the MPC trajectory, one per node.
  std::vector<double> headings_;
};

}  // namespace uvswarm::agent
