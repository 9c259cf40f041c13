// One scenario at the complete system (rendered UV frames through the onboard UVDAR pipeline, each
// UAV's own laser, the 6-DoF flight stack), run through the CLI from take-off to landing. Small enough
// to run in every suite, the sanitizer build's included (issue 21: `make test-asan` runs one
// complete-system scenario end to end).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
using uvswarm::cli::test_support::read_csv;

// Two UAVs past a trunk to one goal 14 m ahead, then landing: every stage of the onboard loop runs.
constexpr const char* kScenario = R"(name: complete_pair
duration: 60
seed: 3
world:
  cylinders:
    - {center: [7.0, 0.3], radius: 0.3}
swarm:
  count: 2
  start: {center: [0.0, 0.0, 3.0], radii: [2.0, 3.0, 0.0], min_spacing: 3.0}
  goal: [14.0, 0.0, 3.0]
perception:
  neighbors: {model: uvdar}
  obstacles: {model: lidar}
flight: {model: full}
)";

TEST(CompleteSystem, TwoUavsPastATrunkFromTakeOffToLanding) {
  const fs::path dir = fs::path(::testing::TempDir()) / "complete-system";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenario = dir / "pair.yaml";
  std::ofstream(scenario) << kScenario;
  const fs::path out = dir / "run";
  const std::string cmd = std::string(UVSWARM_CLI) + " run " + scenario.string() + " --quiet --threads 2 --out " + out.string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;

  std::ifstream f(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(f);
  EXPECT_EQ(s["perception"]["neighbors"].get<std::string>(), "uvdar");
  EXPECT_EQ(s["perception"]["obstacles"].get<std::string>(), "lidar");
  EXPECT_EQ(s["collisions"]["uav_uav"].get<int>(), 0);
  EXPECT_EQ(s["collisions"]["uav_obstacle"].get<int>(), 0);
  EXPECT_EQ(s["collisions"]["uav_ground"].get<int>(), 0);
  EXPECT_EQ(s["goal_reached_fraction"].get<double>(), 1.0);
  EXPECT_EQ(s["flight_stack"]["landed"].get<int>(), 2) << "both land before the end";
  EXPECT_GT(s["uvdar"]["frames"].get<double>(), 0.0);
  EXPECT_GT(s["lidar"]["scans"].get<double>(), 0.0);
  // Every state finite at every sample.
  const auto rows = read_csv(out / "trajectories.csv");
  ASSERT_FALSE(rows.empty());
  for (const auto& r : rows)
    for (const auto& [k, v] : r) EXPECT_TRUE(std::isfinite(std::stod(v))) << k << " = " << v;
  fs::remove_all(dir);
}

}  // namespace
