// `uvswarm uvdar-detect` run as a user runs it: one JSON line per image with the 48 LEDs of a real
// UVDAR frame; an unreadable image exits 2 with one located line and prints nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace uvswarm::cli {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

const std::string kImage =
    UVSWARM_SOURCE_DIR "/../shared/data/uvdar-real/bluefox_fisheye_uv_markers_test/image_01.jpg";

using test_support::lines_of;
using test_support::quote;
using test_support::read_file;
using test_support::Result;
using test_support::run_cli;

TEST(CliUvdarDetect, PrintsOneJsonLineWithThe48LedsOfARealImage) {
  if (!fs::exists(kImage)) GTEST_SKIP() << "real UVDAR image not found: " << kImage << " (../shared absent)";
  ScratchDir dir;
  const Result r = run_cli("uvdar-detect " + quote(kImage) + " " + quote(kImage) + " --threshold 40", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 2u);
  for (const auto& line : lines) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("file").get<std::string>(), kImage);
    const auto& pts = j.at("points");
    ASSERT_EQ(pts.size(), 48u);
    for (const auto& p : pts) {
      ASSERT_EQ(p.size(), 2u);
      EXPECT_GE(p[0].get<double>(), 0.0);
      EXPECT_LT(p[0].get<double>(), 752.0);  // x = column
      EXPECT_GE(p[1].get<double>(), 0.0);
      EXPECT_LT(p[1].get<double>(), 480.0);  // y = row
    }
  }
  EXPECT_EQ(lines[0], lines[1]);
}

TEST(CliUvdarDetect, MissingImageExitsTwoWithOneLocatedLine) {
  ScratchDir dir;
  const std::string missing = (dir.path() / "no_such_image.png").string();
  const Result r = run_cli("uvdar-detect " + quote(missing), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, missing + ":1:1: cannot read the image\n");

  // A file that exists but is not an image.
  const fs::path junk = dir.write("junk.jpg", "not an image");  // returns the path
  const Result j = run_cli("uvdar-detect " + quote(junk.string()), dir);
  EXPECT_EQ(j.status, 2);
  EXPECT_EQ(j.out, "");
  EXPECT_EQ(j.err, junk.string() + ":1:1: cannot read the image\n");
}

}  // namespace
}  // namespace uvswarm::cli
