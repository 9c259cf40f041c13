// Test helper: a scenario text written to a YAML file of its own under the test temp dir.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace uvswarm::sim {

/// Writes `text` to TempDir/NAME-PID.yaml and returns the path: one file per process, because ctest
/// runs the cases of a test binary in parallel processes.
inline std::string write_scenario(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name + "-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

}  // namespace uvswarm::sim
