// Scenario loading: the shipped scenarios load; bad scenarios fail with one located message that
// names the key; --set and --seed apply; start positions and forests are deterministic.
#include "uvswarm/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "../world/test_files.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::sim {
namespace {

using geometry::Vec2;
using test::ScratchDir;
using world::InputError;

const std::string kSourceDir = UVSWARM_SOURCE_DIR;
const std::string kOpen4 = kSourceDir + "/scenarios/open_4.yaml";
const std::string kForest9 = kSourceDir + "/scenarios/forest_9.yaml";

using test::error_of;

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A minimal valid scenario, to which tests append sections.
const std::string kMinimal =
    "name: t\n"
    "duration: 5\n"
    "swarm:\n"
    "  count: 3\n"
    "  start: {center: [0, 0, 5], radii: [4, 4, 1], min_spacing: 2.0}\n"
    "  goal: [20, 0, 5]\n";

// ---- The shipped scenarios --------------------------------------------------------------------

TEST(Scenario, EveryShippedScenarioLoads) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSourceDir + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    ++n;
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    Scenario s;
    try {
      s = load_scenario(path, {});
    } catch (const InputError& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    EXPECT_EQ(s.name, entry.path().stem().string()) << "the name matches the file name";
    EXPECT_EQ(s.file, path);
    EXPECT_GT(s.duration_s, 0.0);
    EXPECT_GE(s.swarm.count, 1);
    EXPECT_EQ(static_cast<int>(s.swarm.start.positions_W.size()), s.swarm.count);
    EXPECT_FALSE(s.swarm.goals_W.empty()) << "every shipped scenario flies somewhere";
    EXPECT_GT(s.swarm.goal_radius_m, 0.0);
    EXPECT_EQ(s.swarm.agent.mission.goals_W, s.swarm.goals_W);
    if (s.forest_requested > 0) {
      EXPECT_FALSE(s.world.cylinders.empty());
    }
  }
  EXPECT_GE(n, 6) << "scenarios/ holds the paper's scenarios";
}

TEST(Scenario, PaperScenariosDefaultToTheCompleteSystem) {
  // Issue 6: a newcomer's first run is the paper's figure 5 (UV vision, the laser, the flight stack).
  for (const char* name : {"narrow_passage_5", "wall_6", "forest_9", "forest_3", "open_4"}) {
    const Scenario s = load_scenario(kSourceDir + "/scenarios/" + name + ".yaml", {});
    EXPECT_EQ(s.neighbors.model, NeighborModel::kUvdar) << name;
    EXPECT_EQ(s.obstacles.model, ObstacleModel::kLidar) << name;
    EXPECT_EQ(s.flight.model, FlightModel::kFull) << name;
    EXPECT_TRUE(s.warnings.empty()) << name << ": " << (s.warnings.empty() ? "" : s.warnings.front());
  }
}

TEST(Scenario, TheFloorIsOnAndTheSensorMountsLevelByDefaultAndReachTheAgent) {
  const Scenario full = load_scenario(kForest9, {});
  EXPECT_EQ(full.swarm.agent.shaping.min_altitude_m, 1.0);
  EXPECT_FALSE(full.neighbors.uvdar.body_fixed);  // Level mounts (docs/uvdar.md, docs/lidar.md).
  EXPECT_FALSE(full.obstacles.lidar.body_fixed);
  EXPECT_FALSE(full.swarm.agent.neighbors.uvdar_body_fixed);
  EXPECT_FALSE(full.swarm.agent.obstacles.lidar_body_fixed);
  const Scenario set = load_scenario(kForest9, {"swarm.min_altitude=2.5", "perception.neighbors.uvdar.body_fixed=true",
                                                "perception.obstacles.lidar.body_fixed=true"});
  EXPECT_EQ(set.swarm.agent.shaping.min_altitude_m, 2.5);
  EXPECT_TRUE(set.neighbors.uvdar.body_fixed && set.swarm.agent.neighbors.uvdar_body_fixed);
  EXPECT_TRUE(set.obstacles.lidar.body_fixed && set.swarm.agent.obstacles.lidar_body_fixed);
  EXPECT_THROW(load_scenario(kForest9, {"swarm.min_altitude=-1"}), world::InputError);
}

