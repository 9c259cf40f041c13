// `--shard I/N` and `uvswarm merge` run as a user runs them: the shards of a sweep or a campaign,
// merged, give what the unsharded run writes (wall time aside); bad shards and bad merges exit 2
// with one line and write nothing. The runs fly the cheap levels for a few simulated seconds.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_support.hpp"

namespace uvswarm::cli {
namespace {

namespace fs = std::filesystem;
using namespace test_support;
using test::ScratchDir;

const std::string kSourceDir = UVSWARM_SOURCE_DIR;
const std::string kOpen4 = kSourceDir + "/scenarios/open_4.yaml";
const std::string kPillars = kSourceDir + "/scenarios/families/pillars.yaml";
// 8 runs; the lidar half adds the lidar.* columns, so the merged header is a union of the shards'.
const std::string kSweep = "sweep " + quote(kOpen4) + kCheapLevels +
                           " --grid perception.obstacles.model=known,lidar --grid swarm.count=2,3 --seeds 1..2"
                           " --set duration=4 --quiet";
const std::string kCampaign = "campaign " + quote(kPillars) + " --draws 5" + kCheapLevels + " --set duration=8 --quiet";

// The directory's files, relative, sorted.
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

// No directory named `name`, nor its staging sibling, in `dir`.
void expect_nothing_written(const fs::path& dir, const std::string& name) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    EXPECT_NE(f, name);
    EXPECT_EQ(f.find("." + name + "."), std::string::npos) << f;
  }
}

