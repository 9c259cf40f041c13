// The lidar obstacle level in the simulator (sim/lidar_sensor): scans cast from the truth into each
// agent's SensorFrame, the scenario keys, garbage scans counted in the summary.
#include "uvswarm/sim/lidar_sensor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "uvswarm/sim/recorder.hpp"
#include "uvswarm/sim/simulator.hpp"
#include "uvswarm/world/yaml_reader.hpp"

#include "scenario_file.hpp"

namespace uvswarm::sim {
namespace {

const char* kPair = R"(
name: lidar_pair
duration: 5
seed: 3
world:
  cylinders: [{center: [5, 0], radius: 0.5}]
  walls: [{from: [-4, -5], to: [-4, 5], thickness: 0.2}]
swarm:
  start: {positions: [[0, 0, 3], [0, 3, 3]]}
  count: 2
perception:
  obstacles: {model: lidar, lidar: {dropout: 0, sigma: 0}}
)";

int beam_at(double a_rad) { return static_cast<int>(std::lround((a_rad + M_PI) / (2.0 * M_PI / 1600))) % 1600; }

TEST(LidarSensor, ScansShowTrunksWallsAndTheOtherUav) {
  const Scenario s = load_scenario(write_scenario("lidar_pair", kPair), {});
  ASSERT_EQ(s.obstacles.model, ObstacleModel::kLidar);
  Simulator sim(s, 1);
  sim.step();  // Tick 0 is an obstacle tick.
  const lidar::LaserScan& scan = sim.sensor_frame(0).scan;
  ASSERT_EQ(scan.ranges_m.size(), 1600u);
  EXPECT_NEAR(scan.ranges_m[beam_at(0.0)], 4.5, 1e-5);            // The trunk's face.
  EXPECT_NEAR(scan.ranges_m[beam_at(M_PI)], 3.9, 1e-5);           // The wall's face behind.
  EXPECT_NEAR(scan.ranges_m[beam_at(M_PI / 2)], 3.0 - 0.3, 1e-5); // UAV 1's body (radius 0.3).
  // Agent 0's onboard extraction made them obstacles, except its tracked neighbor.
  const auto* ex = sim.onboard(0).lidar_extractor();
  ASSERT_NE(ex, nullptr);
  EXPECT_EQ(ex->circles().size(), 1u);
  EXPECT_EQ(ex->segments().size(), 1u);
}

// The full flight level tilts the body: the scan plane is B's xy plane. Pitched nose-down by 0.2
// rad, beam 0 meets the trunk's face (4.5 m ahead) 4.5 / cos(0.2) away and beam pi the wall's
// (3.9 m behind) 3.9 / cos(0.2) away; the onboard extraction, told the tilt by the AHRS, places the
// trunk where it stands, and told nothing (level) it does not.
TEST(LidarSensor, ATiltedBodyTiltsTheScanPlaneAndTheExtractionUndoesIt) {
  Scenario s = load_scenario(write_scenario("lidar_pair", kPair), {});
  const ObstacleIndex idx(s.world, s.obstacles.range_m + 1.0);
  LidarSensorSim laser(s, idx);
  const std::vector<Vec3> p{Vec3(0, 0, 3), Vec3(0, 3, 3)};
  const std::vector<double> yaw{0.0, 0.0};
  UniformGrid grid;
  grid.build(p, laser.query_radius_m());
  agent::SensorFrame frame;
  laser.init_frame(frame);
  const double pitch = 0.2;
  laser.sense(0, 0.0, p, yaw, lidar::attitude_HL(0.0, pitch), grid, frame);
  const lidar::LaserScan& scan = frame.scan;
  EXPECT_EQ(scan.roll_rad, 0.0);  // The driver reports ranges; the tilt comes from the AHRS.
  EXPECT_NEAR(scan.ranges_m[beam_at(0.0)], 4.5 / std::cos(pitch), 1e-4);
  EXPECT_NEAR(scan.ranges_m[beam_at(M_PI)], 3.9 / std::cos(pitch), 1e-4);

  lidar::Extractor ex(*s.swarm.agent.obstacles.lidar);
  auto trunk_x = [&](double told_pitch) {
    ex.extract(scan, 0.0, told_pitch, 3.0, {});
    double best = 1e9;
    for (const auto& c : ex.circles())
      if (std::abs(c.c_H.y()) < 1.0 && std::abs(c.c_H.x() - 5.0) < std::abs(best - 5.0)) best = c.c_H.x();
    return best;
  };
  EXPECT_NEAR(trunk_x(pitch), 5.0, 0.03);
  EXPECT_GT(std::abs(trunk_x(0.0) - 5.0), 0.07);  // 4.5 (1 / cos 0.2 - 1) = 0.09 m too far.
}

TEST(LidarSensor, InjectedGarbageIsSurvivedAndCountedInTheSummary) {
  const Scenario s = load_scenario(write_scenario("lidar_pair", kPair), {"perception.obstacles.lidar.garbage=0.3"});
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  EXPECT_EQ(r.lidar_scans, 2L * 100);  // 20 Hz over 5 s (ticks 0..499), two UAVs
  EXPECT_GT(r.lidar_injected_garbage, 30);
  EXPECT_EQ(r.lidar.garbage_scans, r.lidar_injected_garbage);  // Every garbage scan is a warning.
  EXPECT_EQ(r.numerical_warnings, 0);
  const auto j = summary_json(s, r, RunInfo{});
  EXPECT_EQ(j["lidar"]["scan_warnings"], r.lidar.garbage_scans);
  EXPECT_EQ(j["perception"]["obstacles"], "lidar");
}

TEST(LidarSensor, ScenarioKeysAreCheckedAndReachTheParts) {
  const Scenario s = load_scenario(write_scenario("lidar_pair", kPair),
                                   {"perception.obstacles.lidar.beams=720", "perception.obstacles.range=10",
                                    "perception.obstacles.lidar.circle_method=chord"});
  Simulator sim(s, 1);
  sim.step();
  EXPECT_EQ(sim.sensor_frame(0).scan.ranges_m.size(), 720u);
  EXPECT_EQ(sim.sensor_frame(0).scan.range_max_m, 10.0);
  ASSERT_TRUE(s.swarm.agent.obstacles.lidar);
  EXPECT_EQ(s.swarm.agent.obstacles.lidar->circle_method, lidar::CircleMethod::kChord);
  try {
    load_scenario(write_scenario("lidar_pair", kPair), {"perception.obstacles.lidar.beam=720"});
    FAIL() << "no error";
  } catch (const world::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("beam"), std::string::npos) << e.what();
  }
  try {
    load_scenario(write_scenario("lidar_pair", kPair), {"perception.obstacles.range=0.1"});
    FAIL() << "no error";
  } catch (const world::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("must exceed perception.obstacles.lidar.min_range"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace uvswarm::sim

namespace uvswarm::sim {
namespace {

// Every fresh scan of agent 0 over `ticks` base ticks, with its time.
std::vector<lidar::LaserScan> scans_of(const Scenario& s, int ticks) {
  Simulator sim(s, 1);
  std::vector<lidar::LaserScan> out;
  for (int k = 0; k < ticks; ++k) {
    sim.step();
    if (sim.sensor_frame(0).scan.fresh) out.push_back(sim.sensor_frame(0).scan);
  }
  return out;
}

TEST(LidarSensorFaults, TheLaserFaultReplacesEveryScanInItsWindowOnly) {
  const std::string path = write_scenario("lidar_pair_fault", kPair);
  const auto healthy = scans_of(load_scenario(path, {}), 200);
  for (const char* mode : {"none", "garbage"}) {
    SCOPED_TRACE(mode);
    const Scenario s = load_scenario(path, {"faults.laser.start=0.5", "faults.laser.duration=0.5",
                                            std::string("faults.laser.mode=") + mode});
    const auto faulty = scans_of(s, 200);
    ASSERT_EQ(faulty.size(), healthy.size());
    int replaced = 0;
    for (std::size_t k = 0; k < faulty.size(); ++k) {
      const double t = faulty[k].t_s;
      if (t >= 0.5 - 1e-9 && t < 1.0 - 1e-9) {
        ++replaced;
        for (float r : faulty[k].ranges_m) {
          if (std::string(mode) == "none") EXPECT_EQ(r, std::numeric_limits<float>::infinity()) << "t " << t;
          else EXPECT_TRUE(std::isnan(r)) << "t " << t;
        }
      } else if (t < 0.5) {
        EXPECT_EQ(faulty[k].ranges_m, healthy[k].ranges_m) << "before: the run without the fault; t " << t;
      } else {
        // After it the laser sees the trunk and the wall again (the UAVs may have moved otherwise).
        const auto finite = std::count_if(faulty[k].ranges_m.begin(), faulty[k].ranges_m.end(),
                                          [](float r) { return std::isfinite(r) && r > 0.0f; });
        EXPECT_GT(finite, 100) << "t " << t;
      }
    }
    EXPECT_EQ(replaced, 10) << "20 Hz for 0.5 s";
    Simulator sim(s, 1);
    const RunSummary r = sim.run();
    EXPECT_EQ(sim.lidar_sensor()->fault_scans(), 2 * 10) << "both UAVs";
    EXPECT_EQ(r.faults.laser_scans_replaced, 2 * 10);
    EXPECT_EQ(r.lidar_injected_garbage, 0) << "the probabilistic garbage key is apart";
    const auto j = summary_json(s, r, RunInfo{});
    EXPECT_EQ(j["faults"]["laser"]["mode"], mode);
    EXPECT_EQ(j["faults"]["laser"]["scans_replaced"], 20);
  }
}

}  // namespace
}  // namespace uvswarm::sim