// The ranging allows for its targets' tilt where they tilt: body-fixed LEDs at full flight.
TEST(Scenario, TheRangingAllowsForTheTargetsTiltWithBodyFixedLedsInFullFlight) {
  const auto tilt = [](const Scenario& s) { return s.swarm.agent.neighbors.uvdar->ranging.target_tilt_sigma_rad; };
  const std::string bf = "perception.neighbors.uvdar.body_fixed=true";
  EXPECT_EQ(tilt(load_scenario(kForest9, {})), 0.0);
  EXPECT_EQ(tilt(load_scenario(kForest9, {bf})), 0.1);
  EXPECT_EQ(tilt(load_scenario(kForest9, {bf, "flight.model=kinematic"})), 0.0);
  EXPECT_EQ(tilt(load_scenario(kForest9, {bf, "perception.neighbors.uvdar.target_tilt_sigma=0.05"})), 0.05);
  EXPECT_EQ(tilt(load_scenario(kForest9, {"perception.neighbors.uvdar.target_tilt_sigma=0.2"})), 0.2);
  EXPECT_THROW(load_scenario(kForest9, {"perception.neighbors.uvdar.target_tilt_sigma=-0.1"}), world::InputError);
}

// flight.max_horizontal_accel bounds the MPC's horizontal acceleration (and with it the approach
// cap's braking, a share of it); 0, the default, keeps the constraint set's.
TEST(Scenario, TheHorizontalAccelerationBoundTightensTheConstraintSetOnly) {
  const auto a_max = [](const Scenario& s) { return s.swarm.agent.flight->constraints.horizontal.a_max; };
  EXPECT_EQ(a_max(load_scenario(kForest9, {})), 2.0);  // medium
  const Scenario bound = load_scenario(kForest9, {"flight.max_horizontal_accel=1.2"});
  EXPECT_EQ(a_max(bound), 1.2);
  EXPECT_DOUBLE_EQ(bound.swarm.agent.shaping.approach_decel_mps2, 0.5 * 1.2);
  EXPECT_EQ(bound.swarm.agent.flight->constraints.vertical.a_max, 1.0);  // Untouched.
  EXPECT_EQ(a_max(load_scenario(kForest9, {"flight.max_horizontal_accel=5"})), 2.0);  // Never raised.
  EXPECT_THROW(load_scenario(kForest9, {"flight.max_horizontal_accel=-1"}), world::InputError);
}

TEST(Scenario, ForestScenariosGenerateTheirForestClearOfStartAndGoal) {
  const Scenario s = load_scenario(kForest9, {"world.forest.keep_out=2.5"});
  ASSERT_GT(s.forest_requested, 0);
  ASSERT_FALSE(s.world.cylinders.empty());
  // The keep-out margin holds around every start position and goal.
  for (const auto& c : s.world.cylinders) {
    for (const Vec3& p : s.swarm.start.positions_W)
      EXPECT_GE((c.center_W - p.head<2>()).norm(), 2.5 + c.radius_m);
    for (const Vec3& g : s.swarm.goals_W) EXPECT_GE((c.center_W - g.head<2>()).norm(), 2.5 + c.radius_m);
  }
  // Every seed flies its own forest; the same seed the same one.
  const Scenario again = load_scenario(kForest9, {"world.forest.keep_out=2.5"});
  const Scenario other = load_scenario(kForest9, {"world.forest.keep_out=2.5"}, 2);
  ASSERT_EQ(again.world.cylinders.size(), s.world.cylinders.size());
  for (std::size_t i = 0; i < s.world.cylinders.size(); ++i)
    EXPECT_EQ(again.world.cylinders[i].center_W, s.world.cylinders[i].center_W);
  ASSERT_FALSE(other.world.cylinders.empty());
  EXPECT_NE(other.world.cylinders.front().center_W, s.world.cylinders.front().center_W);
}

TEST(Scenario, ClearGoalsKeepsEachGoalsWholeRadiusFreeOfTrunks) {
  // forest_9's goal moved into its forest: with clear_goals no trunk stands in the goal's disc (sized
  // to hold the swarm), without it only the keep-out margin is free.
  const std::vector<std::string> inside = {"swarm.goal=[2, 0, 5]", "world.forest.density=0.07"};
  auto with = inside;
  with.push_back("world.forest.clear_goals=true");
  const Scenario cleared = load_scenario(kForest9, with), plain = load_scenario(kForest9, inside);
  const Vec2 g = cleared.swarm.goals_W.front().head<2>();
  const double radius = cleared.swarm.goal_radius_m;
  ASSERT_GT(radius, 4.0);
  ASSERT_FALSE(cleared.world.cylinders.empty());
  for (const auto& c : cleared.world.cylinders) EXPECT_GE((c.center_W - g).norm(), radius + c.radius_m);
  const auto in_disc = std::count_if(plain.world.cylinders.begin(), plain.world.cylinders.end(), [&](const auto& c) {
    return (c.center_W - g).norm() < radius + c.radius_m;
  });
  EXPECT_GT(in_disc, 0) << "the check means nothing if trunks stand outside the disc anyway";
}

