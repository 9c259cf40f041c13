// uvswarm_swarm_node against a roscore of the test's own on loopback (docs/ros.md), fed by hand:
// odometry, a neighbor track (in B, or in the odometry's frame W), a laser scan of a trunk and a goal
// give a swarming velocity in the odometry's frame and markers of what the model saw; bad input (a NaN-filled scan, odometry in an
// unknown frame, stamps that go back, a goal in another frame) is dropped and counted and the node
// goes on; a bad parameter is one line and exit 2.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "../agent/scan_fixtures.hpp"
#include "child_process.hpp"
#include "ros_messages.hpp"
#include "test_util.hpp"

namespace {

using uvswarm::ros1::test::free_loopback_port;
using uvswarm::ros1::test::read_all;

using namespace uvswarm;
using namespace std::chrono_literals;

// Most waits here are for one message or counter: 15 s unless told.
bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds timeout = 15s) {
  return uvswarm::ros1::test::wait_for(done, timeout);
}

namespace fs = std::filesystem;
using Child = ros1::ChildProcess;

constexpr const char* kFrame = "uav1/world_origin";

// Level at (x, y, z), heading yaw, at rest.
ros1::Odometry odometry(double t_s, const geometry::Vec3& p_W, double yaw_rad, const char* frame = kFrame) {
  ros1::Odometry m;
  m.header.stamp = ros::Time(t_s);
  m.header.frame_id = frame;
  m.child_frame_id = "uav1/fcu";
  m.pose.pose.position.x = p_W.x(), m.pose.pose.position.y = p_W.y(), m.pose.pose.position.z = p_W.z();
  m.pose.pose.orientation.z = std::sin(yaw_rad / 2), m.pose.pose.orientation.w = std::cos(yaw_rad / 2);
  return m;
}

ros1::LaserScan laser_scan(double t_s, const lidar::LaserScan& s) {
  ros1::LaserScan m;
  m.header.stamp = ros::Time(t_s);
  m.header.frame_id = "uav1/rplidar";
  m.angle_min = static_cast<float>(s.angle_min_rad);
  m.angle_increment = static_cast<float>(s.angle_increment_rad);
  m.angle_max = static_cast<float>(s.angle_min_rad + s.angle_increment_rad * static_cast<double>(s.ranges_m.size() - 1));
  m.range_min = static_cast<float>(s.range_min_m);
  m.range_max = static_cast<float>(s.range_max_m);
  m.ranges.assign(s.ranges_m.begin(), s.ranges_m.end());
  return m;
}

ros1::PoseArray track(double t_s, int id, const geometry::Vec3& p_B, const char* frame = "uav1/fcu") {
  ros1::PoseArray m;
  m.header.stamp = ros::Time(t_s);
  m.header.frame_id = frame;
  auto& p = m.poses.emplace_back();
  p.id = static_cast<std::uint64_t>(id);
  p.pose.position.x = p_B.x(), p.pose.position.y = p_B.y(), p.pose.position.z = p_B.z();
  p.pose.orientation.w = 1.0;
  return m;
}

