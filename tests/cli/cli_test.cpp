// The `uvswarm` command line, run as a user runs it (DESIGN §5): bad input exits 2 with one
// "file:line:col: message" line and leaves no output behind; a run writes summary.json (every
// field of §5), metrics.csv and trajectories.csv; results do not depend on the thread count;
// a sweep writes one row per run. Every run here is a few simulated seconds (milliseconds of wall time).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace uvswarm::cli {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

const std::string kSourceDir = UVSWARM_SOURCE_DIR;
const std::string kOpen4 = kSourceDir + "/scenarios/open_4.yaml";
const std::string kForest9 = kSourceDir + "/scenarios/forest_9.yaml";

using test_support::csv_cells;
using test_support::lines_of;
using test_support::quote;
using test_support::read_file;
using test_support::Result;
using test_support::run_cli;

// Entries of a directory (names), to prove nothing was left behind.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

// A bad-input case: the scenario text (or none for a missing file), and the line the error is on.
struct BadInput {
  const char* name;
  const char* yaml;  // nullptr: the file does not exist.
  int line;
  const char* message;  // Expected text after "file:line:col: " (a prefix).
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, ExitsTwoWithOneLocatedLineAndNoOutput) {
  const BadInput& c = GetParam();
  ScratchDir dir;
  fs::create_directories(dir.path() / "in");
  fs::create_directories(dir.path() / "out");
  const fs::path scenario = dir.path() / "in" / "bad.yaml";
  if (c.yaml) {
    std::ofstream(scenario) << c.yaml;
  }
  const fs::path target = dir.path() / "out" / "results";
  const Result r = run_cli("run " + quote(scenario.string()) + " --quiet --out " + quote(target.string()), dir);

  EXPECT_EQ(r.status, 2) << r.err;
  // Exactly one line: "file:line:col: message", at the expected place.
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(r.err.back(), '\n');
  static const std::regex located(R"(^(.+?):([0-9]+):([0-9]+): (.+)$)");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(lines[0], m, located)) << lines[0];
  EXPECT_EQ(m[1].str(), scenario.string());
  EXPECT_EQ(std::stoi(m[2].str()), c.line) << lines[0];
  EXPECT_GE(std::stoi(m[3].str()), 1);
  EXPECT_EQ(m[4].str().rfind(c.message, 0), 0u) << lines[0];
  EXPECT_TRUE(r.out.empty()) << r.out;
  // No output directory, and no hidden ".results.partial-*" sibling either.
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(entries(dir.path() / "out").empty()) << entries(dir.path() / "out").front();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    ::testing::Values(
        BadInput{"SyntaxError", "name: x\nswarm:\n  count: 2\n   bad: 3\n", 4, "YAML syntax error: "},
        BadInput{"UnknownKey", "name: x\nduration: 5\nswarm:\n  count: 2\n  cuont: 3\n", 5,
                 "unknown key 'swarm.cuont' (did you mean 'swarm.count'?)"},
        BadInput{"NegativeRadius",
                 "name: x\nduration: 5\nworld:\n  cylinders:\n    - {center: [1, 2], radius: -0.5}\nswarm:\n  count: 2\n",
                 5, "'world.cylinders.0.radius' must be > 0, got -0.5"},
        BadInput{"MissingFile", nullptr, 1, "cannot read the file (no such file)"},
        BadInput{"FaultNegativeDuration",
                 "name: x\nduration: 5\nswarm:\n  count: 2\nflight: {model: full}\nfaults:\n"
                 "  gnss_outage: {start: 1, duration: -2}\n",
                 7, "'faults.gnss_outage.duration' must be >= 0, got -2"},
        BadInput{"FaultUnknownCamera",
                 "name: x\nduration: 5\nswarm:\n  count: 2\nperception:\n  neighbors: {model: uvdar-points}\n"
                 "faults:\n  camera_dark: {camera: front, start: 1}\n",
                 8, "'faults.camera_dark.camera' must be one of all, left, right, back (the 'three' rig), got 'front'"}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return std::string(p.param.name); });

