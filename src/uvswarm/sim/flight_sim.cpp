#include "uvswarm/sim/flight_sim.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/flight/so3_controller.hpp"  // heading_of

namespace uvswarm::sim {

FlightSim::FlightSim(const Scenario& sc)
    : dynamics_(flight::Airframe(sc.flight.airframe)),
      range_finder_(sc.flight.range_finder),
      gnss_period_ticks_(std::max(1L, std::lround(1.0 / (gnss_.params().rate_hz * sc.dt_s)))),
      dt_s_(sc.dt_s) {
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
            world::Rng(sc.seed, id, world::kStreamFlightAhrs)};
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
  s.gnss_fresh = tick % gnss_period_ticks_ == 0;
  if (s.gnss_fresh)
    s.gnss = gnss_.sample(a.body, t_s, tick == 0 ? 0.0 : static_cast<double>(gnss_period_ticks_) * dt_s_, a.gnss, a.rng_gnss);
  s.range_fresh = range_finder_;
  if (range_finder_) s.range = range_.sample(a.body, t_s, dynamics_.params().ground_z_m, a.rng_range);
}

void FlightSim::fly(int i, const flight::MotorVector& throttle, double dt_s, Vec3& p_W, Vec3& v_W, double& yaw_rad,
                    Mat3& R_HB) {
  flight::RigidBodyState& b = agents_[i].body;
  dynamics_.step(b, throttle.size() == idle_.size() ? throttle : idle_, dt_s);
  p_W = b.p_W;
  v_W = b.v_W;
  yaw_rad = flight::heading_of(b.R_WB);
  R_HB = geometry::yaw_matrix(yaw_rad).transpose() * b.R_WB;
}

}  // namespace uvswarm::sim