// One roscore per test process (ros::init once per process), the node per test in /uav1 named
// uvswarm, and this process's publishers and subscribers on the node's topics.
class SwarmNode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = fs::temp_directory_path() / ("uvswarm_swarm_node_test_" + std::to_string(getpid()));
    fs::create_directories(tmp_);
    port_ = free_loopback_port();
    uri_ = "http://127.0.0.1:" + std::to_string(port_);
    setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    unsetenv("ROS_HOSTNAME");
    setenv("ROS_HOME", tmp_.c_str(), 1);  // Logs in the temporary directory, not ~/.ros.
    roscore_ = new Child({UVSWARM_ROSCORE, "-p", std::to_string(port_)}, (tmp_ / "roscore.log").string());
    ros::init(std::map<std::string, std::string>{{"__master", uri_}, {"__ip", "127.0.0.1"}}, "uvswarm_swarm_node_test",
              ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
    master_up_ = wait_for([] { return ros::master::check(); }, 30s);
  }
  static void TearDownTestSuite() {
    if (ros::isInitialized()) ros::shutdown();
    delete roscore_;
    roscore_ = nullptr;
    fs::remove_all(tmp_);
  }

  void SetUp() override { ASSERT_TRUE(master_up_) << "roscore did not come up on " << uri_; }

  // Sets the node's parameters, starts it and connects to it.
  void start(const std::map<std::string, std::vector<double>>& lists, const std::map<std::string, double>& numbers) {
    ros::param::del("/uav1/uvswarm");
    for (const auto& [k, v] : lists) ros::param::set("/uav1/uvswarm/" + k, v);
    for (const auto& [k, v] : numbers) ros::param::set("/uav1/uvswarm/" + k, v);
    nh_ = std::make_unique<ros::NodeHandle>();
    spinner_ = std::make_unique<ros::AsyncSpinner>(1);
    spinner_->start();
    odom_pub_ = nh_->advertise<ros1::Odometry>("/uav1/odometry", 20);
    poses_pub_ = nh_->advertise<ros1::PoseArray>("/uav1/uvdar/filteredPoses", 10);
    scan_pub_ = nh_->advertise<ros1::LaserScan>("/uav1/scan", 10);
    goal_pub_ = nh_->advertise<ros1::Reference>("/uav1/goal", 5);
    velocity_sub_ = nh_->subscribe<ros1::VelocityReference>(
        "/uav1/control_manager/velocity_reference", 50, [this](const boost::shared_ptr<const ros1::VelocityReference>& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          velocities_.push_back(*m);
        });
    markers_sub_ = nh_->subscribe<ros1::MarkerArray>("/uav1/uvswarm/markers", 50, [this](const boost::shared_ptr<const ros1::MarkerArray>& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      markers_.push_back(*m);
    });
    dropped_sub_ = nh_->subscribe<ros1::UInt64>("/uav1/uvswarm/dropped_messages", 5, [this](const boost::shared_ptr<const ros1::UInt64>& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      dropped_ = static_cast<long>(m->data);
    });
    node_ = std::make_unique<Child>(std::vector<std::string>{UVSWARM_SWARM_NODE, "__ns:=/uav1", "__name:=uvswarm"},
                                    (tmp_ / "node.log").string());
    ASSERT_TRUE(wait_for([this] {
      return odom_pub_.getNumSubscribers() > 0 && poses_pub_.getNumSubscribers() > 0 && scan_pub_.getNumSubscribers() > 0 &&
             goal_pub_.getNumSubscribers() > 0 && velocity_sub_.getNumPublishers() > 0 && markers_sub_.getNumPublishers() > 0 &&
             dropped() == 0;
    })) << node_->log_tail(20);
  }

  void TearDown() override {
    if (spinner_) spinner_->stop();
    odom_pub_.shutdown(), poses_pub_.shutdown(), scan_pub_.shutdown(), goal_pub_.shutdown();
    velocity_sub_.shutdown(), markers_sub_.shutdown(), dropped_sub_.shutdown();
    nh_.reset();
    node_.reset();
  }

  long dropped() {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }
  std::size_t velocities() {
    std::lock_guard<std::mutex> lock(mutex_);
    return velocities_.size();
  }
  // Publishes odometry at t_s and waits until the node has handled it: the next velocity
  // reference when the model is due at t_s (`answered`), else a little while.
  void step(double t_s, const geometry::Vec3& p_W, double yaw_rad, bool answered) {
    const std::size_t before = velocities();
    odom_pub_.publish(odometry(t_s, p_W, yaw_rad));
    if (answered) ASSERT_TRUE(wait_for([&] { return velocities() == before + 1; })) << "t " << t_s << ": " << node_->log_tail(10);
    else std::this_thread::sleep_for(50ms);
  }

  static inline fs::path tmp_;
  static inline int port_ = -1;
  static inline std::string uri_;
  static inline Child* roscore_ = nullptr;
  static inline bool master_up_ = false;
  std::unique_ptr<Child> node_;
  std::unique_ptr<ros::NodeHandle> nh_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Publisher odom_pub_, poses_pub_, scan_pub_, goal_pub_;
  ros::Subscriber velocity_sub_, markers_sub_, dropped_sub_;
  std::mutex mutex_;
  std::vector<ros1::VelocityReference> velocities_;
  std::vector<ros1::MarkerArray> markers_;
  long dropped_ = -1;
};

const ros1::Marker* find(const ros1::MarkerArray& a, const std::string& ns, int type) {
  for (const auto& m : a.markers)
    if (std::string_view(m.ns) == ns && m.type == type) return &m;
  return nullptr;
}

