// The nodes' shared main (src/ros/node_main.hpp) started with no ROS master reachable: each says so
// in one line naming the master and waits (no crash, no exit); once a roscore comes up on that port
// each says the master answers and goes on. The swarm node (defaults only) then publishes its
// latched counter; the onboard node, given no parameters, exits 2 with one line.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "child_process.hpp"
#include "ros_messages.hpp"
#include "test_util.hpp"

namespace {

using uvswarm::ros1::test::free_loopback_port;
using uvswarm::ros1::test::listening;
using uvswarm::ros1::test::read_all;
using uvswarm::ros1::test::wait_for;
using Child = uvswarm::ros1::ChildProcess;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

bool has(const fs::path& log, const std::string& text) { return read_all(log).find(text) != std::string::npos; }

TEST(NodeMain, WithNoMasterEachNodeSaysSoWaitsAndGoesOnOnceOneAnswers) {
  const fs::path tmp = fs::temp_directory_path() / ("uvswarm_node_main_test_" + std::to_string(getpid()));
  fs::create_directories(tmp);
  const int port = free_loopback_port();
  ASSERT_GT(port, 0);
  ASSERT_FALSE(listening(port));
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  setenv("ROS_MASTER_URI", uri.c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 1);
  unsetenv("ROS_HOSTNAME");
  setenv("ROS_HOME", tmp.c_str(), 1);
  struct Node {
    const char* name;
    const char* exe;
    std::unique_ptr<Child> child;
    fs::path log;
  };
  Node nodes[] = {{"uvswarm_swarm_node", UVSWARM_SWARM_NODE, nullptr, {}},
                  {"uvswarm_onboard_node", UVSWARM_ONBOARD_NODE, nullptr, {}},
                  {"uvswarm_uvdar_node", UVSWARM_UVDAR_NODE, nullptr, {}}};
  for (Node& n : nodes) {
    n.log = tmp / (std::string(n.name) + ".log");
    n.child = std::make_unique<Child>(std::vector<std::string>{n.exe, "__name:=" + std::string(n.name)}, n.log.string());
  }
  const std::string waiting = "no ROS master answers at " + uri + " (ROS_MASTER_URI); waiting for it";
  for (Node& n : nodes) {
    EXPECT_TRUE(wait_for([&] { return has(n.log, std::string(n.name) + ": " + waiting); }, 20s)) << n.name << ": " << read_all(n.log);
  }
  std::this_thread::sleep_for(1s);
  for (Node& n : nodes) EXPECT_TRUE(n.child->running()) << n.name << ": " << read_all(n.log);

  Child roscore({UVSWARM_ROSCORE, "-p", std::to_string(port)}, (tmp / "roscore.log").string());
  ASSERT_TRUE(wait_for([&] { return listening(port); }, 30s)) << read_all(tmp / "roscore.log");
  for (Node& n : nodes)
    EXPECT_TRUE(wait_for([&] { return has(n.log, std::string(n.name) + ": the ROS master at " + uri + " answers"); }, 20s))
        << n.name << ": " << read_all(n.log);

  // The swarm node runs on its defaults: its latched counter arrives from the master it waited for.
  ros::init(std::map<std::string, std::string>{{"__master", uri}, {"__ip", "127.0.0.1"}}, "uvswarm_node_main_test",
            ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
  {
    ros::NodeHandle nh;
    std::mutex mutex;
    long dropped = -1;
    ros::Subscriber sub = nh.subscribe<uvswarm::ros1::UInt64>(
        "/uvswarm_swarm_node/dropped_messages", 1, [&](const boost::shared_ptr<const uvswarm::ros1::UInt64>& m) {
          std::lock_guard<std::mutex> lock(mutex);
          dropped = static_cast<long>(m->data);
        });
    ros::AsyncSpinner spinner(1);
    spinner.start();
    EXPECT_TRUE(wait_for([&] { std::lock_guard<std::mutex> l(mutex); return dropped == 0; }, 20s)) << read_all(nodes[0].log);
    EXPECT_TRUE(nodes[0].child->running());
  }
  ros::shutdown();
  // The onboard node reads its parameters once the master answers: none set, one line, exit 2.
  EXPECT_EQ(nodes[1].child->wait(20s), 2);
  EXPECT_TRUE(has(nodes[1].log, "uvswarm_onboard_node: ~scenario: a scenario file is required")) << read_all(nodes[1].log);
  // No node crashed: the swarm node still runs; the UVDAR node (no calibration given) runs or said
  // why in one line (exit 2). wait(0) gives -1 for a node still up, and stops it.
  EXPECT_EQ(nodes[0].child->wait(0ms), -1);
  const int uvdar = nodes[2].child->wait(0ms);
  EXPECT_TRUE(uvdar == -1 || uvdar == 2) << uvdar << ": " << read_all(nodes[2].log);
  fs::remove_all(tmp);
}

}  // namespace