TEST(Scenario, ForestSeedFixesTheForestAcrossRunSeeds) {
  const Scenario a = load_scenario(kForest9, {"world.forest.seed=5"}, 1);
  const Scenario b = load_scenario(kForest9, {"world.forest.seed=5"}, 2);
  ASSERT_EQ(a.world.cylinders.size(), b.world.cylinders.size());
  ASSERT_FALSE(a.world.cylinders.empty());
  for (std::size_t i = 0; i < a.world.cylinders.size(); ++i)
    EXPECT_EQ(a.world.cylinders[i].center_W, b.world.cylinders[i].center_W);
  EXPECT_NE(a.swarm.start.positions_W, b.swarm.start.positions_W) << "the start still follows the run seed";
}

TEST(Scenario, DefaultsOfAMinimalScenario) {
  ScratchDir dir;
  const Scenario s = load_scenario(dir.write("s.yaml", kMinimal), {});
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.duration_s, 5.0);
  EXPECT_EQ(s.dt_s, 0.01);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.swarm.count, 3);
  EXPECT_EQ(s.neighbors.model, NeighborModel::kIdeal);
  EXPECT_EQ(s.obstacles.model, ObstacleModel::kKnown);
  EXPECT_EQ(s.flight.model, FlightModel::kKinematic);
  EXPECT_EQ(s.neighbors.rate_hz, s.swarm.agent.model.rate_hz) << "direct localization at the model's rate";
  EXPECT_EQ(s.swarm.body_radius_m, 0.4);
  EXPECT_TRUE(s.world.cylinders.empty());
  EXPECT_TRUE(s.world.walls.empty());
  EXPECT_EQ(s.forest_requested, 0);
  EXPECT_EQ(to_string(s.neighbors.model), "ideal");
  EXPECT_EQ(to_string(NeighborModel::kUvdarPoints), "uvdar-points");
  EXPECT_EQ(to_string(s.obstacles.model), "known");
  EXPECT_EQ(to_string(s.flight.model), "kinematic");
}

TEST(Scenario, ExplicitObstaclesAndPositionsAreRead) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "name: t\n"
                                     "world:\n"
                                     "  cylinders:\n"
                                     "    - {center: [5, 1], radius: 0.3, height: 8}\n"
                                     "  walls:\n"
                                     "    - {from: [10, -3], to: [10, 3], thickness: 0.5}\n"
                                     "swarm:\n"
                                     "  start:\n"
                                     "    positions: [[0, 0, 5], [0, 3, 5]]\n"
                                     "  goals: [[20, 0, 5], [20, 10, 5]]\n"
                                     "  goal_radius: 2.5\n");
  const Scenario s = load_scenario(path, {});
  ASSERT_EQ(s.world.cylinders.size(), 1u);
  EXPECT_EQ(s.world.cylinders[0].center_W, Vec2(5, 1));
  EXPECT_EQ(s.world.cylinders[0].radius_m, 0.3);
  EXPECT_EQ(s.world.cylinders[0].height_m, 8.0);
  ASSERT_EQ(s.world.walls.size(), 1u);
  EXPECT_EQ(s.world.walls[0].a_W, Vec2(10, -3));
  EXPECT_EQ(s.world.walls[0].b_W, Vec2(10, 3));
  EXPECT_EQ(s.world.walls[0].thickness_m, 0.5);
  EXPECT_EQ(s.world.walls[0].height_m, 20.0);
  EXPECT_EQ(s.swarm.count, 2) << "the count follows the positions";
  ASSERT_EQ(s.swarm.start.positions_W.size(), 2u);
  EXPECT_EQ(s.swarm.start.positions_W[1], Vec3(0, 3, 5));
  ASSERT_EQ(s.swarm.goals_W.size(), 2u);
  EXPECT_EQ(s.swarm.goal_radius_m, 2.5);
  EXPECT_EQ(s.swarm.agent.mission.goal_radius_m, 2.5);
}

// ---- Errors -----------------------------------------------------------------------------------

TEST(ScenarioErrors, NegativeCylinderRadiusNamesTheKeyAndTheLine) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kMinimal +
                                                   "world:\n"
                                                   "  cylinders:\n"
                                                   "    - {center: [5, 1], radius: -0.5}\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":9:32: 'world.cylinders.0.radius' must be > 0, got -0.5");
}

TEST(ScenarioErrors, ACylinderNeedsACenter) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kMinimal +
                                                   "world:\n"
                                                   "  cylinders:\n"
                                                   "    - {radius: 0.5}\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }), path + ":9:7: a cylinder needs 'center: [x, y]'");
}

TEST(ScenarioErrors, CountAndPositionsMustAgree) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "name: t\n"
                                     "swarm:\n"
                                     "  count: 3\n"
                                     "  start:\n"
                                     "    positions: [[0, 0, 5], [0, 3, 5]]\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":5:16: 'swarm.start.positions' holds 2 positions but 'swarm.count' is 3");
}