// Heading yaw = pi/2 (x_B = y_W), at (1, 2, 5); the goal 20 m north. A neighbor 6 m ahead in B (at
// (1, 8, 5) in W), a trunk of radius 0.3 m 1.8 m to the left in B (at (-0.8, 2) in W: inflated by
// swarm/obstacle_margin 0.2 m, its particle 1.3 m away, inside the tuned R_o of 1.5 m).
TEST_F(SwarmNode, TracksScanAndGoalGiveTheSwarmingVelocityAndMarkers) {
  constexpr double kYaw = 1.5707963267948966;
  start({{"swarm/goal", {1.0, 22.0, 5.0}}}, {{"swarm/goal_radius", 2.0}, {"swarm/model/max_speed", 1.5}});
  poses_pub_.publish(track(0.95, 4, {6.0, 0.0, 0.0}));
  scan_pub_.publish(laser_scan(0.98, agent::fixtures::scan_of_circle(0.98, {0.0, 1.8, 0.0}, 0.3)));
  std::this_thread::sleep_for(100ms);  // Both before the odometry: the first step takes them.
  step(1.0, {1.0, 2.0, 5.0}, kYaw, true);
  for (int k = 1; k < 10; ++k) step(1.0 + 0.01 * k, {1.0, 2.0, 5.0}, kYaw, false);
  step(1.1, {1.0, 2.0, 5.0}, kYaw, true);  // The model's next step, 1/lambda later.
  ASSERT_TRUE(wait_for([this] { std::lock_guard<std::mutex> l(mutex_); return markers_.size() >= 2; }));
  std::lock_guard<std::mutex> lock(mutex_);
  ASSERT_EQ(velocities_.size(), 2u);  // One per model step, none in between.
  for (const auto& v : velocities_) {
    EXPECT_EQ(v.header.frame_id, kFrame);
    const geometry::Vec3 v_W(v.reference.velocity.x, v.reference.velocity.y, v.reference.velocity.z);
    EXPECT_LE(v_W.norm(), 1.5 + 1e-9);  // v_m.
    EXPECT_GT(v_W.y(), 0.5) << v_W.transpose();  // Toward the goal and the neighbor, both north,
    EXPECT_GT(v_W.x(), 0.0) << v_W.transpose();  // and away from the trunk to the west.
    EXPECT_TRUE(v.reference.use_heading);
    EXPECT_NEAR(v.reference.heading, kYaw, 1e-9);  // The heading held.
    EXPECT_FALSE(v.reference.use_altitude);
  }
  EXPECT_NEAR(velocities_[1].header.stamp.toSec(), 1.1, 1e-9);
  const ros1::MarkerArray& m = markers_.back();
  EXPECT_EQ(m.markers.front().action, ros1::Marker::DELETEALL);
  const ros1::Marker* nb = find(m, "neighbors", ros1::Marker::SPHERE_LIST);
  ASSERT_NE(nb, nullptr);
  ASSERT_EQ(nb->points.size(), 1u);
  EXPECT_NEAR(nb->points[0].x, 1.0, 0.05);  // 6 m ahead = north, in W.
  EXPECT_NEAR(nb->points[0].y, 8.0, 0.05);
  EXPECT_EQ(nb->header.frame_id, kFrame);
  const ros1::Marker* id = find(m, "neighbor_ids", ros1::Marker::TEXT_VIEW_FACING);
  ASSERT_NE(id, nullptr);
  EXPECT_EQ(id->text, "4");
  const ros1::Marker* trunk = find(m, "obstacles", ros1::Marker::CYLINDER);
  ASSERT_NE(trunk, nullptr);
  EXPECT_NEAR(trunk->pose.position.x, -0.8, 0.1);  // The extraction's circle, in W.
  EXPECT_NEAR(trunk->pose.position.y, 2.0, 0.1);
  EXPECT_NEAR(trunk->scale.x, 0.6, 0.1);
  const ros1::Marker* particles = find(m, "particles", ros1::Marker::SPHERE_LIST);
  ASSERT_NE(particles, nullptr);
  EXPECT_EQ(particles->points.size(), 1u);
  int arrows = 0;
  for (const auto& k : m.markers) arrows += k.ns == "forces" && k.type == ros1::Marker::ARROW;

  EXPECT_EQ(arrows, 3);
  EXPECT_EQ(dropped_, 0);
}

