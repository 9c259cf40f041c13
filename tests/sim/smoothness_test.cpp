// The summary's smoothness (RunSummary::mean_horizontal_accel_mps2, path_ratio): from the truth,
// per UAV, averaged; a straight flight has a ratio of 1, a detour more, no goals none.
#include "uvswarm/sim/recorder.hpp"
#include "uvswarm/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "scenario_file.hpp"

namespace uvswarm::sim {
namespace {

// Keeps the peak and the last horizontal speed of agent 0 (trajectory ticks).
struct SpeedWatch : RunObserver {
  double peak_mps = 0.0, last_mps = 0.0;
  void on_trajectory(const SimState& s) override {
    last_mps = s.v_W[0].head<2>().norm();
    peak_mps = std::max(peak_mps, last_mps);
  }
};

TEST(Smoothness, StraightFlightToAGoalHasARatioOfOneAndLittleAcceleration) {
  // One UAV, nothing in the way: it speeds up toward the goal, cruises at v_m, stops at the goal
  // (overshooting by about half a metre) and hovers there.
  const Scenario s = load_scenario(write_scenario("straight", R"(
name: straight
duration: 40
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [40, 0, 5]
)"),
                                   {});
  Simulator sim(s, 1);
  SpeedWatch watch;
  const RunSummary r = sim.run(&watch);
  ASSERT_EQ(r.goal_reached_fraction, 1.0);
  ASSERT_TRUE(r.path_ratio);
  // Path >= progress on every leg (triangle inequality); equal on a straight line.
  EXPECT_GE(*r.path_ratio, 1.0 - 1e-9);
  EXPECT_LT(*r.path_ratio, 1.05);
  ASSERT_TRUE(r.mean_horizontal_accel_mps2);
  // From rest up to the peak and down to the last speed, |a_h| integrates to at least the speed's
  // total variation, 2 peak - last (airborne the whole run at the kinematic level).
  ASSERT_GT(watch.peak_mps, 1.0);
  EXPECT_GE(*r.mean_horizontal_accel_mps2 * s.duration_s, 2.0 * watch.peak_mps - watch.last_mps - 1e-6);
  // Small: a tenth of the vehicle's limit (flight.max_accel, 3 m/s²), the stop at the goal included.
  EXPECT_LT(*r.mean_horizontal_accel_mps2, 0.1 * s.flight.max_accel_mps2);
}

TEST(Smoothness, SpeedingUpOnALineIntegratesToTheSpeedGained) {
  // Stopped after 4 s, still speeding up toward a far goal at its own height: v_xy grows along +x
  // only, so ∫|a_h| dt is exactly the final horizontal speed, and the path is the progress.
  const Scenario s = load_scenario(write_scenario("line", R"(
name: line
duration: 4
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [100, 0, 5]
flight: {max_accel: 0.4}
)"),
                                   {});
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  const Vec3 v = sim.state().v_W[0];
  ASSERT_GT(v.x(), 1.0);
  ASSERT_LT(v.x(), s.swarm.agent.model.max_speed_mps - 0.1);  // Not yet cruising at v_m.
  ASSERT_TRUE(r.mean_horizontal_accel_mps2);
  EXPECT_NEAR(*r.mean_horizontal_accel_mps2 * s.duration_s, v.head<2>().norm(), 1e-9);
  ASSERT_TRUE(r.path_ratio);
  EXPECT_NEAR(*r.path_ratio, 1.0, 1e-9);  // The open leg: progress up to the run's end.
}

TEST(Smoothness, GoingRoundAWallGivesARatioClearlyAboveOne) {
  // The wall blocks the straight line from the start to the goal (radius r = 3.1 m). The shortest
  // way round its nearer end, a sharp corner at (0, 5), is sqrt(10² + 3²) + sqrt(12² + 5²) = 23.4 m
  // against 22.1 m straight: ratio >= (23.4 - r) / (22.1 - r) = 1.07; keeping clear of the wall
  // makes the real detour much longer (1.54 with the shipped model).
  const Scenario s = load_scenario(write_scenario("wall", R"(
name: wall
duration: 40
world:
  walls:
    - {from: [0, -5], to: [0, 5], thickness: 0.5, height: 20}
swarm:
  start: {positions: [[-10, 2, 5]]}
  goal: [12, 0, 5]
)"),
                                   {});
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  ASSERT_EQ(r.goal_reached_fraction, 1.0);
  EXPECT_EQ(r.collisions_uav_obstacle, 0);
  ASSERT_TRUE(r.path_ratio);
  EXPECT_GT(*r.path_ratio, 1.2);
  EXPECT_LT(*r.path_ratio, 2.0);
}

TEST(Smoothness, NoGoalsGiveANullRatio) {
  const Scenario s = load_scenario(write_scenario("nogoal", R"(
name: nogoal
duration: 10
swarm:
  count: 3
  start: {positions: [[0, 0, 5], [4, 0, 5], [0, 4, 5]]}
)"),
                                   {});
  ASSERT_TRUE(s.swarm.goals_W.empty());
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  EXPECT_FALSE(r.path_ratio);
  ASSERT_TRUE(r.mean_horizontal_accel_mps2);  // The three still move apart to their spacing.
  EXPECT_GT(*r.mean_horizontal_accel_mps2, 0.0);
  const nlohmann::ordered_json j = summary_json(s, r, {});
  ASSERT_TRUE(j.contains("smoothness"));
  EXPECT_TRUE(j["smoothness"]["path_ratio"].is_null());
  EXPECT_DOUBLE_EQ(j["smoothness"]["mean_horizontal_accel_mps2"].get<double>(), *r.mean_horizontal_accel_mps2);
}

TEST(Smoothness, LessThanAMetreOfProgressGivesANullRatio) {
  // Stopped after 0.5 s: the UAV has barely started toward its goal.
  const Scenario s = load_scenario(write_scenario("short", R"(
name: short
duration: 0.5
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [40, 0, 5]
)"),
                                   {});
  Simulator sim(s, 1);
  EXPECT_FALSE(sim.run().path_ratio);
}

TEST(Smoothness, FullFlightCountsOnlyTheAirborneTicks) {
  // Take-off from the ground, a 15 m hop, landing: the ticks resting on the ground (truth z <= 0.1 m
  // at either end of the tick) are no flight. The same run stepped by hand gives the reference.
  const Scenario s = load_scenario(write_scenario("hop", R"(
name: hop
duration: 60
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [15, 0, 5]
flight: {model: full}
)"),
                                   {});
  Simulator by_hand(s, 1);
  double integral_mps = 0.0, airborne_s = 0.0;
  const long ticks = std::lround(s.duration_s / s.dt_s);
  for (long k = 0; k < ticks; ++k) {
    const Vec3 p0 = by_hand.state().p_W[0], v0 = by_hand.state().v_W[0];
    by_hand.step();
    const Vec3 p1 = by_hand.state().p_W[0], v1 = by_hand.state().v_W[0];
    if (p0.z() > 0.1 && p1.z() > 0.1) {
      integral_mps += (v1 - v0).head<2>().norm();
      airborne_s += s.dt_s;
    }
  }
  ASSERT_LT(airborne_s, s.duration_s - 5.0) << "the UAV must spend a while on the ground for the check to mean anything";
  ASSERT_GT(airborne_s, 10.0);
  Simulator sim(s, 1);
  const RunSummary r = sim.run();
  ASSERT_EQ(r.flight.landed, 1);
  ASSERT_TRUE(r.mean_horizontal_accel_mps2);
  EXPECT_NEAR(*r.mean_horizontal_accel_mps2, integral_mps / airborne_s, 1e-12);
  ASSERT_TRUE(r.path_ratio);
  EXPECT_GE(*r.path_ratio, 1.0 - 1e-9);
  EXPECT_LT(*r.path_ratio, 1.3);
}

TEST(Smoothness, SameForOneAndTwoThreads) {
  // 40 UAVs: the thread pool is used.
  const Scenario s = load_scenario(write_scenario("forty", R"(
name: forty
duration: 8
seed: 7
world:
  walls:
    - {from: [30, -10], to: [30, -3], thickness: 0.4}
swarm:
  count: 40
  start: {center: [0, 0, 6], radii: [12, 12, 3], min_spacing: 2.5}
  goal: [40, 0, 6]
perception:
  neighbors: {model: noisy, sigma_r: 0.3, sigma_azimuth: 0.05, dropout: 0.1}
)"),
                                   {});
  Simulator one(s, 1), two(s, 2);
  const RunSummary a = one.run(), b = two.run();
  ASSERT_TRUE(a.path_ratio && b.path_ratio);
  EXPECT_EQ(*a.path_ratio, *b.path_ratio);
  EXPECT_EQ(a.mean_horizontal_accel_mps2, b.mean_horizontal_accel_mps2);
}

TEST(Smoothness, SummaryPlacesTheBlockAfterTheTopLevelMetrics) {
  const Scenario s = load_scenario(write_scenario("short", R"(
name: short
duration: 1
swarm:
  start: {positions: [[0, 0, 5]]}
  goal: [40, 0, 5]
)"),
                                   {});
  Simulator sim(s, 1);
  const nlohmann::ordered_json j = summary_json(s, sim.run(), {});
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  const auto at = std::find(keys.begin(), keys.end(), "smoothness");
  ASSERT_NE(at, keys.end());
  EXPECT_EQ(*(at - 1), "settled_spacing_m");
  EXPECT_EQ(*(at + 1), "perception");
  std::vector<std::string> inner;
  for (auto it = j["smoothness"].begin(); it != j["smoothness"].end(); ++it) inner.push_back(it.key());
  EXPECT_EQ(inner, (std::vector<std::string>{"mean_horizontal_accel_mps2", "path_ratio"}));
}

}  // namespace
}  // namespace uvswarm::sim
