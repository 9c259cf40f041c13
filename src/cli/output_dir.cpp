#include "output_dir.hpp"

#include <unistd.h>

#include <stdexcept>

namespace uvswarm::cli {

namespace fs = std::filesystem;

namespace {
// A hidden sibling of `target`: ".<name>.<tag>-<pid>". (Built with append: GCC 12 warns
// falsely (-Wrestrict) on a chain of operator+ here.)
fs::path sibling(const fs::path& target, const char* tag) {
  std::string name = ".";
  name.append(target.filename().string()).append(".").append(tag).append("-").append(std::to_string(getpid()));
  return target.parent_path() / name;
}
}  // namespace

StagedDir::StagedDir(const std::string& target) : target_(fs::absolute(target).lexically_normal()) {
  if (target_.filename().empty()) target_ = target_.parent_path();
  std::error_code ec;
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
    throw std::runtime_error(target_.string() + ": exists and is not a directory; choose another --out");
  fs::create_directories(target_.parent_path(), ec);
  if (ec) throw std::runtime_error(target_.parent_path().string() + ": cannot create the directory: " + ec.message());
  staging_ = sibling(target_, "partial");
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw std::runtime_error(staging_.string() + ": cannot create the directory: " + ec.message());
}

StagedDir::~StagedDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedDir::commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(target_, ec)) {
    old = sibling(target_, "old");
    fs::remove_all(old, ec);
    fs::rename(target_, old, ec);
    if (ec) throw std::runtime_error(target_.string() + ": cannot replace the old results: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) throw std::runtime_error(target_.string() + ": cannot move the results in place: " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace uvswarm::cli