// A track in the odometry's frame (uvdar_core's tracks, uvswarm_uvdar_node's with odometry) is a
// position in W: heading north and moving east 1 m between two model steps, the observer sees a
// neighbor at (1, 8, 5) in W, stamped mid-way; the model's neighbor marker is there, not where the
// same numbers taken as B would put it ((-7, 3): 10 m off).
TEST_F(SwarmNode, TracksInTheOdometrysFrameArePositionsInW) {
  constexpr double kYaw = 1.5707963267948966;
  start({{"swarm/goal", {1.0, 22.0, 5.0}}}, {{"swarm/goal_radius", 2.0}});
  const auto at = [](int k) { return geometry::Vec3(1.0 + 0.1 * k, 2.0, 5.0); };
  step(1.0, at(0), kYaw, true);
  for (int k = 1; k <= 5; ++k) step(1.0 + 0.01 * k, at(k), kYaw, false);
  poses_pub_.publish(track(1.05, 4, {1.0, 8.0, 5.0}, kFrame));
  std::this_thread::sleep_for(100ms);
  for (int k = 6; k < 10; ++k) step(1.0 + 0.01 * k, at(k), kYaw, false);
  step(1.1, at(10), kYaw, true);
  ASSERT_TRUE(wait_for([this] { std::lock_guard<std::mutex> l(mutex_); return markers_.size() >= 2; }));
  std::lock_guard<std::mutex> lock(mutex_);
  const ros1::Marker* nb = find(markers_.back(), "neighbors", ros1::Marker::SPHERE_LIST);
  ASSERT_NE(nb, nullptr);
  ASSERT_EQ(nb->points.size(), 1u);
  EXPECT_NEAR(nb->points[0].x, 1.0, 0.05);
  EXPECT_NEAR(nb->points[0].y, 8.0, 0.05);
  EXPECT_NEAR(nb->points[0].z, 5.0, 0.05);
  EXPECT_EQ(dropped_, 0);
}

// A goal on the goal topic replaces the parameter's: the velocity turns toward it.
TEST_F(SwarmNode, AGoalOnTheTopicReplacesTheGoals) {
  start({{"swarm/goal", {20.0, 0.0, 5.0}}}, {{"swarm/goal_radius", 2.0}});
  step(1.0, {0.0, 0.0, 5.0}, 0.0, true);
  ros1::Reference goal;
  goal.header.stamp = ros::Time(1.05);
  goal.header.frame_id = kFrame;
  goal.reference.position.x = 0.0, goal.reference.position.y = -20.0, goal.reference.position.z = 5.0;
  goal_pub_.publish(goal);
  std::this_thread::sleep_for(100ms);
  step(1.1, {0.0, 0.0, 5.0}, 0.0, true);
  std::lock_guard<std::mutex> lock(mutex_);
  ASSERT_EQ(velocities_.size(), 2u);
  EXPECT_GT(velocities_[0].reference.velocity.x, 1.0);   // East, to the parameter's goal,
  EXPECT_LT(velocities_[1].reference.velocity.y, -1.0);  // then south, to the topic's.
  EXPECT_NEAR(velocities_[1].reference.velocity.x, 0.0, 1e-6);
}

