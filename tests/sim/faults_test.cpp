// The scenario's `faults:` map (sim/faults.hpp, read by scenario_yaml.cpp): every key is read, set
// with --set and checked, with one located message per bad value; a run's summary lists each
// configured fault with what it injected, and has no `faults` without one.
#include "uvswarm/sim/faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../world/test_files.hpp"
#include "uvswarm/sim/recorder.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/sim/simulator.hpp"

namespace uvswarm::sim {
namespace {

using test::error_of;
using test::ScratchDir;

const std::string kOpen4 = std::string(UVSWARM_SOURCE_DIR) + "/scenarios/open_4.yaml";

// A small scenario at the complete system (UVDAR points, the laser, full flight), for faults: text.
const std::string kComplete =
    "name: t\n"
    "duration: 2\n"
    "swarm:\n"
    "  count: 2\n"
    "  start: {positions: [[0, 0, 2], [0, 4, 2]]}\n"
    "  goal: [10, 0, 2]\n"
    "perception:\n"
    "  neighbors: {model: uvdar-points}\n"
    "  obstacles: {model: lidar}\n"
    "flight: {model: full}\n";

TEST(FaultsSchema, NoFaultsByDefault) {
  const Scenario s = load_scenario(kOpen4, {});
  EXPECT_FALSE(s.faults.any());
}

TEST(FaultsSchema, EveryFaultIsReadFromTheFile) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kComplete +
                                                   "faults:\n"
                                                   "  gnss_outage: {start: 30, duration: 5}\n"
                                                   "  gnss_jump: {t: 12, metres: 3}\n"
                                                   "  imu_bias: {t: 4, accel: 0.2, gyro: -0.01}\n"
                                                   "  camera_dark: {camera: back, start: 1, duration: 2}\n"
                                                   "  laser: {start: 3, duration: 1, mode: garbage}\n"
                                                   "  uvdar_latency: {start: 2, duration: 4, seconds: 0.2}\n"
                                                   "  motor: {agent: 1, t: 7, thrust_fraction: 0.3}\n");
  const Scenario s = load_scenario(path, {});
  const FaultSpec& f = s.faults;
  ASSERT_TRUE(f.any());
  EXPECT_EQ(f.gnss_outage->window.start_s, 30.0);
  EXPECT_EQ(f.gnss_outage->window.duration_s, 5.0);
  EXPECT_EQ(f.gnss_jump->t_s, 12.0);
  EXPECT_EQ(f.gnss_jump->offset_W, Vec3(3, 0, 0)) << "a number: along x of W";
  EXPECT_EQ(f.imu_bias->t_s, 4.0);
  EXPECT_EQ(f.imu_bias->accel_mps2, 0.2);
  EXPECT_EQ(f.imu_bias->gyro_radps, -0.01);
  EXPECT_EQ(f.camera_dark->camera, "back");
  EXPECT_EQ(f.camera_dark->camera_index, 2) << "the 'three' rig: left, right, back";
  EXPECT_TRUE(f.camera_dark->covers(2));
  EXPECT_FALSE(f.camera_dark->covers(0));
  EXPECT_EQ(f.laser->mode, LaserFaultMode::kGarbage);
  EXPECT_EQ(f.laser->window.start_s, 3.0);
  EXPECT_EQ(f.uvdar_latency->delay_s, 0.2);
  EXPECT_EQ(f.uvdar_latency->window.duration_s, 4.0);
  EXPECT_EQ(f.motor->agent, 1);
  EXPECT_EQ(f.motor->t_s, 7.0);
  EXPECT_EQ(f.motor->thrust_fraction, 0.3);
}

