// Test helper: a scratch directory per test, removed afterwards, for YAML files written by tests.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <string>

#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::test {

/// A fresh directory under the system temp dir, named after the running test and the process
/// (ctest runs tests in parallel processes); removed with everything in it on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "uvswarm_test_";
    name.append(info ? info->test_suite_name() : "x").append("_").append(info ? info->name() : "x");
    name.append("_").append(std::to_string(getpid()));
    for (char& c : name)  // Parameterized tests are named "Prefix/Suite.Test/Param".
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Writes `text` to `name` inside the directory; returns the file's path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = path_ / name;
    std::ofstream f(p);
    f << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

/// The message of the InputError `f` throws ("" and a test failure if it throws nothing).
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const world::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError was thrown";
  return "";
}

}  // namespace uvswarm::test
