#include "uvswarm/sim/flight_sim.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/flight/so3_controller.hpp"  // heading_of

namespace uvswarm::sim {

FlightSim::FlightSim(const Scenario& sc)
    : dynamics_(flight::Airframe(sc.flight.airframe)),
      range_finder_(sc.flight.range_finder),
      gnss_period_ticks_(std::max(1L, std::lround(1.0 / (gnss_.params().rate_hz * sc.dt_s)))),
      dt_s_(sc.dt_s),
      faults_(sc.faults) {
  idle_ = flight::MotorVector::Zero(sc.flight.airframe.motor_count);
  const int n = sc.swarm.count;
  agents_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto id = static_cast<std::uint64_t>(i);
    Agent a{dynamics_.resting(sc.swarm.start.positions_W[i], sc.swarm.start.yaw_rad),
            {},
            {},
            {},
            world::Rng(sc.seed, id, world::kStreamFlightImu),
            world::Rng(sc.seed, id, world::kStreamFlightGnss),
            world::Rng(sc.seed, id, world::kStreamFlightRange),
            world::Rng(sc.seed, id, world::kStreamFlightAhrs),
            {}};
    a.imu = imu_.initial_state(a.rng_imu);
    a.gnss = gnss_.initial_state(a.rng_gnss);
    a.ahrs = ahrs_.initial_state(a.rng_ahrs);
    agents_.push_back(std::move(a));
  }
}

void FlightSim::sense(int i, long tick, double t_s, flight::FlightSensors& s) {
  Agent& a = agents_[i];
  s.t_s = t_s;
  s.imu = imu_.sample(dynamics_, a.body, t_s, dt_s_, a.imu, a.rng_imu);
  s.attitude = ahrs_.sample(a.body, t_s, dt_s_, a.ahrs, a.rng_ahrs);
  // Faults: the samples are drawn as ever (each model's noise and random walks go on), then biased,
  // shifted or withheld.
  if (faults_.imu_bias && fault_active_from(faults_.imu_bias->t_s, t_s)) {
    s.imu.accel_B.x() += faults_.imu_bias->accel_mps2;
    s.imu.gyro_B.z() += faults_.imu_bias->gyro_radps;
    ++a.faults.imu_samples_biased;
  }
  s.gnss_fresh = tick % gnss_period_ticks_ == 0;
  if (s.gnss_fresh) {
    const flight::GnssSample fix =
        gnss_.sample(a.body, t_s, tick == 0 ? 0.0 : static_cast<double>(gnss_period_ticks_) * dt_s_, a.gnss, a.rng_gnss);
    if (faults_.gnss_outage && faults_.gnss_outage->window.contains(t_s)) {
      s.gnss_fresh = false;  // s.gnss keeps the last fix delivered.
      ++a.faults.gnss_fixes_withheld;
    } else {
      s.gnss = fix;
      if (faults_.gnss_jump && fault_active_from(faults_.gnss_jump->t_s, t_s)) {
        s.gnss.p_W += faults_.gnss_jump->offset_W;
        ++a.faults.gnss_fixes_offset;
      }
    }
  }
  s.range_fresh = range_finder_;
  if (range_finder_) s.range = range_.sample(a.body, t_s, dynamics_.params().ground_z_m, a.rng_range);
}

void FlightSim::fly(int i, const flight::MotorVector& throttle, double t_s, double dt_s, Vec3& p_W, Vec3& v_W,
                    double& yaw_rad, Mat3& R_HB) {
  Agent& a = agents_[i];
  flight::RigidBodyState& b = a.body;
  // The motor fault: from its time on, for good.
  if (faults_.motor && faults_.motor->agent == i && fault_active_from(faults_.motor->t_s, t_s)) {
    if (b.thrust_share.size() == 0) {
      b.thrust_share = flight::MotorVector::Ones(idle_.size());
      b.thrust_share[MotorFault::kMotor] = faults_.motor->thrust_fraction;
    }
    ++a.faults.motor_ticks_degraded;
  }
  dynamics_.step(b, throttle.size() == idle_.size() ? throttle : idle_, dt_s);
  p_W = b.p_W;
  v_W = b.v_W;
  yaw_rad = flight::heading_of(b.R_WB);
  R_HB = geometry::yaw_matrix(yaw_rad).transpose() * b.R_WB;
}

FaultCounts FlightSim::fault_counts() const {
  FaultCounts c;
  for (const Agent& a : agents_) {
    c.gnss_fixes_withheld += a.faults.gnss_fixes_withheld;
    c.gnss_fixes_offset += a.faults.gnss_fixes_offset;
    c.imu_samples_biased += a.faults.imu_samples_biased;
    c.motor_ticks_degraded += a.faults.motor_ticks_degraded;
  }
  return c;
}

}  // namespace uvswarm::sim