TEST(FaultsSchema, EveryKeyIsSetWithSetAndTheDefaultsFillTheRest) {
  const Scenario s = load_scenario(kOpen4, {"faults.gnss_outage.start=30", "faults.gnss_jump.metres=[1, -2, 0.5]",
                                            "faults.camera_dark.start=3", "faults.laser.duration=2",
                                            "faults.uvdar_latency.seconds=0.1", "faults.motor.thrust_fraction=0",
                                            "faults.imu_bias.gyro=0.05"});
  const FaultSpec& f = s.faults;
  EXPECT_EQ(f.gnss_outage->window.start_s, 30.0);
  EXPECT_TRUE(std::isinf(f.gnss_outage->window.duration_s)) << "no duration: to the end of the run";
  EXPECT_EQ(f.gnss_jump->t_s, 0.0);
  EXPECT_EQ(f.gnss_jump->offset_W, Vec3(1, -2, 0.5));
  EXPECT_EQ(f.camera_dark->camera, "all");
  EXPECT_EQ(f.camera_dark->camera_index, -1);
  EXPECT_TRUE(f.camera_dark->covers(1));
  EXPECT_EQ(f.laser->mode, LaserFaultMode::kNone);
  EXPECT_EQ(f.laser->window.start_s, 0.0);
  EXPECT_EQ(f.laser->window.duration_s, 2.0);
  EXPECT_EQ(f.uvdar_latency->delay_s, 0.1);
  EXPECT_EQ(f.motor->agent, 0);
  EXPECT_EQ(f.motor->thrust_fraction, 0.0);
  EXPECT_EQ(f.imu_bias->accel_mps2, 0.0);
  EXPECT_EQ(f.imu_bias->gyro_radps, 0.05);
  EXPECT_FALSE(load_scenario(kOpen4, {}).faults.any()) << "the file itself has none";
}

TEST(FaultsSchema, AWindowHoldsItsStartAndNotItsEnd) {
  const FaultWindow w{2.0, 0.5};
  EXPECT_FALSE(w.contains(1.99));
  EXPECT_TRUE(w.contains(2.0));
  EXPECT_TRUE(w.contains(2.0 - 1e-12)) << "a tick time a rounding below the start";
  EXPECT_TRUE(w.contains(2.49));
  EXPECT_FALSE(w.contains(2.5));
  EXPECT_FALSE((FaultWindow{2.0, 0.0}).contains(2.0)) << "an empty window";
  EXPECT_TRUE(FaultWindow{}.contains(1e6)) << "the default: the whole run";
}

// ---- Errors: one located line each ------------------------------------------------------------

TEST(FaultsErrors, BadValuesNameTheKeyAndItsPlace) {
  ScratchDir dir;
  const auto error_with = [&](const std::string& faults) {
    const std::string path = dir.write("s.yaml", kComplete + "faults:\n" + faults);
    return error_of([&] { load_scenario(path, {}); }).substr(path.size());
  };
  // Line 12 is the first line under faults:.
  EXPECT_EQ(error_with("  gnss_outage: {start: 3, duration: -1}\n"),
            ":12:37: 'faults.gnss_outage.duration' must be >= 0, got -1");
  EXPECT_EQ(error_with("  laser: {start: -2}\n"), ":12:18: 'faults.laser.start' must be >= 0, got -2");
  EXPECT_EQ(error_with("  camera_dark: {camera: front}\n"),
            ":12:25: 'faults.camera_dark.camera' must be one of all, left, right, back (the 'three' rig), got 'front'");
  EXPECT_EQ(error_with("  motor: {thrust_fraction: 1.5}\n"),
            ":12:28: 'faults.motor.thrust_fraction' must be in [0, 1], got 1.5");
  EXPECT_EQ(error_with("  motor: {agent: 2, thrust_fraction: 0.5}\n"), ":12:18: 'faults.motor.agent' must be in [0, 1], got 2");
  EXPECT_EQ(error_with("  motor: {agent: -1, thrust_fraction: 0.5}\n"), ":12:18: 'faults.motor.agent' must be in [0, 1], got -1");
  EXPECT_EQ(error_with("  uvdar_latency: {seconds: 0}\n"), ":12:28: 'faults.uvdar_latency.seconds' must be in (0, 10], got 0");
  EXPECT_EQ(error_with("  laser: {mode: off}\n"), ":12:17: 'faults.laser.mode' must be one of none, garbage, got 'off'");
  EXPECT_EQ(error_with("  gnss_jump: {t: 3}\n"), ":12:14: 'faults.gnss_jump' needs 'metres'");
  EXPECT_EQ(error_with("  motor: {agent: 0}\n"), ":12:10: 'faults.motor' needs 'thrust_fraction'");
  EXPECT_EQ(error_with("  gnss_jump: {metres: [1, 2]}\n"), ":12:23: 'faults.gnss_jump.metres' must be a list [x, y, z]");
  EXPECT_EQ(error_with("  gnss_outage: 5\n"), ":12:16: 'faults.gnss_outage' must be a map of key: value");
}

