// The UVDAR issue's acceptance, run through the CLI as a user would:
// - `uvswarm uvdar-eval`: id_accuracy >= 0.99 at every listed image speed; 2-10 m: distance RMSE
//   <= 0.6 m and azimuth RMSE <= 0.05 rad; crlb_ratio_distance <= 1.5. (The speed goals of the same
//   run are not asserted here: speed is checked by benchmarks, never by timed tests.)
// - open_4 with `uvdar` neighbors, seeds 1-10: no collision, every goal reached, min distance >= 1.5;
//   and with 20 % of the camera frames lost (seeds 1-3) or the sun low in the sky (seeds 1-2);
//   forest_9 with `uvdar`, seed 6 (the edge-aligned pair; seeds 1-10 are measured in docs/uvdar.md).
// UVSWARM_QUICK=1 (the sanitizer build, where one UVDAR run of open_4 takes minutes) skips the swarm
// runs (tests/sim covers the UVDAR levels under the sanitizers) and runs a shorter benchmark.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kSourceDir = UVSWARM_SOURCE_DIR;

using uvswarm::cli::test_support::kCheapLevels;
using uvswarm::cli::test_support::quick;

nlohmann::json summary_of_run(const std::string& args, const std::string& tag, const std::string& scenario = "open_4") {
  const fs::path out = fs::path(::testing::TempDir()) / ("uvdar-acceptance-" + tag);
  const std::string cmd = std::string(UVSWARM_CLI) + " run " + kSourceDir + "/scenarios/" + scenario + ".yaml" + kCheapLevels + " " + args +
                          " --quiet --threads 2 --out " + out.string();
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream f(out / "summary.json");
  nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  fs::remove_all(out);
  return j;
}

void expect_safe(const nlohmann::json& s, const std::string& what) {
  ASSERT_TRUE(s.is_object()) << what;
  EXPECT_EQ(s["collisions"]["uav_uav"].get<int>(), 0) << what;
  EXPECT_EQ(s["collisions"]["uav_obstacle"].get<int>(), 0) << what;
  EXPECT_EQ(s["collisions"]["uav_ground"].get<int>(), 0) << what;
  EXPECT_EQ(s["goal_reached_fraction"].get<double>(), 1.0) << what;
  EXPECT_GE(s["min_uav_distance_m"].get<double>(), 1.5) << what;
}

TEST(UvdarAcceptance, Open4WithUvdarNeighbors) {
  if (quick()) GTEST_SKIP() << "UVSWARM_QUICK: minutes per run under the sanitizers";
  const int seeds = 10;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto s = summary_of_run("--seed " + std::to_string(seed) + " --set perception.neighbors.model=uvdar", "open");
    expect_safe(s, "seed " + std::to_string(seed));
    EXPECT_EQ(s["perception"]["neighbors"].get<std::string>(), "uvdar");
  }
}

TEST(UvdarAcceptance, Forest9SeedWithAnEdgeAlignedPair) {
  // forest_9 seed 6: UAV 8's bit edges fall mid-exposure in UAV 4's cameras for the whole run; before
  // the edge reading (decoder step 7) UAV 4 never decoded UAV 8 and they collided. Seeds 1-10 are
  // measured in docs/uvdar.md (about 3 minutes); this one (~30 s) guards the fix.
  if (quick()) GTEST_SKIP() << "UVSWARM_QUICK: minutes per run under the sanitizers";
  const auto s = summary_of_run("--seed 6 --set perception.neighbors.model=uvdar", "forest", "forest_9");
  expect_safe(s, "forest_9 seed 6");
}

TEST(UvdarAcceptance, Open4SurvivesLostFrames) {
  if (quick()) GTEST_SKIP() << "UVSWARM_QUICK: minutes per run under the sanitizers";
  const int seeds = 3;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto s = summary_of_run("--seed " + std::to_string(seed) +
                                      " --set perception.neighbors.model=uvdar --set perception.neighbors.uvdar.frame_drop=0.2",
                                  "drop");
    expect_safe(s, "seed " + std::to_string(seed));
    const double lost = s["uvdar"]["frames_lost"].get<double>() / s["uvdar"]["frames"].get<double>();
    EXPECT_NEAR(lost, 0.2, 0.01);
  }
}