TEST(ScenarioErrors, GoalAndGoalsAreExclusive) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kMinimal + "  goals: [[1, 2, 3]]\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":6:9: set either 'swarm.goal' or 'swarm.goals', not both");
}

TEST(Scenario, LapsFlyTheGoalsAgainAndKeepOneForestClearingPerGoal) {
  ScratchDir dir;
  const std::string base =
      "name: t\nduration: 5\n"
      "world:\n  forest: {min: [-20, -20], max: [20, 20], density: 0.05, min_spacing: 3}\n"
      "swarm:\n  count: 2\n  start: {center: [0, 0, 5], radii: [2, 2, 0], min_spacing: 2.0}\n"
      "  goals: [[10, 0, 5], [10, 10, 5]]\n";
  const Scenario once = load_scenario(dir.write("a.yaml", base), {});
  const Scenario looped = load_scenario(dir.write("b.yaml", base + "  laps: 3\n"), {});
  ASSERT_EQ(looped.swarm.goals_W.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(looped.swarm.goals_W[i], once.swarm.goals_W[i % 2]) << i;
  // The same places keep the same trunks out: the laps change the mission, not the forest.
  ASSERT_EQ(looped.world.cylinders.size(), once.world.cylinders.size());
  for (std::size_t i = 0; i < once.world.cylinders.size(); ++i)
    EXPECT_EQ(looped.world.cylinders[i].center_W, once.world.cylinders[i].center_W) << i;
}

TEST(ScenarioErrors, LapsNeedGoalsAndABoundedSequence) {
  ScratchDir dir;
  const std::string no_goals = "name: t\nduration: 5\nswarm:\n  count: 1\n  laps: 2\n";
  const std::string p1 = dir.write("a.yaml", no_goals);
  EXPECT_EQ(error_of([&] { load_scenario(p1, {}); }),
            p1 + ":5:9: 'swarm.laps' repeats the goals: set 'swarm.goals' too");
  const std::string p2 = dir.write("b.yaml", "name: t\nduration: 5\nswarm:\n  goals: [[1, 0, 5], [2, 0, 5]]\n");
  EXPECT_EQ(error_of([&] { load_scenario(p2, {"swarm.laps=10001"}); }).rfind("--set swarm.laps=10001: ", 0), 0u);
  EXPECT_EQ(error_of([&] { load_scenario(p2, {"swarm.laps=6000"}); }),
            "--set swarm.laps=6000: 'swarm.laps' x 2 goals is over 10000 goals");
}

TEST(ScenarioErrors, UnknownFidelityNameListsTheChoices) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kMinimal + "perception:\n  neighbors: {model: perfect}\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":8:22: 'perception.neighbors.model' must be one of ideal, noisy, uvdar-points, uvdar, got 'perfect'");
  EXPECT_EQ(error_of([&] { load_scenario(path, {"perception.neighbors.model=ideal", "flight.model=rigid"}); }),
            "--set flight.model=rigid: 'flight.model' must be one of kinematic, full, got 'rigid'");
}

TEST(ScenarioErrors, UnimplementedFidelitiesSaySo) {
  EXPECT_EQ(load_scenario(kOpen4, {"perception.obstacles.model=lidar"}).obstacles.model, ObstacleModel::kLidar);
  const Scenario full = load_scenario(kOpen4, {"flight.model=full"});
  EXPECT_EQ(full.flight.model, FlightModel::kFull);
  ASSERT_TRUE(full.swarm.agent.flight != nullptr);
  EXPECT_EQ(full.swarm.agent.flight->airframe.motor_count, 6);  // f550 by default
  EXPECT_EQ(load_scenario(kOpen4, {"flight.model=full", "flight.airframe=x500"}).swarm.agent.flight->airframe.motor_count, 4);
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"flight.model=full", "dt=0.02"}); }),
            "--set flight.model=full: flight.model 'full' runs at 100 Hz: it needs dt = 0.01 (got 0.020000)");
}

TEST(Scenario, FullFlightSpacesTheStartPositionsOnTheGround) {
  // The full level takes off from the spots below the start positions: their spacing is horizontal
  // there (forest_9 seed 3 had two spots 1.24 m apart under positions 3 m apart in 3D).
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scenario kin = load_scenario(kForest9, {"flight.model=kinematic", "perception.neighbors.model=noisy"}, seed);
    const Scenario full = load_scenario(kForest9, {"flight.model=full", "perception.neighbors.model=noisy"}, seed);
    const auto min_horizontal = [](const Scenario& s) {
      double d = 1e9;
      const auto& p = s.swarm.start.positions_W;
      for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) d = std::min(d, (p[i] - p[j]).head<2>().norm());
      return d;
    };
    EXPECT_GE(min_horizontal(full), full.swarm.start.min_spacing_m) << "seed " << seed;
    if (seed == 3) {
      EXPECT_LT(min_horizontal(kin), 1.5) << "the kinematic level keeps its 3D spacing";
    }
  }
}