TEST(FaultsErrors, UnknownKeysInsideFaultsAndInsideAFault) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kComplete + "faults:\n  gnss_outgae: {start: 3}\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":12:3: unknown key 'faults.gnss_outgae' (did you mean 'faults.gnss_outage'?)");
  const std::string inner = dir.write("t.yaml", kComplete + "faults:\n  laser: {start: 3, lenght: 2}\n");
  EXPECT_EQ(error_of([&] { load_scenario(inner, {}); }), inner + ":12:21: unknown key 'faults.laser.lenght'");
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"faults.motor.thrust=0.5"}); }),
            "--set faults.motor.thrust=0.5: unknown key 'faults.motor.thrust'");
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"faults.gnss_outage.strat=1"}); }),
            "--set faults.gnss_outage.strat=1: unknown key 'faults.gnss_outage.strat' (did you mean 'faults.gnss_outage.start'?)");
}

TEST(FaultsErrors, AFaultNeedsTheLevelItIsInjectedAt) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kComplete + "faults:\n  camera_dark: {camera: left}\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {"perception.neighbors.model=noisy"}); }),
            path + ":12:16: 'faults.camera_dark' needs perception.neighbors.model 'uvdar' or 'uvdar-points' (it is injected there)");
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.model=ideal", "faults.uvdar_latency.seconds=0.1"}); }),
            "--set faults.uvdar_latency.seconds=0.1: 'faults.uvdar_latency' needs perception.neighbors.model 'uvdar' or "
            "'uvdar-points' (it is injected there)");
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"perception.obstacles.model=known", "faults.laser.mode=none"}); }),
            "--set faults.laser.mode=none: 'faults.laser' needs perception.obstacles.model 'lidar' (it is injected there)");
  for (const char* key : {"faults.gnss_outage.start=1", "faults.gnss_jump.metres=1", "faults.imu_bias.accel=1",
                          "faults.motor.thrust_fraction=0.5"}) {
    const std::string name = std::string(key).substr(7, std::string(key).find('.', 7) - 7);
    EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"flight.model=kinematic", key}); }),
              "--set " + std::string(key) + ": 'faults." + name + "' needs flight.model 'full' (it is injected there)");
  }
  // The camera's name is the rig's: 'back' is not on the paper's.
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.uvdar.cameras=paper", "faults.camera_dark.camera=back"}); }),
            "--set faults.camera_dark.camera=back: 'faults.camera_dark.camera' must be one of all, left, right (the 'paper' "
            "rig), got 'back'");
}

// ---- The summary ------------------------------------------------------------------------------

TEST(FaultsSummary, EachConfiguredFaultWithWhatItInjectedAndNothingWithout) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kComplete);
  {
    const Scenario s = load_scenario(path, {});
    Simulator sim(s, 1);
    const RunSummary r = sim.run();
    EXPECT_FALSE(summary_json(s, r, RunInfo{}).contains("faults")) << "the outputs of a run without faults stay as they were";
  }
  const Scenario s = load_scenario(path, {"faults.gnss_outage.start=0.5", "faults.gnss_outage.duration=0.5",
                                          "faults.gnss_jump.t=1", "faults.gnss_jump.metres=2",
                                          "faults.imu_bias.t=1.5", "faults.imu_bias.accel=0.1",
                                          "faults.camera_dark.camera=left", "faults.camera_dark.duration=1",
                                          "faults.laser.start=1", "faults.uvdar_latency.start=0.5",
                                          "faults.uvdar_latency.duration=0.5", "faults.uvdar_latency.seconds=0.2",
                                          "faults.motor.agent=1", "faults.motor.t=1.8", "faults.motor.thrust_fraction=0.5"});
  Simulator sim(s, 1);
  const RunSummary r = sim.run();  // 2 s, 200 ticks, 2 UAVs.
  const auto j = summary_json(s, r, RunInfo{})["faults"];
  EXPECT_EQ(j["gnss_outage"]["start_s"], 0.5);
  EXPECT_EQ(j["gnss_outage"]["duration_s"], 0.5);
  EXPECT_EQ(j["gnss_outage"]["fixes_withheld"], 2 * 5) << "10 Hz";
  EXPECT_EQ(j["gnss_jump"]["offset_W_m"], nlohmann::ordered_json::array({2.0, 0.0, 0.0}));
  EXPECT_EQ(j["gnss_jump"]["fixes_offset"], 2 * 10);
  EXPECT_EQ(j["imu_bias"]["accel_x_B_mps2"], 0.1);
  EXPECT_EQ(j["imu_bias"]["samples_biased"], 2 * 50) << "every tick";
  EXPECT_EQ(j["camera_dark"]["camera"], "left");
  EXPECT_EQ(j["camera_dark"]["frames_darkened"], 2 * 60) << "60 fps, one camera";
  EXPECT_EQ(j["laser"]["mode"], "none");
  EXPECT_TRUE(j["laser"]["duration_s"].is_null()) << "to the end of the run";
  EXPECT_EQ(j["laser"]["scans_replaced"], 2 * 20) << "20 Hz";
  EXPECT_EQ(j["uvdar_latency"]["seconds"], 0.2);
  EXPECT_EQ(j["uvdar_latency"]["frames_delayed"], 2 * 30 * 3) << "three cameras";
  EXPECT_EQ(j["motor"]["agent"], 1);
  EXPECT_EQ(j["motor"]["motor"], 0);
  EXPECT_EQ(j["motor"]["ticks_degraded"], 20);
  EXPECT_EQ(r.numerical_warnings, 0);
}

