// The lidar issue's acceptance, run through the CLI as a user would:
// - `uvswarm lidar-eval`: circle and line precision and recall >= 0.95 within 10 m; every garbage
//   scan flagged, none with an output. (Its microseconds per scan are measured there and by
//   bench_uvswarm's BM_LidarExtraction, never asserted by a timed test.)
// - the five paper scenarios with obstacles `lidar` and noisy neighbors (sigma_r 0.3 m,
//   sigma_azimuth 0.05 rad), flight kinematic, seeds 1-10: no collision, every goal reached.
// - scans replaced by garbage (all NaN) in flight: survived, each one a warning in summary.json.
// UVSWARM_QUICK=1 (the sanitizer build) runs seed 1 only and a shorter benchmark.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kSourceDir = UVSWARM_SOURCE_DIR;
const std::string kLidarNoisy =
    uvswarm::cli::test_support::kCheapLevels + " --set perception.obstacles.model=lidar --set perception.neighbors.model=noisy"
    " --set perception.neighbors.sigma_r=0.3 --set perception.neighbors.sigma_azimuth=0.05";

using uvswarm::cli::test_support::quick;

using uvswarm::cli::test_support::read_csv;
using uvswarm::cli::test_support::Row;


TEST(LidarAcceptance, EvalPrecisionAndRecall) {
  const fs::path out = fs::path(::testing::TempDir()) / "lidar-eval-acceptance";
  const std::string cmd = std::string(UVSWARM_CLI) + " lidar-eval --quiet --seed 1 --out " + out.string() +
                          (quick() ? " --layouts 10" : "");
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream f(out / "lidar_eval.json");
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  fs::remove_all(out);
  ASSERT_TRUE(j.is_object());
  EXPECT_GE(j["circle_precision"].get<double>(), 0.95);
  EXPECT_GE(j["circle_recall"].get<double>(), 0.95);
  EXPECT_GE(j["line_precision"].get<double>(), 0.95);
  EXPECT_GE(j["line_recall"].get<double>(), 0.95);
  EXPECT_GT(j["circles"]["true"].get<int>(), quick() ? 200 : 1000);
  EXPECT_GT(j["lines"]["true"].get<int>(), quick() ? 100 : 500);
  EXPECT_LT(j["mean_center_error_m"].get<double>(), 0.05);
  EXPECT_EQ(j["garbage"]["flagged"], j["garbage"]["scans"]);
  EXPECT_EQ(j["garbage"]["outputs"].get<int>(), 0);
  EXPECT_GT(j["us_per_scan"]["extraction"].get<double>(), 0.0);  // Measured (not asserted: a benchmark's job).
}

class LidarScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(LidarScenario, NoCollisionEveryGoal) {
  const std::string scenario = GetParam();
  const std::string seeds = quick() ? "1" : "1..10";
  const fs::path out = fs::path(::testing::TempDir()) / ("lidar-acceptance-" + scenario);
  const std::string cmd = std::string(UVSWARM_CLI) + " sweep " + kSourceDir + "/scenarios/" + scenario + ".yaml --seeds " +
                          seeds + kLidarNoisy + " --quiet --out " + out.string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  const auto rows = read_csv(out / "sweep.csv");
  fs::remove_all(out);
  ASSERT_EQ(rows.size(), quick() ? 1u : 10u);
  for (const Row& r : rows) {
    const std::string where = scenario + " lidar seed " + r.at("seed");
    EXPECT_EQ(r.at("perception.obstacles"), "lidar") << where;
    EXPECT_EQ(r.at("perception.neighbors"), "noisy") << where;
    EXPECT_EQ(r.at("collisions.uav_uav"), "0") << where;
    EXPECT_EQ(r.at("collisions.uav_obstacle"), "0") << where;
    EXPECT_EQ(r.at("collisions.uav_ground"), "0") << where;
    EXPECT_EQ(std::stod(r.at("goal_reached_fraction")), 1.0) << where;
    EXPECT_FALSE(r.at("time_to_goal_s").empty()) << where;
    EXPECT_GT(std::stol(r.at("lidar.scans")), 0) << where;
  }
}

INSTANTIATE_TEST_SUITE_P(Acceptance, LidarScenario,
                         ::testing::Values("narrow_passage_5", "wall_6", "forest_9", "forest_3", "open_4"));

TEST(LidarAcceptance, GarbageScansAreSurvivedAndCounted) {
  // 5 % of the scans all NaN: the flight goes on (the last obstacles are held for 0.5 s) and each
  // garbage scan is a warning in summary.json.
  const fs::path out = fs::path(::testing::TempDir()) / "lidar-acceptance-garbage";
  const std::string cmd = std::string(UVSWARM_CLI) + " run " + kSourceDir + "/scenarios/forest_3.yaml --seed 1" +
                          kLidarNoisy + " --set perception.obstacles.lidar.garbage=0.05 --quiet --out " + out.string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream f(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(f, nullptr, false);
  fs::remove_all(out);
  ASSERT_TRUE(s.is_object());
  const long injected = s["lidar"]["injected_garbage"].get<long>();
  EXPECT_GT(injected, 100);
  EXPECT_EQ(s["lidar"]["scan_warnings"].get<long>(), injected);
  EXPECT_EQ(s["collisions"]["uav_obstacle"].get<int>(), 0);
  EXPECT_EQ(s["collisions"]["uav_ground"].get<int>(), 0);
  EXPECT_EQ(s["goal_reached_fraction"].get<double>(), 1.0);
}

}  // namespace
