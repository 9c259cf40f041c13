// The main() the uvswarm nodes share: ros::init, a clear wait while no ROS master answers, the
// node's body, and the exit codes (2: a bad parameter or input file, one line; 1: anything else).
#pragma once

#include <ros/ros.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <thread>

#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::ros1 {

/// Returns once the master of ROS_MASTER_URI answers. roscpp would retry too, but from inside the
/// first call that needs the master, with no word of which master; this says so on stderr once,
/// then every 10 s while it waits. Before ros::start, so SIGINT still ends the process.
inline void wait_for_master(const char* name) {
  using Clock = std::chrono::steady_clock;
  if (ros::master::check()) return;
  const auto start = Clock::now();
  std::fprintf(stderr, "%s: no ROS master answers at %s (ROS_MASTER_URI); waiting for it\n", name, ros::master::getURI().c_str());
  auto next = start + std::chrono::seconds(10);
  while (!ros::master::check()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (Clock::now() >= next) {
      std::fprintf(stderr, "%s: still no ROS master at %s after %.0f s\n", name, ros::master::getURI().c_str(),
                   std::chrono::duration<double>(Clock::now() - start).count());
      next += std::chrono::seconds(10);
    }
  }
  std::fprintf(stderr, "%s: the ROS master at %s answers\n", name, ros::master::getURI().c_str());
}

/// ros::init, wait_for_master, then body(nh, pnh) (which builds the node and spins).
template <class Body>
int node_main(int argc, char** argv, const char* name, Body&& body) {
  ros::init(argc, argv, name);
  wait_for_master(name);
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    body(nh, pnh);
  } catch (const world::InputError& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
  return 0;
}

}  // namespace uvswarm::ros1