TEST(Shard, FourShardsOfASweepMergeToTheUnshardedSweep) {
  ScratchDir dir;
  Result r = run_cli(kSweep + " --out " + quote((dir.path() / "whole").string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::string merge_args;
  for (const int i : {2, 0, 3, 1}) {  // Any order.
    const fs::path part = dir.path() / ("part" + std::to_string(i));
    r = run_cli(kSweep + " --shard " + std::to_string(i) + "/4 --out " + quote(part.string()), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(read_csv(part / "sweep.csv").size(), 2u) << "8 runs in 4 shards";
    EXPECT_TRUE(fs::exists(part / "shard.json"));
    merge_args.append(" ").append(quote(part.string()));
  }
  // Shard 0 has runs 0 and 4: known, 2 UAVs, seed 1, then lidar, 2 UAVs, seed 1.
  const auto part0 = read_csv(dir.path() / "part0" / "sweep.csv");
  EXPECT_EQ(part0[0].at("perception.obstacles.model") + part0[0].at("swarm.count") + part0[0].at("seed"), "known21");
  EXPECT_EQ(part0[1].at("perception.obstacles.model") + part0[1].at("swarm.count") + part0[1].at("seed"), "lidar21");

  std::string merge = "merge";  // (append: GCC 12 warns falsely (-Wrestrict) on "..." + std::string here.)
  merge.append(merge_args).append(" --out ").append(quote((dir.path() / "merged").string()));
  r = run_cli(merge, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("4 shards, 8 runs -> "), std::string::npos) << r.out;
  EXPECT_EQ(files_under(dir.path() / "merged"), std::vector<std::string>{"sweep.csv"});
  const std::string whole = without_wall_time(dir.path() / "whole" / "sweep.csv");
  EXPECT_EQ(lines_of(whole).size(), 9u);
  EXPECT_NE(lines_of(whole)[0].find(",lidar.scans,"), std::string::npos) << lines_of(whole)[0];
  EXPECT_EQ(without_wall_time(dir.path() / "merged" / "sweep.csv"), whole);
  EXPECT_NE(read_file(dir.path() / "merged" / "sweep.csv"), read_file(dir.path() / "whole" / "sweep.csv"))
      << "the wall time should differ; the comparison above would not see a column that never changes";
}

TEST(Shard, ThreeShardsOfACampaignMergeToTheUnshardedCampaign) {
  ScratchDir dir;
  const fs::path whole = dir.path() / "whole", merged = dir.path() / "merged";
  Result r = run_cli(kCampaign + " --out " + quote(whole.string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::string merge_args;
  for (int i = 0; i < 3; ++i) {
    const fs::path part = dir.path() / ("part" + std::to_string(i));
    r = run_cli(kCampaign + " --shard " + std::to_string(i) + "/3 --out " + quote(part.string()), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    merge_args.append(" ").append(quote(part.string()));
  }
  // A shard keeps its own draws' files and its own closest runs (here all of its 1 or 2 draws).
  EXPECT_EQ(files_under(dir.path() / "part1" / "draws"), (std::vector<std::string>{"001.yaml", "004.yaml"}));
  EXPECT_TRUE(fs::is_directory(dir.path() / "part1" / "runs" / "004"));

  std::string merge = "merge";
  merge.append(merge_args).append(" --out ").append(quote(merged.string()));
  r = run_cli(merge, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(without_wall_time(merged / "campaign.csv"), without_wall_time(whole / "campaign.csv"));
  EXPECT_EQ(read_csv(merged / "campaign.csv").size(), 5u);
  const auto files = files_under(whole);
  EXPECT_EQ(files_under(merged), files);
  int runs = 0;
  for (const auto& f : files) {
    if (f == "campaign.csv") continue;  // Compared above.
    if (f.rfind("runs/", 0) == 0 && f.ends_with("/summary.json")) {
      ++runs;
      auto a = nlohmann::json::parse(read_file(whole / f)), b = nlohmann::json::parse(read_file(merged / f));
      for (auto* j : {&a, &b}) j->erase("wall_time_s"), j->erase("realtime_factor");
      EXPECT_EQ(a, b) << f;
    } else {
      EXPECT_TRUE(read_file(whole / f) == read_file(merged / f)) << f << " differs";
    }
  }
  EXPECT_EQ(runs, 3) << "the 3 closest draws' run directories";
}

TEST(Shard, ABadShardExitsTwoWithOneLineAndWritesNothing) {
  ScratchDir dir;
  const auto check = [&](const std::string& shard, const std::string& err) {
    const Result r = run_cli(kSweep + " --shard " + shard + " --out " + quote((dir.path() / "never").string()), dir);
    EXPECT_EQ(r.status, 2) << shard;
    EXPECT_EQ(r.err, err + "\n") << shard;
    expect_nothing_written(dir.path(), "never");
  };
  const std::string expected = ": expected I/N with 0 <= I < N, e.g. --shard 0/4 .. --shard 3/4";
  for (const char* s : {"4/4", "0/0", "1", "a/4", "1/-4", "1/", "/4", "1/4/2"}) check(s, std::string("--shard ") + s + expected);
  check("0/9", "--shard 0/9: more shards than the 8 runs of this sweep: use at most --shard I/8");
  const Result r = run_cli(kCampaign + " --shard 5/5 --out " + quote((dir.path() / "never").string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "--shard 5/5" + expected + "\n");
}

TEST(Shard, MergeRefusesPartsThatAreNotOneCompleteSplit) {
  ScratchDir dir;
  const auto shard = [&](const std::string& name, const std::string& args) {
    const Result r = run_cli(args + " --out " + quote((dir.path() / name).string()), dir);
    EXPECT_EQ(r.status, 0) << name << ": " << r.err;
    return quote((dir.path() / name).string());
  };
  const std::string a0 = shard("a0", kSweep + " --shard 0/3"), a1 = shard("a1", kSweep + " --shard 1/3"),
                    a2 = shard("a2", kSweep + " --shard 2/3");
  const std::string other_seeds = shard("b2", "sweep " + quote(kOpen4) + kCheapLevels +
                                                  " --grid perception.obstacles.model=known,lidar --grid swarm.count=2,3"
                                                  " --seeds 3..4 --set duration=4 --quiet --shard 2/3");
  const std::string halves = shard("h1", kSweep + " --shard 1/2");
  const std::string campaign = shard("c1", kCampaign + " --shard 1/3"), other_draws = shard("d0", kCampaign + " --seed 2 --shard 0/3"),
                    campaign2 = shard("c2", kCampaign + " --shard 2/3");
  const std::string whole = shard("whole", kSweep);
  const std::string d = dir.path().string();

  const auto check = [&](const std::string& args, const std::string& err) {
    const Result r = run_cli("merge " + args + " --out " + quote((dir.path() / "never").string()), dir);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(r.err, err + "\n") << args;
    expect_nothing_written(dir.path(), "never");
  };
  check(a0 + " " + a2, "merge: missing shard 1/3 of the sweep (all 3 are needed)");
  check(a0, "merge: missing shards 1/3, 2/3 of the sweep (all 3 are needed)");
  check(a0 + " " + a1 + " " + a1 + " " + a2, "merge: " + d + "/a1 and " + d + "/a1 are both shard 1/3");
  check(a0 + " " + a1 + " " + other_seeds,
        "merge: " + d + "/a0 and " + d + "/b2 are shards of different sweeps (their 'seeds' differs)");
  check(a0 + " " + halves + " " + a2, "merge: " + d + "/a0 is shard 0/3, " + d + "/h1 shard 1/2: not parts of one split");
  check(a0 + " " + campaign + " " + a2, "merge: " + d + "/a0 is a shard of a sweep, " + d + "/c1 of a campaign");
  check(other_draws + " " + campaign + " " + campaign2,
        "merge: " + d + "/d0 and " + d + "/c1 are shards of different campaigns (their 'seed' differs)");
  check(a0 + " " + whole, "merge: " + d +
                              "/whole: not a shard (no shard.json): give the --out directories of sweep or campaign "
                              "runs with --shard I/N");
  check(a0 + " " + quote(d + "/nowhere"), "merge: " + d + "/nowhere: no such directory");

  // A record that lost a row (a shard stopped half-way, or edited).
  auto rec = nlohmann::ordered_json::parse(read_file(dir.path() / "a1" / "shard.json"));
  rec["rows"].erase(rec["rows"].begin());
  std::ofstream(dir.path() / "a1" / "shard.json") << rec.dump(1);
  check(a0 + " " + a1 + " " + a2,
        d + "/a1/shard.json:1:1: 2 rows, shard 1/3 of 8 runs has 3 (an unfinished or edited shard)");
  std::ofstream(dir.path() / "a1" / "shard.json") << "{\"format\": 1, \"rows\": 3";
  check(a0 + " " + a1 + " " + a2,
        d + "/a1/shard.json:1:1: not a shard record of this uvswarm (unreadable, or written by another version)");

  // The output may not replace a shard (nor a directory holding one).
  const std::string one = shard("one", kSweep + " --shard 0/1");
  const Result r = run_cli("merge " + one + " --out " + one, dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "merge: --out " + d + "/one would replace the shard " + d + "/one: choose another --out\n");
  EXPECT_TRUE(fs::exists(dir.path() / "one" / "shard.json"));
  const Result up = run_cli("merge " + one + " --out " + quote(d), dir);
  EXPECT_EQ(up.status, 2);
  EXPECT_EQ(up.err, "merge: --out " + d + " would replace the shard " + d + "/one: choose another --out\n");
  EXPECT_TRUE(fs::exists(dir.path() / "one" / "shard.json"));
}

}  // namespace
}  // namespace uvswarm::cli