// ---- The onboard reaction (agent/health_monitor.hpp) ------------------------------------------

// Two UAVs toward three trunks (a sparse forest), long enough to take off, lose a sensor at 8 s, and land.
const std::string kReaction =
    "name: t\n"
    "duration: 30\n"
    "world:\n"
    "  cylinders:\n"
    "    - {center: [10, -1], radius: 0.3}\n"
    "    - {center: [11, 3], radius: 0.3}\n"
    "    - {center: [12, 6], radius: 0.3}\n"
    "swarm:\n"
    "  count: 2\n"
    "  start: {positions: [[0, 0, 3], [0, 4, 3]]}\n"
    "  goal: [30, 2, 3]\n"
    "perception:\n"
    "  neighbors: {model: uvdar-points}\n"
    "  obstacles: {model: lidar}\n"
    "flight: {model: full}\n";

void expect_every_uav_landed_after(const std::string& path, const std::vector<std::string>& sets,
                                   const std::string& failsafe, double from_s, double within_s) {
  const Scenario s = load_scenario(path, sets);
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  EXPECT_EQ(r.collisions_uav_uav, 0);
  EXPECT_EQ(r.collisions_uav_obstacle, 0);
  EXPECT_EQ(r.flight.landed, 2);
  ASSERT_EQ(r.agents_why.size(), 2u);
  for (const auto& w : r.agents_why) {
    EXPECT_EQ(w.failsafe, failsafe);
    EXPECT_GE(w.failsafe_t_s, from_s);
    EXPECT_LE(w.failsafe_t_s, from_s + within_s);
    EXPECT_EQ(w.goals_reached, 0);
    EXPECT_EQ(w.why.rfind("landed after " + failsafe + " at ", 0), 0u) << w.why;
  }
  const auto j = summary_json(s, r, RunInfo{});
  ASSERT_TRUE(j.contains("agents_why"));
  EXPECT_EQ(j["agents_why"][0]["failsafe"], failsafe);
}

TEST(FaultsReaction, ALostLaserLandsEveryUavWhereItIsAndTheSummarySaysWhy) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kReaction);
  // Garbage: no scan at all, found at the third (20 Hz).
  expect_every_uav_landed_after(path, {"faults.laser.start=8", "faults.laser.mode=garbage"}, "laser lost", 8.0, 0.15);
  // No return while the trunks (about 6 m ahead) cannot have left the range: found the same way.
  expect_every_uav_landed_after(path, {"faults.laser.start=8"}, "laser lost", 8.0, 0.15);
}

TEST(FaultsReaction, ALostPositionLandsEveryUavAndTheSummarySaysWhy) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kReaction);
  expect_every_uav_landed_after(path, {"faults.gnss_outage.start=8"}, "position lost", 8.0, 5.0);
}