TEST_F(SwarmNode, BadInputIsDroppedCountedAndTheNodeGoesOn) {
  start({{"swarm/goal", {20.0, 0.0, 5.0}}}, {});
  step(1.0, {0.0, 0.0, 5.0}, 0.0, true);  // Adopts the odometry's frame.
  lidar::LaserScan nan_scan = agent::fixtures::scan_of_circle(1.01, {3.0, 0.0, 0.0}, 0.3);
  for (float& r : nan_scan.ranges_m) r = std::numeric_limits<float>::quiet_NaN();
  scan_pub_.publish(laser_scan(1.01, nan_scan));  // A NaN-filled scan.
  ASSERT_TRUE(wait_for([this] { return dropped() == 1; })) << dropped();
  odom_pub_.publish(odometry(1.02, {0.0, 0.0, 5.0}, 0.0, "map"));  // Odometry in an unknown frame.
  ASSERT_TRUE(wait_for([this] { return dropped() == 2; })) << dropped();
  odom_pub_.publish(odometry(0.5, {0.0, 0.0, 5.0}, 0.0));  // Odometry whose stamp goes back.
  ASSERT_TRUE(wait_for([this] { return dropped() == 3; })) << dropped();
  ros1::Odometry nan_odom = odometry(1.03, {0.0, 0.0, 5.0}, 0.0);
  nan_odom.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  odom_pub_.publish(nan_odom);  // Odometry that is not a number.
  ASSERT_TRUE(wait_for([this] { return dropped() == 4; })) << dropped();
  poses_pub_.publish(track(1.04, 2, {4.0, 0.0, 0.0}));
  poses_pub_.publish(track(1.035, 2, {4.0, 0.0, 0.0}));  // Tracks whose stamp goes back.
  ASSERT_TRUE(wait_for([this] { return dropped() == 5; })) << dropped();
  ros1::PoseArray big_id = track(1.045, 0, {4.0, 0.0, 0.0});
  big_id.poses[0].id = 1ULL << 40;
  poses_pub_.publish(big_id);  // An ID no blink code has (and no int holds).
  ASSERT_TRUE(wait_for([this] { return dropped() == 6; })) << dropped();
  scan_pub_.publish(laser_scan(1.04, agent::fixtures::scan_of_circle(1.04, {3.0, 0.0, 0.0}, 0.3)));
  scan_pub_.publish(laser_scan(1.03, agent::fixtures::scan_of_circle(1.03, {3.0, 0.0, 0.0}, 0.3)));  // A scan whose stamp goes back.
  ASSERT_TRUE(wait_for([this] { return dropped() == 7; })) << dropped();
  ros1::Reference goal;
  goal.header.stamp = ros::Time(1.05);
  goal.header.frame_id = "map";
  goal_pub_.publish(goal);  // A goal in another frame.
  ASSERT_TRUE(wait_for([this] { return dropped() == 8; })) << dropped();
  // Still answering, from the good input only: the neighbor 4 m east, the trunk 3 m east.
  step(1.1, {0.0, 0.0, 5.0}, 0.0, true);
  EXPECT_TRUE(node_->running());
  std::lock_guard<std::mutex> lock(mutex_);
  ASSERT_EQ(velocities_.size(), 2u);
  for (const auto& v : velocities_) EXPECT_TRUE(std::isfinite(v.reference.velocity.x + v.reference.velocity.y + v.reference.velocity.z));
  const ros1::Marker* nb = find(markers_.back(), "neighbors", ros1::Marker::SPHERE_LIST);
  ASSERT_NE(nb, nullptr);
  EXPECT_EQ(nb->points.size(), 1u);
  const std::string log = read_all(tmp_ / "node.log");
  EXPECT_NE(log.find("every range is NaN"), std::string::npos) << log;  // The first drop's line (throttled to 1 a second).
  EXPECT_EQ(dropped_, 8);
}

TEST_F(SwarmNode, ABadParameterIsOneLineAndExit2) {
  ros::param::del("/uav1/uvswarm");
  ros::param::set("/uav1/uvswarm/swarm/model/max_speed", -1.0);
  Child node({UVSWARM_SWARM_NODE, "__ns:=/uav1", "__name:=uvswarm"}, (tmp_ / "bad.log").string());
  EXPECT_EQ(node.wait(30s), 2);
  const std::string log = read_all(tmp_ / "bad.log");
  EXPECT_NE(log.find("uvswarm_swarm_node: "), std::string::npos) << log;
  EXPECT_NE(log.find("uvswarm_swarm_node: ~swarm/model/max_speed (-1): 'swarm.model.max_speed' must be > 0, got -1"), std::string::npos)
      << log;
  ros::param::del("/uav1/uvswarm");
  ros::param::set("/uav1/uvswarm/perception/obstacles/model", std::string("known"));
  Child level({UVSWARM_SWARM_NODE, "__ns:=/uav1", "__name:=uvswarm"}, (tmp_ / "level.log").string());
  EXPECT_EQ(level.wait(30s), 2);
  EXPECT_NE(read_all(tmp_ / "level.log").find("~perception/obstacles/model: the swarm node runs perception.obstacles.model=lidar"),
            std::string::npos)
      << read_all(tmp_ / "level.log");
}

}  // namespace
