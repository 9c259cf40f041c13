// Benchmarks of one UAV's flight stack per 10 ms tick (DESIGN §4, issue 4: the whole stack incl.
// the MPC within 100 us): sensor synthesis + estimator + SO(3) + autopilot + dynamics (4 RK4
// sub-steps), hovering with every sensor's noise; the parts alone; and the same with the MPC tracker.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "uvswarm/flight/autopilot.hpp"
#include "uvswarm/flight/dynamics.hpp"
#include "uvswarm/flight/estimator.hpp"
#include "uvswarm/flight/mpc.hpp"
#include "uvswarm/flight/sensor_models.hpp"
#include "uvswarm/flight/so3_controller.hpp"
#include "uvswarm/world/random.hpp"

namespace {

using namespace uvswarm::flight;
using uvswarm::world::Rng;

constexpr double kDt_s = 0.01;

// One UAV: the simulator's half (truth, sensor models and their state) and the onboard half.
struct Uav {
  Airframe airframe{f550()};
  Dynamics dynamics{airframe};
  ImuModel imu;
  GnssModel gnss;
  RangeFinderModel range;
  AhrsModel ahrs;
  Estimator estimator;
  So3Controller so3{So3Params::for_airframe(airframe)};
  Autopilot autopilot{airframe};
  Rng rng_imu{1, 0, 101}, rng_gnss{1, 0, 102}, rng_range{1, 0, 103}, rng_ahrs{1, 0, 104};
  RigidBodyState truth = dynamics.hovering(Vec3(0, 0, 5), 0.0);
  ImuState imu_state = imu.initial_state(rng_imu);
  GnssState gnss_state = gnss.initial_state(rng_gnss);
  AhrsState ahrs_state = ahrs.initial_state(rng_ahrs);
  FlightSensors sensors;
  EstimatorState est_state;
  So3State so3_state;
  So3Output so3_out;
  AutopilotState ap_state;
  AutopilotOutput ap_out;
  MotorVector throttle = MotorVector::Constant(6, airframe.hover_throttle());
  long tick = 0;

  void sense() {
    const double t = tick * kDt_s;
    sensors.t_s = t;
    sensors.imu = imu.sample(dynamics, truth, t, kDt_s, imu_state, rng_imu);
    sensors.attitude = ahrs.sample(truth, t, kDt_s, ahrs_state, rng_ahrs);
    sensors.gnss_fresh = tick % 10 == 0;
    if (sensors.gnss_fresh) sensors.gnss = gnss.sample(truth, t, 0.1, gnss_state, rng_gnss);
    sensors.range_fresh = true;
    sensors.range = range.sample(truth, t, 0.0, rng_range);
  }
  void control(const ControlReference& ref) {
    estimator.step(sensors, so3_out.a_desired_W, est_state);
    const FlightEstimate e = estimator.estimate(est_state);
    if (!e.valid) return;
    so3.step(ref, e.p_W, e.v_W, e.R_WB, kDt_s, so3_state, so3_out);
    autopilot.step(so3_out.command, sensors.imu.gyro_B, kDt_s, ap_state, ap_out);
    throttle = ap_out.mixer.throttle;
  }
  void fly() {
    dynamics.step(truth, throttle, kDt_s);
    ++tick;
  }
};

ControlReference hold(const Vec3& p_W) {
  ControlReference ref;
  ref.p_W = p_W;
  return ref;
}

// The whole stack without the MPC: sensors + estimator + SO(3) + autopilot + dynamics.
void BM_FlightStackTick(benchmark::State& state) {
  Uav uav;
  const ControlReference ref = hold(Vec3(0, 0, 5));
  for (int k = 0; k < 100; ++k) uav.sense(), uav.control(ref), uav.fly();
  for (auto _ : state) {
    uav.sense();
    uav.control(ref);
    uav.fly();
    benchmark::DoNotOptimize(uav.truth.p_W);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FlightStackTick);

// The whole stack with the MPC tracker as the reference generator (hover target).
void BM_FlightStackTickWithMpc(benchmark::State& state) {
  Uav uav;
  MpcTracker mpc;
  mpc.reset(Vec3(0, 0, 5), 0.0);
  auto reference = [&] {
    const MpcReference& m = mpc.step(kDt_s);
    ControlReference r;
    r.p_W = m.p_W, r.v_W = m.v_W, r.a_W = m.a_ff_W, r.j_W = m.j_ff_W;
    r.heading_rad = m.heading_rad, r.heading_rate_radps = m.heading_rate_radps;
    return r;
  };
  for (int k = 0; k < 100; ++k) uav.sense(), uav.control(reference()), uav.fly();
  for (auto _ : state) {
    uav.sense();
    uav.control(reference());
    uav.fly();
    benchmark::DoNotOptimize(uav.truth.p_W);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FlightStackTickWithMpc);

// The same along a figure-eight at 2 m/s (A = 6 m), the trajectory given to the MPC every tick: the
// MPC's QPs have work to do (at a hover target they converge at once).
void BM_FlightStackTickWithMpcFigureEight(benchmark::State& state) {
  Uav uav;
  MpcTracker mpc;
  mpc.reset(Vec3(0, 0, 5), 0.0);
  const double A = 6.0, w = 2.0 / (A * std::sqrt(2.0));
  std::vector<Vec3> samples(mpc.params().horizon_steps);
  std::vector<double> headings(mpc.params().horizon_steps, 0.0);
  auto reference = [&] {
    const double t = uav.tick * kDt_s;
    const auto nodes = mpc.node_times_s();
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const double ti = t + nodes[i];
      samples[i] = Vec3(A * std::sin(w * ti), 0.5 * A * std::sin(2.0 * w * ti), 5.0);
    }
    mpc.set_trajectory(samples, headings);
    const MpcReference& m = mpc.step(kDt_s);
    ControlReference r;
    r.p_W = m.p_W, r.v_W = m.v_W, r.a_W = m.a_ff_W, r.j_W = m.j_ff_W;
    r.heading_rad = m.heading_rad, r.heading_rate_radps = m.heading_rate_radps;
    return r;
  };
  for (int k = 0; k < 1000; ++k) uav.sense(), uav.control(reference()), uav.fly();
  for (auto _ : state) {
    uav.sense();
    uav.control(reference());
    uav.fly();
    benchmark::DoNotOptimize(uav.truth.p_W);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FlightStackTickWithMpcFigureEight);

// The parts: the dynamics (4 sub-steps), the sensor synthesis, estimator + SO(3) + autopilot.
void BM_DynamicsTick(benchmark::State& state) {
  Uav uav;
  for (auto _ : state) {
    uav.dynamics.step(uav.truth, uav.throttle, kDt_s);
    benchmark::DoNotOptimize(uav.truth.p_W);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DynamicsTick);

void BM_SensorSynthesisTick(benchmark::State& state) {
  Uav uav;
  for (auto _ : state) {
    uav.sense();
    ++uav.tick;
    benchmark::DoNotOptimize(uav.sensors.imu.accel_B);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SensorSynthesisTick);

void BM_OnboardControlTick(benchmark::State& state) {
  Uav uav;
  const ControlReference ref = hold(Vec3(0, 0, 5));
  uav.sense();
  for (auto _ : state) {
    uav.control(ref);
    benchmark::DoNotOptimize(uav.throttle);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OnboardControlTick);

}  // namespace
