// The full flight level's sensor synthesis and bodies (sim/flight_sim) under the scenario's faults:
// each fault changes its samples (or its motor) as documented, only from its time or in its window,
// and leaves every other number as in the run without it.
#include "uvswarm/sim/flight_sim.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace uvswarm::sim {
namespace {

const std::string kOpen4 = std::string(UVSWARM_SOURCE_DIR) + "/scenarios/open_4.yaml";

// open_4 (full flight, 4 UAVs) with `faults` set on top.
Scenario with_faults(const std::vector<std::string>& faults) { return load_scenario(kOpen4, faults); }

// Every agent's samples at every tick of [0, seconds), the bodies resting on the ground (idle); and
// what the faults injected.
std::vector<std::vector<flight::FlightSensors>> samples(const Scenario& sc, double seconds, FaultCounts* counts = nullptr) {
  FlightSim fs(sc);
  const int n = sc.swarm.count;
  std::vector<std::vector<flight::FlightSensors>> out(static_cast<std::size_t>(n));
  Vec3 p, v;
  double yaw = 0.0;
  Mat3 R;
  for (long tick = 0; tick * sc.dt_s < seconds; ++tick) {
    const double t = static_cast<double>(tick) * sc.dt_s;
    for (int i = 0; i < n; ++i) {
      flight::FlightSensors s;
      fs.sense(i, tick, t, s);
      out[static_cast<std::size_t>(i)].push_back(s);
      fs.fly(i, {}, t, sc.dt_s, p, v, yaw, R);
    }
  }
  if (counts) *counts = fs.fault_counts();
  return out;
}

TEST(FlightSimFaults, AGnssOutageWithholdsEveryFixInItsWindowOnly) {
  const Scenario healthy = with_faults({});
  const Scenario faulty = with_faults({"faults.gnss_outage.start=1", "faults.gnss_outage.duration=0.5"});
  FaultCounts counts;
  const auto a = samples(healthy, 3.0), b = samples(faulty, 3.0, &counts);
  long fixes = 0, withheld = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < a[i].size(); ++k) {
      const double t = a[i][k].t_s;
      const bool in_window = t >= 1.0 - 1e-9 && t < 1.5 - 1e-9;
      if (!a[i][k].gnss_fresh) {
        EXPECT_FALSE(b[i][k].gnss_fresh);
        continue;
      }
      ++fixes;
      if (in_window) {
        EXPECT_FALSE(b[i][k].gnss_fresh) << "agent " << i << " t " << t;
        ++withheld;
      } else {
        // After the outage the receiver's bias walk and noise went on: the very fixes of the healthy run.
        ASSERT_TRUE(b[i][k].gnss_fresh) << "agent " << i << " t " << t;
        EXPECT_EQ(b[i][k].gnss.p_W, a[i][k].gnss.p_W);
        EXPECT_EQ(b[i][k].gnss.t_s, a[i][k].gnss.t_s);
      }
    }
  EXPECT_EQ(withheld, 4 * 5) << "10 Hz for 0.5 s, 4 UAVs";
  EXPECT_EQ(fixes, 4 * 30);
  EXPECT_EQ(counts.gnss_fixes_withheld, withheld);
}

TEST(FlightSimFaults, AGnssJumpShiftsEveryFixFromItsTimeOn) {
  const Scenario healthy = with_faults({});
  const Scenario number = with_faults({"faults.gnss_jump.t=1", "faults.gnss_jump.metres=5"});
  const Scenario list = with_faults({"faults.gnss_jump.t=1", "faults.gnss_jump.metres=[1, -2, 0.5]"});
  EXPECT_EQ(number.faults.gnss_jump->offset_W, Vec3(5, 0, 0)) << "a number: along x of W";
  const auto a = samples(healthy, 2.0), b = samples(number, 2.0), c = samples(list, 2.0);
  int shifted = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < a[i].size(); ++k) {
      if (!a[i][k].gnss_fresh) continue;
      ASSERT_TRUE(b[i][k].gnss_fresh && c[i][k].gnss_fresh);
      const bool after = a[i][k].t_s >= 1.0 - 1e-9;
      EXPECT_EQ(b[i][k].gnss.p_W, after ? Vec3(a[i][k].gnss.p_W + Vec3(5, 0, 0)) : a[i][k].gnss.p_W);
      EXPECT_EQ(c[i][k].gnss.p_W, after ? Vec3(a[i][k].gnss.p_W + Vec3(1, -2, 0.5)) : a[i][k].gnss.p_W);
      shifted += after;
    }
  EXPECT_EQ(shifted, 4 * 10);
}

