// Output directories that appear whole or not at all: everything is written into a hidden
// sibling, which replaces the target only once the run succeeded.
#pragma once

#include <filesystem>
#include <string>

namespace uvswarm::cli {

class StagedDir {
 public:
  /// Creates the staging directory beside `target`; throws std::runtime_error on failure.
  explicit StagedDir(const std::string& target);
  /// Removes the staging directory unless commit() ran.
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  /// Where to write.
  std::string path() const { return staging_.string(); }
  /// Moves the staging directory to the target (replacing an older one); throws on failure.
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

}  // namespace uvswarm::cli