TEST(Scenario, UvdarLevelsConfigureTheOnboardPipeline) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kMinimal + "perception:\n  neighbors:\n    model: uvdar\n"
                                                          "    uvdar: {blink: frequency, frame_drop: 0.2, sun_azimuth: 1.0}\n");
  const Scenario s = load_scenario(path, {});
  EXPECT_EQ(s.neighbors.model, NeighborModel::kUvdar);
  ASSERT_TRUE(s.swarm.agent.neighbors.uvdar != nullptr);
  EXPECT_EQ(s.swarm.agent.neighbors.uvdar->codebook.mode, uvdar::BlinkMode::kFrequency);
  EXPECT_EQ(s.neighbors.uvdar.frame_drop, 0.2);
  EXPECT_TRUE(s.neighbors.uvdar.sun);
  EXPECT_EQ(s.neighbors.uvdar.led_layout.name, "quadrotor");
  // Without UVDAR the agent has no pipeline.
  EXPECT_FALSE(load_scenario(kOpen4, {"perception.neighbors.model=noisy"}).swarm.agent.neighbors.uvdar != nullptr);
  EXPECT_TRUE(load_scenario(kOpen4, {"perception.neighbors.model=uvdar-points"}).swarm.agent.neighbors.uvdar != nullptr);
}

TEST(Scenario, UvdarRangingOptionsReachTheOnboardPipeline) {
  const Scenario d = load_scenario(kOpen4, {"perception.neighbors.model=uvdar"});
  ASSERT_TRUE(d.swarm.agent.neighbors.uvdar != nullptr);
  const uvdar::RangingParams def;
  EXPECT_EQ(d.swarm.agent.neighbors.uvdar->ranging.yaw_hypotheses, def.yaw_hypotheses);
  EXPECT_FALSE(d.swarm.agent.neighbors.uvdar_filter.decisive_reset);
  EXPECT_TRUE(d.swarm.agent.neighbors.uvdar->ranging.refine_yaw);
  const Scenario s = load_scenario(kOpen4, {"perception.neighbors.model=uvdar", "perception.neighbors.uvdar.yaw_grid=144",
                                            "perception.neighbors.uvdar.border_margin=8", "perception.neighbors.uvdar.outlier=1",
                                            "perception.neighbors.uvdar.unexplained_missing=0.05",
                                            "perception.neighbors.uvdar.misfit_to_bearing=true",
                                            "perception.neighbors.uvdar.decisive_reset=true",
                                            "perception.neighbors.uvdar.refine_yaw=false"});
  const uvdar::RangingParams& r = s.swarm.agent.neighbors.uvdar->ranging;
  EXPECT_EQ(r.yaw_hypotheses, 144);
  EXPECT_EQ(r.border_margin_px, 8.0);
  EXPECT_EQ(r.outlier_px, 1.0);
  EXPECT_EQ(r.unexplained_missing_weight, 0.05);
  EXPECT_TRUE(r.misfit_to_bearing);
  EXPECT_FALSE(r.refine_yaw);
  EXPECT_TRUE(s.swarm.agent.neighbors.uvdar_filter.decisive_reset);
}

