// Issue 4's acceptance for the full flight level, through the CLI as a user would (a subset that
// keeps `make test` modest; docs/flight.md, "Integration", has all five paper scenarios, seeds 1-10):
// open_4 and forest_3 with `flight.model=full` and noisy neighbors (sigma_r = 0.3 m, sigma_azimuth =
// 0.05 rad), seeds 1-3: no UAV-UAV contact, min_uav_distance_m >= 1.5, every UAV took off and landed,
// the MPC never failed, no numerical warning, the estimator's own error a few centimetres.
// UVSWARM_QUICK=1 (the sanitizer build) runs seed 1 only.
// NOT asserted, because it does not hold yet (measured in docs/flight.md): every goal reached (e.g.
// open_4 seed 3 reaches 7 of 8: the GNSS bias, which no onboard sensor can observe, lets a UAV believe
// it reached a goal it did not) and zero obstacle contacts (5 in the 50 runs of the five scenarios).
// The issue stays open on these.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kSourceDir = UVSWARM_SOURCE_DIR;

using uvswarm::cli::test_support::kCheapLevels;
using uvswarm::cli::test_support::quick;

using uvswarm::cli::test_support::read_csv;
using uvswarm::cli::test_support::Row;


class FullFlightAcceptance : public ::testing::TestWithParam<std::string> {};

TEST_P(FullFlightAcceptance, NoUavContactTakeOffAndLanding) {
  const std::string scenario = GetParam();
  const fs::path out = fs::path(::testing::TempDir()) / ("flight-acceptance-" + scenario);
  const std::string cmd = std::string(UVSWARM_CLI) + " sweep " + kSourceDir + "/scenarios/" + scenario +
                          ".yaml --seeds " + (quick() ? "1" : "1..3") + kCheapLevels +
                          " --jobs 2 --set flight.model=full --set perception.neighbors.model=noisy"
                          " --set perception.neighbors.sigma_r=0.3 --set perception.neighbors.sigma_azimuth=0.05"
                          " --quiet --out " + out.string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  const auto rows = read_csv(out / "sweep.csv");
  fs::remove_all(out);
  ASSERT_EQ(rows.size(), quick() ? 1u : 3u);
  for (const Row& r : rows) {
    const std::string where = scenario + " seed " + r.at("seed");
    EXPECT_EQ(r.at("flight"), "full") << where;
    EXPECT_EQ(r.at("perception.neighbors"), "noisy") << where;
    EXPECT_EQ(r.at("collisions.uav_uav"), "0") << where;
    // Since the approach-speed cap (flight.approach_decel): no obstacle contact either, and every goal
    // (these seeds; docs/flight.md has all 50 runs and the goals that are still missed elsewhere).
    EXPECT_EQ(r.at("collisions.uav_obstacle"), "0") << where;
    EXPECT_EQ(r.at("collisions.uav_ground"), "0") << where;
    EXPECT_EQ(std::stod(r.at("goal_reached_fraction")), 1.0) << where;
    EXPECT_GE(std::stod(r.at("min_uav_distance_m")), 1.5) << where;
    EXPECT_EQ(r.at("flight_stack.took_off"), r.at("agents")) << where;
    EXPECT_EQ(r.at("flight_stack.landed"), r.at("agents")) << where;
    EXPECT_EQ(r.at("flight_stack.mpc_failures"), "0") << where;
    EXPECT_EQ(r.at("numerical_warnings"), "0") << where;
    // The estimator's own error (against the truth shifted by the GNSS bias) is centimetres.
    EXPECT_LT(std::stod(r.at("flight_stack.estimator_bias_corrected_rmse_m")), 0.15) << where;
  }
}

INSTANTIATE_TEST_SUITE_P(PaperScenarios, FullFlightAcceptance, ::testing::Values("open_4", "forest_3"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
