// launch/uvdar_swarm.launch (docs/ros.md): roslaunch parses it (its parameters land under the UAV's
// namespace, with the swarm node's named as scenario keys), each node's type is a built executable
// of the package uvswarm (build/bin), and launched against a roscore of the test's own on loopback
// both nodes come up and stay up (the swarm node exits 2 on a parameter it does not know).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "test_util.hpp"

namespace {

using uvswarm::ros1::test::output_of;
using uvswarm::ros1::test::free_loopback_port;
using uvswarm::ros1::test::wait_for;

using namespace std::chrono_literals;
namespace fs = std::filesystem;

const std::string kLaunch = UVSWARM_SOURCE_DIR "/launch/uvdar_swarm.launch";

// A command's stdout (the shell's), and its exit status.
class LaunchFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = fs::temp_directory_path() / ("uvswarm_launch_test_" + std::to_string(getpid()));
    fs::create_directories(tmp_);
    // roslaunch's logs in the temporary directory; the nodes found as the package uvswarm in build/bin.
    setenv("ROS_HOME", tmp_.c_str(), 1);
    setenv("ROS_PACKAGE_PATH", UVSWARM_BIN_DIR, 1);
  }
  static void TearDownTestSuite() { fs::remove_all(tmp_); }
  static std::string roslaunch(const std::string& args, int& status) {
    return output_of(std::string(UVSWARM_ROSLAUNCH) + " " + args + " 2>&1", status);
  }
  static inline fs::path tmp_;
};

TEST_F(LaunchFiles, UvdarSwarmParametersAreUnderTheUavsNamespace) {
  int status = 0;
  const std::string out = roslaunch("--dump-params " + kLaunch + " uav_name:=uav3 own_id:=2 'goal:=[30.0, 1.5, 5.0]'", status);
  ASSERT_EQ(status, 0) << out;
  const YAML::Node p = YAML::Load(out);
  EXPECT_EQ(p["/uav3/uvdar/own_id"].as<int>(), 2);
  EXPECT_EQ(p["/uav3/uvdar/body_frame"].as<std::string>(), "uav3/fcu");
  EXPECT_EQ(p["/uav3/uvdar/cameras"].size(), 3u);
  const YAML::Node goal = p["/uav3/uvswarm/swarm/goal"];
  ASSERT_TRUE(goal.IsSequence());
  EXPECT_EQ(goal[1].as<double>(), 1.5);
  EXPECT_EQ(p["/uav3/uvswarm/swarm/goal_radius"].as<double>(), 3.0);
  EXPECT_TRUE(p["/uav3/uvswarm/perception/obstacles/lidar/body_fixed"].as<bool>());
  // Only the two nodes' parameters, all in the UAV's namespace.
  for (const auto& kv : p) EXPECT_EQ(kv.first.as<std::string>().rfind("/uav3/", 0), 0u) << kv.first.as<std::string>();
}

TEST_F(LaunchFiles, EveryNodeIsABuiltExecutable) {
  int status = 0;
  const std::string nodes = roslaunch("--nodes " + kLaunch, status);
  ASSERT_EQ(status, 0) << nodes;
  std::istringstream in(nodes);
  std::set<std::string> names;
  for (std::string name; in >> name;) {
    names.insert(name);
    // roslaunch resolves the node's type in the package uvswarm (ROS_PACKAGE_PATH) to a command line.
    const std::string args = roslaunch("--args " + name + " " + kLaunch, status);
    ASSERT_EQ(status, 0) << name << ": " << args;
    // NAME=value ... EXECUTABLE args: the first word that sets no variable.
    std::istringstream words(args);
    std::string exe;
    while (words >> exe && exe.find('=') != std::string::npos) {
    }
    EXPECT_EQ(fs::path(exe).parent_path(), fs::path(UVSWARM_BIN_DIR)) << name << ": " << args;
    EXPECT_EQ(access(exe.c_str(), X_OK), 0) << exe;
  }
  EXPECT_EQ(names, (std::set<std::string>{"/uav1/uvdar", "/uav1/uvswarm"}));
  // uvdar:=false leaves the cameras to uvdar_core's nodes.
  EXPECT_EQ(roslaunch("--nodes " + kLaunch + " uvdar:=false", status), "/uav1/uvswarm\n");
}

TEST_F(LaunchFiles, UvdarSwarmComesUpAgainstARoscoreOnLoopback) {
  const int port = free_loopback_port();
  ASSERT_GT(port, 0);
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  setenv("ROS_MASTER_URI", uri.c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 1);
  unsetenv("ROS_HOSTNAME");
  uvswarm::ros1::ChildProcess roscore({UVSWARM_ROSCORE, "-p", std::to_string(port)}, (tmp_ / "roscore.log").string());
  ros::init(std::map<std::string, std::string>{{"__master", uri}, {"__ip", "127.0.0.1"}}, "uvswarm_launch_test",
            ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
  ASSERT_TRUE(wait_for([] { return ros::master::check(); }, 30s)) << roscore.log_tail();
  uvswarm::ros1::ChildProcess launch({UVSWARM_ROSLAUNCH, kLaunch, "uav_name:=uav2", "goal:=[10.0, 0.0, 5.0]"},
                                     (tmp_ / "launch.log").string());
  const auto up = [] {
    std::vector<std::string> nodes;
    if (!ros::master::getNodes(nodes)) return false;
    int found = 0;
    for (const auto& n : nodes) found += n == "/uav2/uvdar" || n == "/uav2/uvswarm";
    return found == 2;
  };
  ASSERT_TRUE(wait_for(up, 60s)) << launch.log_tail(20);
  // They stay up (a bad parameter would have stopped the swarm node at once with exit 2).
  std::this_thread::sleep_for(1500ms);
  EXPECT_TRUE(up()) << launch.log_tail(20);
  EXPECT_TRUE(launch.running());
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  std::set<std::string> names;
  for (const auto& t : topics) names.insert(t.name);
  EXPECT_TRUE(names.count("/uav2/control_manager/velocity_reference")) << launch.log_tail(20);
  EXPECT_TRUE(names.count("/uav2/uvdar/filteredPoses"));
  EXPECT_TRUE(names.count("/uav2/uvswarm/markers"));
  // The MRS UAV system's topics (docs/ros.md lists the sources they were checked against): who
  // subscribes what, from the master.
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  ASSERT_TRUE(ros::master::execute("getSystemState", request, response, payload, true));
  std::set<std::pair<std::string, std::string>> subscribed;  // (topic, node)
  for (int k = 0; k < payload[1].size(); ++k)
    for (int n = 0; n < payload[1][k][1].size(); ++n)
      subscribed.insert({std::string(payload[1][k][0]), std::string(payload[1][k][1][n])});
  EXPECT_TRUE(subscribed.count({"/uav2/estimation_manager/odom_main", "/uav2/uvswarm"}));
  EXPECT_TRUE(subscribed.count({"/uav2/estimation_manager/odom_main", "/uav2/uvdar"}));  // Its tracks in W.
  EXPECT_TRUE(subscribed.count({"/uav2/rplidar/scan", "/uav2/uvswarm"}));
  EXPECT_TRUE(subscribed.count({"/uav2/uvdar/filteredPoses", "/uav2/uvswarm"}));
  for (const char* camera : {"left", "right", "back"})
    EXPECT_TRUE(subscribed.count({std::string("/uav2/uvdar_bluefox/") + camera + "/image_raw", "/uav2/uvdar"})) << camera;
  launch.stop();
  ros::shutdown();
}

}  // namespace