TEST(FlightSimFaults, AnImuBiasAddsToAccelXAndGyroZFromItsTimeOn) {
  const Scenario healthy = with_faults({});
  const Scenario faulty = with_faults({"faults.imu_bias.t=0.5", "faults.imu_bias.accel=0.3", "faults.imu_bias.gyro=-0.02"});
  const auto a = samples(healthy, 1.0), b = samples(faulty, 1.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < a[i].size(); ++k) {
      const flight::ImuSample& h = a[i][k].imu;
      const flight::ImuSample& f = b[i][k].imu;
      const bool after = h.t_s >= 0.5 - 1e-9;
      EXPECT_EQ(f.accel_B, after ? Vec3(h.accel_B + Vec3(0.3, 0, 0)) : h.accel_B) << "t " << h.t_s;
      EXPECT_EQ(f.gyro_B, after ? Vec3(h.gyro_B + Vec3(0, 0, -0.02)) : h.gyro_B) << "t " << h.t_s;
      EXPECT_EQ(b[i][k].attitude.R_WB, a[i][k].attitude.R_WB) << "the AHRS's attitude is its own";
    }
}

TEST(FlightSimFaults, MotorZeroOfTheNamedUavGivesItsFractionOfTheThrust) {
  const Scenario healthy = with_faults({});
  const Scenario faulty = with_faults({"faults.motor.agent=2", "faults.motor.t=0.5", "faults.motor.thrust_fraction=0.4"});
  FlightSim a(healthy), b(faulty);
  const int motors = healthy.flight.airframe.motor_count;
  const flight::MotorVector climb = flight::MotorVector::Constant(motors, 0.75);  // Lifts off.
  Vec3 p, v;
  double yaw;
  Mat3 R;
  for (long tick = 0; tick < 100; ++tick) {
    const double t = static_cast<double>(tick) * 0.01;
    for (int i = 0; i < 4; ++i) {
      a.fly(i, climb, t, 0.01, p, v, yaw, R);
      b.fly(i, climb, t, 0.01, p, v, yaw, R);
      const bool degraded = i == 2 && t >= 0.5 - 1e-9;
      if (!degraded) {
        EXPECT_EQ(b.body(i).p_W, a.body(i).p_W) << "agent " << i << " t " << t;
        EXPECT_EQ(b.body(i).omega_B, a.body(i).omega_B);
      }
    }
  }
  EXPECT_EQ(a.body(2).thrust_share.size(), 0);
  ASSERT_EQ(b.body(2).thrust_share.size(), motors);
  EXPECT_EQ(b.body(2).thrust_share[0], 0.4);
  for (int m = 1; m < motors; ++m) EXPECT_EQ(b.body(2).thrust_share[m], 1.0);
  EXPECT_EQ(b.body(1).thrust_share.size(), 0) << "only the named UAV";
  // Its thrust: motor 0 at 0.4 of k_f rpm².
  const flight::Dynamics& d = b.dynamics();
  const double F0 = d.airframe().thrust_from_rpm(b.body(2).rpm[0]);
  const Eigen::Vector4d expected = d.wrench(b.body(2).rpm) - d.airframe().allocation().col(0) * (0.6 * F0);
  EXPECT_LT((d.wrench(b.body(2).rpm, b.body(2).thrust_share) - expected).norm(), 1e-12);
  EXPECT_GT((b.body(2).omega_B - a.body(2).omega_B).norm(), 0.1) << "the body turns away from the weak motor";
  EXPECT_EQ(b.fault_counts().motor_ticks_degraded, 50);
}

}  // namespace
}  // namespace uvswarm::sim