TEST(FaultsReaction, DarkCamerasLandEveryUavThatSeesItsNeighborsGo) {
  // Three UAVs (each sees two neighbors), every camera dark from 8 s.
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kReaction);
  const Scenario s = load_scenario(path, {"swarm.count=3", "swarm.start.positions=[[0, 0, 3], [0, 4, 3], [-3, 2, 3]]",
                                          "faults.camera_dark.start=8"});
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  EXPECT_EQ(r.collisions_uav_uav, 0);
  EXPECT_EQ(r.flight.landed, 3);
  ASSERT_EQ(r.agents_why.size(), 3u);
  for (const auto& w : r.agents_why) {
    EXPECT_EQ(w.failsafe, "cameras lost") << w.why;
    // The last fixes (by 8.0 s) age 0.3 s, the crowd goes unfixed, 0.5 s later the cameras are in
    // doubt (the UAV stops), and with no fix in 1 s more they are lost.
    EXPECT_GE(w.failsafe_t_s, 8.0 + 0.5 + 1.0);
    EXPECT_LE(w.failsafe_t_s, 8.0 + 0.3 + 0.5 + 1.0 + 0.01);
  }
}

TEST(FaultsReaction, AGnssJumpMovesTheOdometryFrameNotTheUavs) {
  // 5 m along x at 8 s: the estimator gates it for 1 s, then re-initialises; the MPC's model and every
  // stage's memory move with the frame, so the bodies fly on (without that they lurched at 5 m/s).
  ScratchDir dir;
  const Scenario s = load_scenario(dir.write("s.yaml", kReaction),
                                   {"faults.gnss_jump.t=8", "faults.gnss_jump.metres=5", "duration=14"});
  Simulator sim(s, 1);
  double fastest_mps = 0.0;
  while (sim.state().t_s < 14.0 - 1e-9) {
    sim.step();
    if (sim.state().t_s > 8.0)
      for (const Vec3& v : sim.state().v_W) fastest_mps = std::max(fastest_mps, v.head<2>().norm());
  }
  EXPECT_LT(fastest_mps, s.swarm.agent.model.max_speed_mps + 0.5);
  for (int i = 0; i < 2; ++i) {
    const AgentStatus st = status_of(sim.onboard(i));
    EXPECT_NEAR(st.frame_jump_m, 5.0, 0.3);
    EXPECT_NEAR(st.frame_jump_t_s, 9.0, 0.15) << "10 rejected fixes at 10 Hz";
  }
}

TEST(FaultsReaction, NoFailsafeWithoutAFaultAndAMissedGoalSaysSo) {
  ScratchDir dir;
  const Scenario s = load_scenario(dir.write("s.yaml", kReaction), {"duration=12"});
  Simulator sim(s, 1);
  const RunSummary r = sim.run();  // 12 s: not enough for the take-off and 30 m.
  ASSERT_EQ(r.agents_why.size(), 2u);
  for (const auto& w : r.agents_why) {
    EXPECT_TRUE(w.failsafe.empty());
    EXPECT_NE(w.why.find("not reached"), std::string::npos) << w.why;
  }
}

TEST(FaultsDeterminism, BitIdenticalForOneAndTwoThreadsWithEveryFault) {
  // Two UAVs with UVDAR: the pool steps them in parallel; each fault's state is its agent's own.
  ScratchDir dir;
  const Scenario s = load_scenario(dir.write("s.yaml", kComplete),
                                   {"faults.gnss_outage.start=0.3", "faults.gnss_outage.duration=0.4",
                                    "faults.gnss_jump.t=0.8", "faults.gnss_jump.metres=1", "faults.imu_bias.accel=0.1",
                                    "faults.camera_dark.camera=right", "faults.camera_dark.start=0.5",
                                    "faults.laser.start=0.6", "faults.laser.duration=0.3",
                                    "faults.uvdar_latency.start=0.4", "faults.uvdar_latency.seconds=0.15",
                                    "faults.motor.t=1", "faults.motor.thrust_fraction=0.7"});
  Simulator one(s, 1), two(s, 2);
  for (int k = 0; k < 200; ++k) {
    one.step();
    two.step();
  }
  for (int i = 0; i < s.swarm.count; ++i) {
    EXPECT_EQ(one.state().p_W[static_cast<std::size_t>(i)], two.state().p_W[static_cast<std::size_t>(i)]);
    EXPECT_EQ(one.state().v_W[static_cast<std::size_t>(i)], two.state().v_W[static_cast<std::size_t>(i)]);
  }
}

}  // namespace
}  // namespace uvswarm::sim
