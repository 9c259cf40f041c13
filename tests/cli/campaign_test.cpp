// `uvswarm campaign` run as a user runs it: draws from a family file, campaign.csv, the draws'
// files (each runnable with `uvswarm run` to the same result), the recorded closest runs, the
// same output for the same seed whatever --jobs, and bad input: exit 2, one line, no directory.
// The draws fly the cheap levels for a few simulated seconds.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "cli_support.hpp"

namespace uvswarm::cli {
namespace {

namespace fs = std::filesystem;
using namespace test_support;
using test::ScratchDir;

const std::string kFamilies = std::string(UVSWARM_SOURCE_DIR) + "/scenarios/families/";
const std::string kQuick = kCheapLevels + " --set duration=12";

TEST(Campaign, WritesOneRowPerDrawTheDrawsFilesAndTheClosestRuns) {
  ScratchDir dir;
  const fs::path out = dir.path() / "c";
  const Result r = run_cli("campaign " + quote(kFamilies + "pillars.yaml") + " --draws 4 --jobs 2" + kQuick +
                               " --out " + quote(out.string()),
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = read_csv(out / "campaign.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const char* col : {"draw", "attempts", "seed", "draw.count", "draw.pillars", "draw.pillar_radius",
                          "collisions.uav_uav", "min_uav_distance_m", "goal_reached_fraction"})
    EXPECT_TRUE(rows[0].count(col)) << col;
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(fs::exists(out / "draws" / ("00" + std::to_string(k) + ".yaml")));
  int recorded = 0;
  for (const auto& e : fs::directory_iterator(out / "runs")) {
    ++recorded;
    for (const char* f : {"summary.json", "trajectories.csv", "metrics.csv", "world.json"})
      EXPECT_TRUE(fs::exists(e.path() / f)) << e.path() << " " << f;
  }
  EXPECT_EQ(recorded, 3);
  EXPECT_NE(r.out.find("contacts:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("min UAV distance: lowest"), std::string::npos) << r.out;

  // A draw's file runs alone to the row's numbers.
  const Result one = run_cli("run " + quote((out / "draws" / "002.yaml").string()) + " --quiet --out " +
                                 quote((dir.path() / "one").string()),
                             dir);
  ASSERT_EQ(one.status, 0) << one.err;
  const auto j = nlohmann::json::parse(read_file(dir.path() / "one" / "summary.json"));
  EXPECT_EQ(j["seed"].dump(), rows[2].at("seed"));
  EXPECT_EQ(j["min_uav_distance_m"].dump(), rows[2].at("min_uav_distance_m"));
  EXPECT_EQ(j["mean_uav_distance_m"].dump(), rows[2].at("mean_uav_distance_m"));
  EXPECT_EQ(j["agents"].dump(), rows[2].at("draw.count"));
}

TEST(Campaign, TheSameSeedGivesTheSameCampaignWhateverTheJobs) {
  ScratchDir dir;
  const auto run = [&](const std::string& name, const std::string& extra) {
    const Result r = run_cli("campaign " + quote(kFamilies + "forest.yaml") + " --draws 3 --quiet" + kQuick + extra +
                                 " --out " + quote((dir.path() / name).string()),
                             dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return without_wall_time(dir.path() / name / "campaign.csv");
  };
  const std::string a = run("a", " --jobs 1 --seed 5"), b = run("b", " --jobs 2 --seed 5"), c = run("c", " --seed 6");
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(read_file(dir.path() / "a" / "draws" / "001.yaml"), read_file(dir.path() / "b" / "draws" / "001.yaml"));
}

TEST(Campaign, ADrawThatCannotBeBuiltIsDrawnAgainAndCounted) {
  ScratchDir dir;
  // 12-14 UAVs 3 m apart do not fit in a start region of 5 m radius, often.
  const std::string fam = dir.write("crowd.yaml", "family: open\ndraw: {count: [12, 14], start_radius: [5, 9], goals: 1}\n");
  const Result r = run_cli("campaign " + quote(fam) + " --draws 3" + kQuick + " --out " + quote((dir.path() / "c").string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  int attempts = 0;
  for (const auto& row : read_csv(dir.path() / "c" / "campaign.csv")) attempts += std::stoi(row.at("attempts"));
  EXPECT_GT(attempts, 3);
  EXPECT_TRUE(std::regex_search(r.out, std::regex("3 draws \\(" + std::to_string(attempts - 3) +
                                                  " redrawn; [0-9]+: the start region cannot hold the swarm\\)")))
      << r.out;
}

TEST(Campaign, ABadFamilyFileExitsTwoWithOneLineAndWritesNothing) {
  ScratchDir dir;
  const auto check = [&](const std::string& text, const std::string& expected_suffix) {
    const std::string fam = dir.write("bad.yaml", text);
    const fs::path out = dir.path() / "never";
    const Result r = run_cli("campaign " + quote(fam) + " --draws 2 --out " + quote(out.string()), dir);
    EXPECT_EQ(r.status, 2) << text;
    EXPECT_EQ(r.err, fam + expected_suffix + "\n");
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(dir.path()))
      EXPECT_EQ(e.path().filename().string().find(".never"), std::string::npos) << e.path();  // No staging left.
  };
  check("family: forest\ndraw:\n  density: [0.08, 0.02]\n", ":3:12: 'draw.density': the range's min 0.08 is larger than its max 0.02");
  check("family: pillars\ndraw:\n  pillar_radius: -0.5\n", ":3:18: 'draw.pillar_radius' must be in (0, 10], got -0.5");
  check("family: wall\ndraw:\n  colour: red\n", ":3:3: unknown key 'draw.colour'");
  check("family: open\ndraw: {count: 14, start_radius: 1}\n",
        ":1:1: draw 0 could not be built in 50 attempts (the last: the start region cannot hold the swarm): widen the "
        "family's ranges");
  const Result r = run_cli("campaign " + quote(kFamilies + "open.yaml") + " --draws 2 --set swarm.cuont=3 --out " +
                               quote((dir.path() / "never").string()),
                           dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "--set swarm.cuont=3: unknown key 'swarm.cuont' (did you mean 'swarm.count'?)\n");
}

}  // namespace
}  // namespace uvswarm::cli