TEST(ScenarioErrors, UvdarSettingsAreChecked) {
  EXPECT_TRUE(contains(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.uvdar.yaw_grid=0"}); }), "yaw_grid"));
  EXPECT_TRUE(contains(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.uvdar.unexplained_missing=2"}); }),
                       "unexplained_missing"));
  EXPECT_TRUE(contains(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.model=uvdar",
                                                              "perception.neighbors.uvdar.frame_drop=1"}); }),
                       "frame_drop must be < 1"));
  EXPECT_TRUE(contains(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.uvdar.layout=/nonexistent.yaml"}); }),
                       "cannot use this LED layout"));
  EXPECT_TRUE(contains(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.uvdar.bogus=1"}); }), "bogus"));
  // More UAVs than blink IDs: 9 UAVs cannot share 7 frequencies.
  ScratchDir dir;
  const std::string nine = dir.write("nine.yaml", "name: t\nswarm:\n  count: 9\n  start: {center: [0, 0, 5], radii: [12, 12, 1]}\n"
                                                  "perception:\n  neighbors: {model: uvdar, uvdar: {blink: frequency}}\n");
  EXPECT_TRUE(contains(error_of([&] { load_scenario(nine, {}); }), "swarm.count 9 needs that many blink IDs")) << error_of([&] { load_scenario(nine, {}); });
}

TEST(ScenarioErrors, StartRegionTooSmallForTheSwarm) {
  ScratchDir dir;
  // 3 UAVs pass the volume bound (below) but not the darts: the disc is 2 m wide, the spacing 2.5 m.
  const std::string path = dir.write("s.yaml",
                                     "name: t\n"
                                     "swarm:\n"
                                     "  count: 3\n"
                                     "  start: {center: [0, 0, 5], radii: [1, 1, 0], min_spacing: 2.5}\n");
  const std::string msg = error_of([&] { load_scenario(path, {}); });
  EXPECT_TRUE(starts_with(msg, path + ":4:10: the start region holds only 1 of 3 UAVs at min_spacing 2.5")) << msg;
  EXPECT_TRUE(contains(msg, "enlarge 'swarm.start.radii'")) << msg;
}

// Found by fuzzing (tests/fuzz/fuzz_scenario.cpp, a hang): 7314 UAVs in a region that holds at most
// 4847 by volume ((41.5 x 41.5 x 9.5) / 1.5^3) took minutes of darts, each checked against every
// UAV placed, before "holds only"; now the volume bound says so before any dart.
TEST(ScenarioErrors, StartRegionFarTooSmallFailsByVolume) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "name: t\n"
                                     "swarm:\n"
                                     "  count: 7314\n"
                                     "  start: {center: [0, 0, 15], radii: [40, 40, 8], min_spacing: 3}\n");
  const std::string msg = error_of([&] { load_scenario(path, {}); });
  EXPECT_TRUE(starts_with(msg, path + ":4:10: the start region holds at most 4847 of 7314 UAVs at min_spacing 3")) << msg;
  EXPECT_THROW(load_scenario(path, {}), PlacementError);
}

// A forest of density x area over an int's worth of trunks overflowed the count (and its 200 darts
// each); at most 10^6 trunks, an error at the density.
TEST(ScenarioErrors, ForestAskingForTooManyTrunks) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "name: t\n"
                                     "world:\n"
                                     "  forest: {min: [-1e6, -1e6], max: [1e6, 1e6], density: 1}\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":3:57: 'world.forest' asks for 4000000000000 trunks (density x area); at most 1000000");
}

// Groemer's bound: 10 m x 10 m at 3 m spacing holds at most 2*100/(sqrt(3)*9) + 20/3 + 1 = 20.5 centres.
TEST(ScenarioErrors, ForestDenserThanItsSpacingCanHold) {
  ScratchDir dir;
  const std::string forest = "name: t\nworld:\n  forest: {min: [0, 0], max: [10, 10], min_spacing: 3, density: ";
  const std::string swarm = "swarm: {count: 1}\n";
  const std::string path = dir.write("s.yaml", forest + "0.21}\n" + swarm);
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":3:65: 'world.forest' asks for 21 trunks (density x area), but at min_spacing 3.000000 m the "
                   "region holds at most 20");
  const Scenario s = load_scenario(dir.write("t.yaml", forest + "0.2}\n" + swarm), {});
  EXPECT_EQ(s.forest_requested, 20) << "at the bound: loads, and places what the darts find room for";
  EXPECT_LE(s.world.cylinders.size(), 20u);
}

// The darts are checked against the UAVs of the neighbouring cells only: in a crowded region (60
// UAVs at 28 % of the grown region's volume, most of them a cell or two apart) no pair is nearer.
TEST(ScenarioStart, CrowdedRegionKeepsTheSpacingAcrossCells) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml",
                                     "name: t\n"
                                     "swarm:\n"
                                     "  count: 60\n"
                                     "  start: {center: [0.5, -7, 15], radii: [10, 10, 4], min_spacing: 3}\n");
  const Scenario s = load_scenario(path, {});
  const auto& p = s.swarm.start.positions_W;
  ASSERT_EQ(p.size(), 60u);
  double nearest_m = 1e9;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) nearest_m = std::min(nearest_m, (p[i] - p[j]).norm());
  EXPECT_GE(nearest_m, 3.0);
  EXPECT_LT(nearest_m, 3.3) << "crowded: some pair is close to the spacing";
}

TEST(ScenarioErrors, UnknownKeysAnywhereAreReported) {
  ScratchDir dir;
  const std::string path = dir.write("s.yaml", kMinimal + "perception:\n  neighbors: {model: ideal, sigma: 0.1}\n");
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }),
            path + ":8:29: unknown key 'perception.neighbors.sigma' (did you mean 'perception.neighbors.sigma_r'?)");
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"swarm.modle.cohesion_weight=2"}); }),
            "--set swarm.modle.cohesion_weight=2: unknown key 'swarm.modle' (did you mean 'swarm.model'?)");
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"durations=3"}); }),
            "--set durations=3: unknown key 'durations' (did you mean 'duration'?)");
}