TEST(UvdarAcceptance, Open4SurvivesTheSunInView) {
  if (quick()) GTEST_SKIP() << "UVSWARM_QUICK: minutes per run under the sanitizers";
  const int seeds = 2;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto s = summary_of_run("--seed " + std::to_string(seed) +
                                      " --set perception.neighbors.model=uvdar --set perception.neighbors.uvdar.sun_azimuth=1.5"
                                      " --set perception.neighbors.uvdar.sun_elevation=0.15"
                                      " --set perception.neighbors.uvdar.reflections=3",
                                  "sun");
    expect_safe(s, "seed " + std::to_string(seed));
    EXPECT_GT(s["uvdar"]["frames_with_sun"].get<double>(), 0.2 * s["uvdar"]["frames"].get<double>())
        << "the sun must actually be in view for a good part of the run";
  }
}

TEST(UvdarAcceptance, EvalMeetsTheAccuracyGoals) {
  const fs::path out = fs::path(::testing::TempDir()) / "uvdar-acceptance-eval";
  const std::string cmd = std::string(UVSWARM_CLI) + " uvdar-eval --quiet --out " + out.string() +
                          (quick() ? " --episodes 2" : "");
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream f(out / "uvdar_eval.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  fs::remove_all(out);
  for (const char* s : {"0.3", "1.5", "3", "6"}) EXPECT_GE(j["id_accuracy_by_speed"][s].get<double>(), 0.99) << s << " px/frame";
  EXPECT_LE(j["ranging_2_10"]["rmse_distance_m"].get<double>(), 0.6);
  EXPECT_LE(j["ranging_2_10"]["rmse_azimuth_rad"].get<double>(), 0.05);
  EXPECT_LE(j["crlb_ratio_distance"].get<double>(), 1.5);
  EXPECT_GE(j["target_frames"].get<long>(), quick() ? 2000 : 10000);
}

// The ranging options (off by default; docs/uvdar.md "Ranging options") on seed 3, where the
// default ranging's crlb_ratio_distance is 2.09: with them it is 1.18.
TEST(UvdarAcceptance, EvalWithTheRangingOptionsMeetsTheBoundOnSeedThree) {
  if (quick()) GTEST_SKIP() << "UVSWARM_QUICK: the full benchmark only";
  const fs::path out = fs::path(::testing::TempDir()) / "uvdar-acceptance-eval-options";
  const std::string u = " --set perception.neighbors.uvdar.";
  const std::string cmd = std::string(UVSWARM_CLI) + " uvdar-eval --quiet --seed 3 --out " + out.string() + " --scenario " +
                          kSourceDir + "/scenarios/open_4.yaml" + u + "yaw_grid=144" + u + "border_margin=8" + u + "outlier=1" +
                          u + "unexplained_missing=0.05" + u + "misfit_to_bearing=true" + u + "decisive_reset=true";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream f(out / "uvdar_eval.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  fs::remove_all(out);
  EXPECT_LE(j["crlb_ratio_distance"].get<double>(), 1.5);
  EXPECT_LE(j["ranging_2_10"]["rmse_distance_m"].get<double>(), 0.6);
}

TEST(UvdarAcceptance, EvalSetWithoutAScenarioIsAnError) {
  const std::string cmd = std::string(UVSWARM_CLI) + " uvdar-eval --quiet --set perception.neighbors.uvdar.yaw_grid=144 --out " +
                          (fs::path(::testing::TempDir()) / "uvdar-eval-bad").string() + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << cmd;
}

// Targets seen from above (a UAV on the ground seen by one landing): the band is the one asked for.
TEST(UvdarAcceptance, EvalTakesTheElevationBandAskedFor) {
  const fs::path out = fs::path(::testing::TempDir()) / "uvdar-eval-above";
  const std::string cmd = std::string(UVSWARM_CLI) + " uvdar-eval --quiet --episodes 1 --elevation-deg -50,-30 --out " + out.string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream f(out / "uvdar_eval.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  fs::remove_all(out);
  EXPECT_NEAR(j["options"]["elevation_min_rad"].get<double>(), -50.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(j["options"]["elevation_max_rad"].get<double>(), -30.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_GT(j["target_frames"].get<long>(), 0);
}

TEST(UvdarAcceptance, EvalRefusesABadElevationBandAndWritesNothing) {
  for (const char* band : {"-30,-50", "-90,0", "x,1", "10", "1,2,3"}) {
    const fs::path out = fs::path(::testing::TempDir()) / "uvdar-eval-bad-band";
    fs::remove_all(out);
    const std::string cmd = std::string(UVSWARM_CLI) + " uvdar-eval --quiet --elevation-deg " + band + " --out " + out.string() + " 2>/dev/null";
    const int status = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << cmd;
    EXPECT_FALSE(fs::exists(out)) << band;
  }
}

}  // namespace
