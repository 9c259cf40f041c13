// Test helpers for running the `uvswarm` binary as a user would (shared by tests/cli/*).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../world/test_files.hpp"

namespace uvswarm::cli::test_support {

namespace fs = std::filesystem;

/// `s` quoted for the shell.
/// UVSWARM_QUICK=1 (the sanitizer build): the acceptance runs use fewer seeds or are skipped.
inline bool quick() {
  const char* q = std::getenv("UVSWARM_QUICK");
  return q != nullptr && std::string(q) == "1";
}

/// The shipped scenarios default to the complete system (uvdar neighbors, lidar obstacles, full
/// flight). A test about one level pins the others to the cheap ones with this, then sets its own
/// (a later --set of a key wins).
inline const std::string kCheapLevels =
    " --set perception.neighbors.model=ideal --set perception.obstacles.model=known --set flight.model=kinematic";

/// One row of a `uvswarm sweep` CSV: column name -> cell.
using Row = std::map<std::string, std::string>;

/// Reads sweep.csv (no quoted cells in the fields the tests use).
inline std::vector<Row> read_csv(const fs::path& path) {
  std::ifstream f(path);
  std::vector<Row> rows;
  std::string line;
  std::vector<std::string> header;
  const auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!l.empty() && l.back() == ',') cells.emplace_back();
    return cells;
  };
  if (std::getline(f, line)) header = split(line);
  while (std::getline(f, line)) {
    const auto cells = split(line);
    Row r;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) r[header[i]] = cells[i];
    rows.push_back(r);
  }
  return rows;
}

/// The cells of one CSV line (RFC 4180: a quoted cell may hold commas, "" is a quote).
inline std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
    else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) out.emplace_back();
    else out.back() += c;
  }
  return out;
}

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q.append(c == '\'' ? std::string("'\\''") : std::string(1, c));
  q.append("'");
  return q;
}

inline std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);) out.push_back(line);
  return out;
}

/// The CSV with its wall-time cells (wall_time_s, realtime_factor: they differ from run to run)
/// blanked, the header kept; the rest must be equal between runs. Fails the test if either is missing.
inline std::string without_wall_time(const fs::path& csv) {
  std::string out;
  std::vector<std::size_t> skip;
  for (const auto& line : lines_of(read_file(csv))) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (out.empty()) {
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (cells[i] == "wall_time_s" || cells[i] == "realtime_factor") skip.push_back(i);
      EXPECT_EQ(skip.size(), 2u) << csv;
      out = line + "\n";
      continue;
    }
    for (std::size_t i = 0; i < cells.size(); ++i)
      out += (std::find(skip.begin(), skip.end(), i) == skip.end() ? cells[i] : "-") + ",";
    out += "\n";
  }
  return out;
}

struct Result {
  int status = -1;   ///< Exit status (-1: did not exit normally).
  std::string out;   ///< stdout.
  std::string err;   ///< stderr.
};

/// Runs `uvswarm ARGS` (already quoted as needed), capturing stdout and stderr into `dir`.
/// (Built with append: GCC 12 warns falsely (-Wrestrict) on a chain of operator+.)
inline Result run_cli(const std::string& args, const uvswarm::test::ScratchDir& dir) {
  const fs::path out = dir.path() / "stdout.txt", err = dir.path() / "stderr.txt";
  std::string cmd = quote(UVSWARM_CLI);
  cmd.append(" ").append(args).append(" >").append(quote(out.string())).append(" 2>").append(quote(err.string()));
  const int rc = std::system(cmd.c_str());
  Result r;
  r.status = (rc != -1 && WIFEXITED(rc)) ? WEXITSTATUS(rc) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace uvswarm::cli::test_support