TEST(ScenarioErrors, NameAndSwarmAreRequired) {
  ScratchDir dir;
  const std::string no_name = dir.write("a.yaml", "duration: 5\nswarm: {count: 1}\n");
  EXPECT_EQ(error_of([&] { load_scenario(no_name, {}); }), no_name + ":1:1: the scenario needs a 'name'");
  const std::string no_swarm = dir.write("b.yaml", "name: t\nduration: 5\n");
  EXPECT_EQ(error_of([&] { load_scenario(no_swarm, {}); }), no_swarm + ":1:1: the scenario needs a 'swarm' section");
}

TEST(ScenarioErrors, SeparationWeightAndDesiredSpacingAreExclusive) {
  ScratchDir dir;
  const std::string path =
      dir.write("s.yaml", kMinimal + "  model: {separation_weight: 3.0, desired_spacing: 3.0}\n");
  const std::string msg = error_of([&] { load_scenario(path, {}); });
  EXPECT_TRUE(starts_with(msg, path + ":7:")) << msg;
  EXPECT_TRUE(contains(msg, "set either 'swarm.model.separation_weight' or 'swarm.model.desired_spacing', not both"))
      << msg;
  EXPECT_TRUE(contains(error_of([&] { load_scenario(kOpen4, {"swarm.model.desired_spacing=8"}); }),
                       "'swarm.model.desired_spacing' must be below neighbor_radius"));
}

TEST(ScenarioErrors, RatesFasterThanTheBaseTickAreRejected) {
  // The bound is 1/dt (100 Hz for dt = 0.01 s), and the error names the override that broke it.
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"perception.neighbors.rate=200"}); }),
            "--set perception.neighbors.rate=200: 'perception.neighbors.rate' must be in (0, 100], got 200");
  EXPECT_EQ(error_of([&] { load_scenario(kOpen4, {"dt=0.05", "swarm.model.rate=40"}); }),
            "--set swarm.model.rate=40: 'swarm.model.rate' must be in (0, 20], got 40");
  EXPECT_TRUE(contains(error_of([&] { load_scenario(kOpen4, {"dt=0.2"}); }), "'dt' must be in (0, 0.1], got 0.2"));
}

TEST(ScenarioErrors, MissingFile) {
  ScratchDir dir;
  const std::string path = (dir.path() / "absent.yaml").string();
  EXPECT_EQ(error_of([&] { load_scenario(path, {}); }), path + ":1:1: cannot read the file (no such file)");
}

// ---- Overrides and seeds ----------------------------------------------------------------------

TEST(ScenarioOverrides, SigmaRAndModelApply) {
  const Scenario s =
      load_scenario(kOpen4, {"perception.neighbors.model=noisy", "perception.neighbors.sigma_r=0.25",
                             "perception.neighbors.dropout=0.1", "perception.neighbors.latency=0.05"});
  EXPECT_EQ(s.neighbors.model, NeighborModel::kNoisy);
  EXPECT_EQ(s.neighbors.sigma_r_m, 0.25);
  EXPECT_EQ(s.neighbors.dropout, 0.1);
  EXPECT_EQ(s.neighbors.latency_s, 0.05);
  EXPECT_EQ(s.swarm.agent.own_state.history_s, 0.05 + 0.5) << "own history covers the latency";
  EXPECT_EQ(load_scenario(kOpen4, {}).neighbors.sigma_r_m, 0.0);
}

TEST(ScenarioOverrides, CountAndDurationApply) {
  const Scenario s = load_scenario(kOpen4, {"swarm.count=7", "duration=5", "swarm.start.radii=[8, 8, 2]",
                                            "swarm.start.min_spacing=2"});
  EXPECT_EQ(s.swarm.count, 7);
  EXPECT_EQ(s.swarm.start.positions_W.size(), 7u);
  EXPECT_EQ(s.duration_s, 5.0);
}

