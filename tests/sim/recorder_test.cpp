// The run recorder's perception files (neighbors.csv, uv.csv): estimates beside a truth of the same
// instant, and camera rows that the viewer and the figures can trust.
#include "uvswarm/sim/recorder.hpp"

#include "../cli/cli_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace uvswarm::sim {
namespace {

namespace fs = std::filesystem;

using cli::test_support::read_csv;  // The CLI tests' sweep.csv reader reads any of the run's CSV files.
using Rows = std::vector<cli::test_support::Row>;

fs::path record(const std::string& name, const std::vector<std::string>& sets) {
  const fs::path dir = fs::temp_directory_path() / ("uvswarm_recorder_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The cheap levels under the one being recorded (the shipped scenarios default to the complete system).
  std::vector<std::string> all = {"perception.neighbors.model=ideal", "perception.obstacles.model=known", "flight.model=kinematic"};
  all.insert(all.end(), sets.begin(), sets.end());
  const Scenario s = load_scenario(std::string(UVSWARM_SOURCE_DIR) + "/scenarios/open_4.yaml", all);
  Simulator sim(s, 2);
  CsvRecorder rec(dir.string(), s);
  sim.run(&rec);
  rec.close();
  return dir;
}

double num(const std::map<std::string, std::string>& r, const std::string& k) { return std::stod(r.at(k)); }

double error_m(const std::map<std::string, std::string>& r) {
  return std::hypot(num(r, "x_H_m") - num(r, "true_x_H_m"), num(r, "y_H_m") - num(r, "true_y_H_m"),
                    num(r, "z_H_m") - num(r, "true_z_H_m"));
}

TEST(Recorder, NeighborTruthIsTheTrajectoryOfTheSameInstant) {
  const fs::path dir = record("ideal", {"duration=5", "perception.neighbors.model=ideal"});
  const Rows rows = read_csv(dir / "neighbors.csv");
  ASSERT_GT(rows.size(), 4u * 3u * 40u);  // 4 UAVs x 3 neighbors x ~50 samples.
  // trajectories.csv rows of the same tick: the truth columns must be these positions, relative to the
  // observer and turned into its heading frame.
  std::map<std::pair<std::string, std::string>, std::map<std::string, std::string>> traj;
  for (const auto& r : read_csv(dir / "trajectories.csv")) traj[{r.at("t_s"), r.at("agent")}] = r;
  std::vector<double> errors;
  for (const auto& r : rows) {
    ASSERT_NE(r.at("agent"), "-1");
    EXPECT_EQ(r.at("id"), r.at("agent"));  // Ideal IDs are the agents' indices.
    EXPECT_NE(r.at("observer"), r.at("agent"));
    const auto& o = traj.at({r.at("t_s"), r.at("observer")});
    const auto& j = traj.at({r.at("t_s"), r.at("agent")});
    const double dx = num(j, "x_m") - num(o, "x_m"), dy = num(j, "y_m") - num(o, "y_m");
    const double yaw = num(o, "yaw_rad");
    EXPECT_NEAR(num(r, "true_x_H_m"), std::cos(yaw) * dx + std::sin(yaw) * dy, 2e-3);
    EXPECT_NEAR(num(r, "true_y_H_m"), -std::sin(yaw) * dx + std::cos(yaw) * dy, 2e-3);
    EXPECT_NEAR(num(r, "true_z_H_m"), num(j, "z_m") - num(o, "z_m"), 2e-3);
    errors.push_back(error_m(r));
  }
  // Ideal perception: the only error is the alpha-beta tracker's lag (centimetres).
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.03);
  EXPECT_LT(errors.back(), 0.2);
  EXPECT_FALSE(fs::exists(dir / "uv.csv"));  // No UV cameras at this level.
}

TEST(Recorder, UvdarRowsNameTheRightNeighborAndTheDecodedMarkersSitOnTruthBlobs) {
  const fs::path dir = record("uvdar", {"duration=8", "perception.neighbors.model=uvdar-points"});
  const Rows nb = read_csv(dir / "neighbors.csv");
  ASSERT_FALSE(nb.empty());
  double se = 0.0;
  for (const auto& r : nb) {
    ASSERT_NE(r.at("agent"), "-1");
    se += error_m(r) * error_m(r);
  }
  // UVDAR ranging errors are decimetres to a metre in open_4 (docs/uvdar.md); a misassigned or
  // non-simultaneous truth would be metres off.
  EXPECT_LT(std::sqrt(se / static_cast<double>(nb.size())), 1.0);

  const Rows uv = read_csv(dir / "uv.csv");
  std::map<std::string, int> kinds;
  for (const auto& r : uv) ++kinds[r.at("kind")];
  ASSERT_GT(kinds["0"], 50);
  ASSERT_GT(kinds["1"], 50);
  // Every lit decoded marker (kind 0 with an ID) has a truth blob of the same code within 3 px in the
  // same frame and camera.
  int checked = 0, matched = 0;
  for (const auto& d : uv) {
    if (d.at("kind") != "0" || d.at("id") == "-1") continue;
    ++checked;
    for (const auto& t : uv)
      if (t.at("kind") == "1" && t.at("t_s") == d.at("t_s") && t.at("observer") == d.at("observer") &&
          t.at("camera") == d.at("camera") && t.at("id") == d.at("id") &&
          std::hypot(num(t, "x_px") - num(d, "x_px"), num(t, "y_px") - num(d, "y_px")) < 3.0) {
        ++matched;
        break;
      }
  }
  ASSERT_GT(checked, 20);
  EXPECT_GE(matched, checked * 95 / 100) << matched << " of " << checked;
}

}  // namespace
}  // namespace uvswarm::sim