TEST(Cli, BadOverrideNamesTheOverride) {
  ScratchDir dir;
  const fs::path target = dir.path() / "results";
  const Result r = run_cli("run " + quote(kOpen4) + " --quiet --set swarm.count=abc --out " + quote(target.string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "--set swarm.count=abc: 'swarm.count' must be an integer, got 'abc'\n");
  EXPECT_FALSE(fs::exists(target));
}

TEST(Cli, BadSeedsAndUsageExitTwo) {
  ScratchDir dir;
  const fs::path target = dir.path() / "results";
  Result r = run_cli("sweep " + quote(kOpen4) + " --quiet --seeds 5..2 --out " + quote(target.string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "--seeds 5..2: the range is empty or too long\n");
  r = run_cli("run " + quote(kOpen4) + " --quiet --no-such-option", dir);
  EXPECT_EQ(r.status, 2);
  r = run_cli("", dir);
  EXPECT_EQ(r.status, 2) << "a subcommand is required";
  EXPECT_FALSE(fs::exists(target));
}

TEST(Cli, HelpExitsZero) {
  ScratchDir dir;
  Result r = run_cli("--help", dir);
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("run"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sweep"), std::string::npos) << r.out;
  r = run_cli("run --help", dir);
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--set"), std::string::npos) << r.out;
}

TEST(Cli, RunWritesTheResultsAndASummaryWithEveryField) {
  ScratchDir dir;
  const fs::path target = dir.path() / "out" / "results";
  const Result r = run_cli("run " + quote(kOpen4) + " --set duration=5 --quiet --out " + quote(target.string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_TRUE(r.out.empty()) << "--quiet prints nothing: " << r.out;
  for (const char* f : {"summary.json", "metrics.csv", "trajectories.csv"})
    EXPECT_TRUE(fs::is_regular_file(target / f)) << f;
  EXPECT_EQ(entries(dir.path() / "out"), std::vector<std::string>{"results"}) << "no staging leftovers";

  const nlohmann::json j = nlohmann::json::parse(read_file(target / "summary.json"));
  // Every field of DESIGN §5.
  for (const char* key : {"scenario", "seed", "agents", "sim_time_s", "wall_time_s", "realtime_factor", "collisions",
                          "min_uav_distance_m", "mean_uav_distance_m", "min_obstacle_distance_m",
                          "goal_reached_fraction", "time_to_goal_s", "order", "deviation_energy", "perception",
                          "flight"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["scenario"], "open_4");
  EXPECT_EQ(j["seed"], 1);
  EXPECT_EQ(j["agents"], 4);
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 5.0, 1e-6);
  EXPECT_GE(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_TRUE(j["realtime_factor"].is_number() || j["realtime_factor"].is_null());
  ASSERT_TRUE(j["collisions"].is_object());
  EXPECT_TRUE(j["collisions"]["uav_uav"].is_number_integer());
  EXPECT_TRUE(j["collisions"]["uav_obstacle"].is_number_integer());
  EXPECT_EQ(j["collisions"]["uav_obstacle"], 0) << "open space";
  EXPECT_TRUE(j["min_uav_distance_m"].is_number());
  EXPECT_GT(j["min_uav_distance_m"].get<double>(), 0.0);
  EXPECT_TRUE(j["mean_uav_distance_m"].is_number());
  EXPECT_GE(j["mean_uav_distance_m"].get<double>(), j["min_uav_distance_m"].get<double>());
  EXPECT_TRUE(j["min_obstacle_distance_m"].is_null()) << "no obstacles in open_4";
  EXPECT_GE(j["goal_reached_fraction"].get<double>(), 0.0);
  EXPECT_LE(j["goal_reached_fraction"].get<double>(), 1.0);
  EXPECT_TRUE(j["time_to_goal_s"].is_null()) << "four goals 30 m apart are not done in 5 s";
  EXPECT_TRUE(j["order"].is_number());
  EXPECT_LE(std::abs(j["order"].get<double>()), 1.0 + 1e-9);
  EXPECT_TRUE(j["deviation_energy"].is_number());
  ASSERT_TRUE(j["perception"].is_object());
  // The shipped scenarios default to the complete system (issue 6).
  EXPECT_EQ(j["perception"]["neighbors"], "uvdar");
  EXPECT_EQ(j["perception"]["obstacles"], "lidar");
  EXPECT_EQ(j["flight"], "full");
  for (const char* f : {"neighbors.csv", "uv.csv", "world.json"})
    EXPECT_TRUE(fs::is_regular_file(target / f)) << f;

  // CSV headers, and one trajectory row per agent per sample.
  const auto traj = lines_of(read_file(target / "trajectories.csv"));
  ASSERT_GT(traj.size(), 1u);
  EXPECT_EQ(traj[0].rfind("t_s,agent,x_m,y_m,z_m", 0), 0u) << traj[0];
  EXPECT_EQ((traj.size() - 1) % 4, 0u);
  const auto metrics = lines_of(read_file(target / "metrics.csv"));
  ASSERT_GT(metrics.size(), 1u);
  EXPECT_EQ(metrics[0].rfind("t_s,", 0), 0u) << metrics[0];
}

TEST(Cli, ResourcesLogsTheMemoryEveryTenSimulatedSecondsAndChangesNothingElse) {
  ScratchDir dir;
  const std::string common = "run " + quote(kOpen4) + " --set duration=25 --set flight.model=kinematic"
                             " --set perception.neighbors.model=ideal --quiet --out ";
  const fs::path with = dir.path() / "with", without = dir.path() / "without";
  Result r = run_cli(common + quote(with.string()) + " --resources", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(common + quote(without.string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(without / "resources.csv")) << "only on request";
  const auto rows = lines_of(read_file(with / "resources.csv"));
  ASSERT_EQ(rows.size(), 4u) << "a header, then t = 0, 10, 20 s";
  EXPECT_EQ(rows[0], "t_s,wall_s,rss_MiB");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto cells = test_support::csv_cells(rows[i]);
    ASSERT_EQ(cells.size(), 3u) << rows[i];
    EXPECT_NEAR(std::stod(cells[0]), 10.0 * static_cast<double>(i - 1), 1e-6) << rows[i];
    EXPECT_GT(std::stod(cells[2]), 1.0) << "a resident process holds more than 1 MiB: " << rows[i];
  }
  for (const char* f : {"trajectories.csv", "metrics.csv"})
    EXPECT_TRUE(read_file(with / f) == read_file(without / f)) << f;
}

TEST(Cli, SeedAndFidelityOverridesReachTheSummary) {
  ScratchDir dir;
  const fs::path target = dir.path() / "results";
  const Result r = run_cli("run " + quote(kOpen4) +
                               " --set duration=2 --seed 7 --set perception.neighbors.model=noisy"
                               " --set perception.neighbors.sigma_r=0.2 --set swarm.count=3 --quiet --out " +
                               quote(target.string()),
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(read_file(target / "summary.json"));
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["agents"], 3);
  EXPECT_EQ(j["perception"]["neighbors"], "noisy");
}

TEST(Cli, FaultsSetOnTheCommandLineAreCountedInTheSummary) {
  // open_4 at the complete system; the laser gives no returns from 1 s on; the run goes on (exit 0).
  ScratchDir dir;
  const fs::path target = dir.path() / "results";
  const Result r = run_cli("run " + quote(kOpen4) + " --set duration=2 --set faults.laser.start=1 --quiet --out " +
                               quote(target.string()),
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(read_file(target / "summary.json"));
  ASSERT_TRUE(j.contains("faults")) << j.dump();
  EXPECT_EQ(j["faults"].size(), 1u) << "only the configured fault";
  EXPECT_EQ(j["faults"]["laser"]["mode"], "none");
  EXPECT_EQ(j["faults"]["laser"]["scans_replaced"], 4 * 20) << "4 UAVs, 20 Hz, 1 s";
  const Result bad = run_cli("run " + quote(kOpen4) + " --set faults.motor.thrust_fraction=-0.1 --quiet --out " +
                                 quote((dir.path() / "bad").string()),
                             dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err,
            "--set faults.motor.thrust_fraction=-0.1: 'faults.motor.thrust_fraction' must be in [0, 1], got -0.1\n");
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

TEST(Cli, ARunReplacesAnOlderOutputWhole) {
  ScratchDir dir;
  const fs::path target = dir.path() / "out" / "results";
  fs::create_directories(target);
  std::ofstream(target / "stale.txt") << "from an older run\n";
  const Result r = run_cli("run " + quote(kOpen4) + " --set duration=1 --quiet --out " + quote(target.string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(target / "stale.txt"));
  EXPECT_TRUE(fs::is_regular_file(target / "summary.json"));
  EXPECT_EQ(entries(dir.path() / "out"), std::vector<std::string>{"results"}) << "no .old or .partial sibling";
}

TEST(Cli, AnInterruptedRunLeavesNothingBehind) {
  ScratchDir dir;
  const fs::path out = dir.path() / "out";
  const fs::path target = out / "results";
  const fs::path status = dir.path() / "status";
  fs::create_directories(out);
  // 1000 UAVs for 600 s take far longer than the test. SIGTERM once the run has started (its
  // staging directory exists): a background job of a non-interactive shell ignores SIGINT.
  std::string cmd = "(";
  cmd.append(UVSWARM_CLI).append(" run ").append(quote(kSourceDir + "/scenarios/scale_1000.yaml"));
  cmd.append(" --set duration=600 --quiet --out ").append(quote(target.string()));
  cmd.append(" 2>/dev/null & pid=$!; for i in $(seq 300); do ls -A ").append(quote(out.string()));
  cmd.append(" | grep -q partial && break; sleep 0.1; done; kill -TERM $pid; wait $pid; echo $? > ");
  cmd.append(quote(status.string())).append(")");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read_file(status), "130\n");
  EXPECT_TRUE(entries(out).empty()) << "no results and no .partial directory";
}

TEST(Cli, AnOutputPathThatIsAFileIsRefused) {
  ScratchDir dir;
  const std::string file = dir.write("results", "a user's file\n");
  const Result r = run_cli("run " + quote(kOpen4) + " --set duration=1 --quiet --out " + quote(file), dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("exists and is not a directory"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(file), "a user's file\n");
}

TEST(Cli, ResultsDoNotDependOnTheThreadCount) {
  // Nine UAVs in a forest with noisy, lossy perception: every random stream is exercised.
  ScratchDir dir;
  const std::string common = "run " + quote(kForest9) +
                             " --set duration=8 --set perception.neighbors.model=noisy"
                             " --set perception.neighbors.sigma_r=0.3 --set perception.neighbors.dropout=0.1"
                             " --quiet --out ";
  const fs::path one = dir.path() / "t1", two = dir.path() / "t2";
  Result r = run_cli(common + quote(one.string()) + " --threads 1", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(common + quote(two.string()) + " --threads 2", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"trajectories.csv", "metrics.csv"}) {
    const std::string a = read_file(one / f), b = read_file(two / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between --threads 1 and --threads 2";
  }
}

TEST(Cli, SweepWritesOneRowPerRunWithTheGridKeysFirst) {
  ScratchDir dir;
  const fs::path target = dir.path() / "out" / "sweep";
  const Result r = run_cli("sweep " + quote(kOpen4) +
                               " --grid perception.neighbors.sigma_r=0,0.5 --seeds 1..2 --set duration=5 --quiet"
                               " --set perception.neighbors.model=noisy --out " +
                               quote(target.string()),
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(entries(dir.path() / "out"), std::vector<std::string>{"sweep"});
  const auto rows = lines_of(read_file(target / "sweep.csv"));
  ASSERT_EQ(rows.size(), 5u) << "a header and 2 x 2 runs";
  EXPECT_EQ(rows[0].rfind("perception.neighbors.sigma_r,seed,", 0), 0u) << rows[0];
  for (const char* field : {"collisions.uav_uav", "min_uav_distance_m", "goal_reached_fraction", "order"})
    EXPECT_NE(rows[0].find(field), std::string::npos) << field;
  // Grid-major, seed-minor.
  EXPECT_EQ(rows[1].rfind("0,1,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("0,2,", 0), 0u) << rows[2];
  EXPECT_EQ(rows[3].rfind("0.5,1,", 0), 0u) << rows[3];
  EXPECT_EQ(rows[4].rfind("0.5,2,", 0), 0u) << rows[4];
  // Every row has as many cells as the header (agents_why, a list, is one quoted cell).
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_EQ(csv_cells(rows[i]).size(), csv_cells(rows[0]).size()) << rows[i];
}

TEST(Cli, SweepValidatesEveryRunBeforeRunningAny) {
  ScratchDir dir;
  const fs::path target = dir.path() / "sweep";
  const Result r = run_cli("sweep " + quote(kOpen4) + " --grid swarm.count=2,abc --seeds 1 --set duration=1 --quiet --out " +
                               quote(target.string()),
                           dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "--set swarm.count=abc: 'swarm.count' must be an integer, got 'abc'\n");
  EXPECT_FALSE(fs::exists(target));
}

// A summary field that is a list (a fault's offset, agents_why) is one quoted CSV cell: every row of
// sweep.csv has the header's columns.
TEST(Cli, ASweepCsvKeepsListFieldsInOneQuotedCell) {
  ScratchDir dir;
  const fs::path scenario = dir.path() / "pair.yaml";
  std::ofstream(scenario) << "name: pair\nduration: 2\nswarm:\n  count: 2\n"
                             "  start: {positions: [[0, 0, 2], [0, 4, 2]]}\n  goal: [10, 0, 2]\n"
                             "flight: {model: full}\n";
  const fs::path target = dir.path() / "sweep";
  const Result r = run_cli("sweep " + quote(scenario.string()) +
                               " --seeds 1..2 --set faults.gnss_jump.t=0.5 --set faults.gnss_jump.metres=2 --quiet --out " +
                               quote(target.string()),
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream f(target / "sweep.csv");
  const auto cells = csv_cells;
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  const auto header = cells(line);
  const auto col = std::find(header.begin(), header.end(), "faults.gnss_jump.offset_W_m");
  ASSERT_NE(col, header.end());
  int rows = 0;
  while (std::getline(f, line)) {
    const auto row = cells(line);
    ASSERT_EQ(row.size(), header.size()) << line;
    EXPECT_EQ(row[static_cast<std::size_t>(col - header.begin())], "[2.0,0.0,0.0]");
    ++rows;
  }
  EXPECT_EQ(rows, 2);
}

}  // namespace
}  // namespace uvswarm::cli