TEST(ScenarioOverrides, ModelKeysApply) {
  const Scenario printed = load_scenario(kOpen4, {"swarm.model.preset=printed"});
  EXPECT_EQ(printed.swarm.agent.model.neighbor_velocity, swarm::NeighborVelocity::kPrinted);
  EXPECT_EQ(printed.swarm.agent.model.obstacle_aggregation, swarm::ObstacleAggregation::kMean);
  const Scenario spaced = load_scenario(kOpen4, {"swarm.model.desired_spacing=4"});
  EXPECT_NEAR(swarm::pair_equilibrium_spacing_m(spaced.swarm.agent.model), 4.0, 1e-9);
  const Scenario agg = load_scenario(kOpen4, {"swarm.model.obstacle_aggregation=nearest",
                                              "swarm.model.separation_aggregation=mean"});
  EXPECT_EQ(agg.swarm.agent.model.obstacle_aggregation, swarm::ObstacleAggregation::kNearest);
  EXPECT_EQ(agg.swarm.agent.model.separation_aggregation, swarm::SeparationAggregation::kMean);
  EXPECT_TRUE(load_scenario(kOpen4, {}).swarm.agent.model.circulation_yields_cohesion);  // tuned
  EXPECT_FALSE(printed.swarm.agent.model.circulation_yields_cohesion);
  EXPECT_FALSE(
      load_scenario(kOpen4, {"swarm.model.circulation_yields_cohesion=false"}).swarm.agent.model.circulation_yields_cohesion);
  const Scenario stall = load_scenario(kOpen4, {"swarm.model.circulation_stall_time=0", "swarm.model.circulation_stall_distance=3"});
  EXPECT_EQ(stall.swarm.agent.model.circulation_stall_time_s, 0.0);
  EXPECT_EQ(stall.swarm.agent.model.circulation_stall_distance_m, 3.0);
  const Scenario tracker = load_scenario(kOpen4, {"swarm.tracker.alpha=1", "swarm.tracker.beta=1"});
  EXPECT_EQ(tracker.swarm.agent.neighbors.tracker.alpha, 1.0);
  EXPECT_EQ(tracker.swarm.agent.neighbors.tracker.beta, 1.0);
}

TEST(ScenarioOverrides, SeedArgumentReplacesTheFilesSeed) {
  EXPECT_EQ(load_scenario(kOpen4, {}).seed, 1u);
  EXPECT_EQ(load_scenario(kOpen4, {}, 42).seed, 42u);
  EXPECT_EQ(load_scenario(kOpen4, {"seed=9"}).seed, 9u);
  EXPECT_EQ(load_scenario(kOpen4, {"seed=9"}, 42).seed, 42u) << "--seed wins over the file and --set";
}

TEST(ScenarioStart, PositionsAreDeterministicForASeedAndRespectTheRegion) {
  const Scenario a = load_scenario(kForest9, {}, 3);
  const Scenario b = load_scenario(kForest9, {}, 3);
  const Scenario c = load_scenario(kForest9, {}, 4);
  EXPECT_EQ(a.swarm.start.positions_W, b.swarm.start.positions_W);
  EXPECT_NE(a.swarm.start.positions_W, c.swarm.start.positions_W);
  const StartSpec& st = a.swarm.start;
  ASSERT_EQ(static_cast<int>(st.positions_W.size()), a.swarm.count);
  for (std::size_t i = 0; i < st.positions_W.size(); ++i) {
    const Vec3 u = (st.positions_W[i] - st.region_center_W).cwiseQuotient(st.region_radii_m);
    EXPECT_LE(u.squaredNorm(), 1.0 + 1e-12) << "UAV " << i << " starts outside the region";
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE((st.positions_W[i] - st.positions_W[j]).norm(), st.min_spacing_m) << i << ", " << j;
  }
}

}  // namespace
}  // namespace uvswarm::sim

namespace uvswarm::sim {
namespace {

TEST(ScenarioWarnings, NoiseSetOnTheCommandLineForNeighborsOtherThanNoisyIsReported) {
  const std::string open4 = std::string(UVSWARM_SOURCE_DIR) + "/scenarios/open_4.yaml";
  const Scenario s = load_scenario(open4, {"perception.neighbors.model=ideal", "perception.neighbors.sigma_r=1"});
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0],
            "'perception.neighbors.sigma_r' has no effect with model 'ideal' (set perception.neighbors.model=noisy to use it)");
  EXPECT_TRUE(load_scenario(open4, {"perception.neighbors.model=noisy", "perception.neighbors.sigma_r=1"}).warnings.empty());
  // The same for UVDAR, the paper scenarios' default (figure 11's sigma_r sweep needs noisy neighbors).
  const Scenario u = load_scenario(open4, {"perception.neighbors.sigma_r=0.5"});
  ASSERT_EQ(u.warnings.size(), 1u);
  EXPECT_EQ(u.warnings[0],
            "'perception.neighbors.sigma_r' has no effect with model 'uvdar' (set perception.neighbors.model=noisy to use it)");
  // The forest's own noise settings are not warned about when it is switched to ideal.
  const std::string forest9 = std::string(UVSWARM_SOURCE_DIR) + "/scenarios/forest_9.yaml";
  EXPECT_TRUE(load_scenario(forest9, {"perception.neighbors.model=ideal"}).warnings.empty());
}

}  // namespace
}  // namespace uvswarm::sim
