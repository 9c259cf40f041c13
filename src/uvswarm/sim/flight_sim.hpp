// The simulator's half of the full flight level (docs/flight.md, "Integration"): per UAV the truth
// as a rigid body (flight::Dynamics, 4 RK4 sub-steps per 10 ms tick) and the synthesis of its flight
// controller's sensors (IMU and AHRS every tick, GNSS at its rate, optional range finder every tick)
// from that truth, each model with its own per-agent random stream (world/random.hpp). Only the sim
// uses the dynamics and the sensor models; the agent sees the samples. The scenario's GNSS, IMU and
// motor faults (sim/faults.hpp) are injected here: into the samples as they leave the sensor models,
// and into the rigid body's motor.
#pragma once

#include <vector>

#include "uvswarm/flight/dynamics.hpp"
#include "uvswarm/flight/sensor_models.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::sim {

class FlightSim {
 public:
  /// Every UAV resting on the ground below its start position, level, at the start heading.
  explicit FlightSim(const Scenario& sc);

  /// Synthesizes agent i's samples at base tick `tick` (time t_s) from its truth, with the GNSS and
  /// IMU faults of the moment. Thread-safe per agent.
  void sense(int i, long tick, double t_s, flight::FlightSensors& out);
  /// Advances agent i's truth from t_s by dt_s with the throttles (empty: idle), its motor degraded
  /// from the motor fault's time on, and writes its position, velocity, heading and tilt
  /// (R_HB = Rz(yaw)^T R_WB). Thread-safe per agent.
  void fly(int i, const flight::MotorVector& throttle, double t_s, double dt_s, Vec3& p_W, Vec3& v_W, double& yaw_rad,
           Mat3& R_HB);

  /// What the faults injected so far, summed over the agents (the GNSS, IMU and motor counts).
  FaultCounts fault_counts() const;

  const flight::RigidBodyState& body(int i) const { return agents_[i].body; }
  const flight::GnssState& gnss_state(int i) const { return agents_[i].gnss; }
  const flight::Dynamics& dynamics() const { return dynamics_; }

 private:
  struct Agent {
    flight::RigidBodyState body;
    flight::ImuState imu;
    flight::GnssState gnss;
    flight::AhrsState ahrs;
    world::Rng rng_imu, rng_gnss, rng_range, rng_ahrs;
    FaultCounts faults;  // What was injected into this agent.
  };
  flight::Dynamics dynamics_;
  flight::ImuModel imu_;
  flight::GnssModel gnss_;
  flight::RangeFinderModel range_;
  flight::AhrsModel ahrs_;
  bool range_finder_;
  long gnss_period_ticks_;
  double dt_s_;
  flight::MotorVector idle_;
  FaultSpec faults_;
  std::vector<Agent> agents_;
};

}  // namespace uvswarm::sim
