// Test helpers for running the `uvswarm` binary as a user would (shared by tests/cli/*).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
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
