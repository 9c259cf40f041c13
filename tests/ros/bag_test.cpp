// `uvswarm run --rosbag FILE.bag` (docs/ros.md): a 3 s open_4 at the full flight level recorded as a
// bag. `rosbag info --yaml` (Debian's rosbag, Python) lists /tf and each UAV's true and estimated
// odometry with their types and counts; read back with rosbag's C++ API, the true odometry is
// trajectories.csv's truth and the estimate is the onboard estimator's (near the truth, not equal).
// Each UAV's model neighbors and markers are there too; in a forest (kinematic flight, ideal
// neighbors, the laser) they hold the neighbors where they truly are and the trunks the laser saw.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sys/wait.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "ros_messages.hpp"
#include "test_util.hpp"

namespace {

using uvswarm::ros1::test::output_of;

namespace fs = std::filesystem;
using Odometry = nav_msgs::Odometry_<uvswarm::ros1::Allocator<void>>;
using TFMessage = tf2_msgs::TFMessage_<uvswarm::ros1::Allocator<void>>;
using uvswarm::ros1::Marker;
using uvswarm::ros1::MarkerArray;
using uvswarm::ros1::PoseArray;

// A run's trajectories.csv (t_s,agent,x_m,y_m,z_m,...): (tenths of s, agent) -> p_W.
using Truth = std::map<std::pair<long, int>, std::array<double, 3>>;
void read_truth(const fs::path& csv_path, Truth& truth) {
  std::ifstream csv(csv_path);
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    double t, x, y, z;
    int agent;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%d,%lf,%lf,%lf", &t, &agent, &x, &y, &z), 5);
    truth[{std::lround(t * 10), agent}] = {x, y, z};
  }
}

class RosbagRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = fs::temp_directory_path() / ("uvswarm_bag_test_" + std::to_string(getpid()));
    fs::create_directories(tmp_);
    const std::string cmd = std::string(UVSWARM_CLI) + " run " UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml --seed 1 --quiet" +
                            " --set duration=3 --set perception.neighbors.model=ideal --set perception.obstacles.model=known" +
                            " --set flight.model=full --out " + (tmp_ / "run").string() + " --rosbag " + (tmp_ / "run.bag").string() +
                            " 2>&1";
    status_ = 0;
    log_ = output_of(cmd, status_);
  }
  static void TearDownTestSuite() { fs::remove_all(tmp_); }
  void SetUp() override { ASSERT_EQ(status_, 0) << log_; }

  static fs::path tmp_;
  static int status_;
  static std::string log_;
};
fs::path RosbagRun::tmp_;
int RosbagRun::status_ = 0;
std::string RosbagRun::log_;

TEST_F(RosbagRun, RosbagInfoListsTfAndEveryUavsOdometry) {
  int status = 0;
  // ROS_HOME: rosbag's Python may want a log directory; keep it out of ~/.ros.
  const std::string info = output_of("ROS_HOME=" + tmp_.string() + " " UVSWARM_ROSBAG " info --yaml " + (tmp_ / "run.bag").string(), status);
  ASSERT_EQ(status, 0) << info;
  const YAML::Node y = YAML::Load(info);
  std::map<std::string, std::pair<std::string, long>> topics;
  for (const auto& t : y["topics"]) topics[t["topic"].as<std::string>()] = {t["type"].as<std::string>(), t["messages"].as<long>()};
  // 3 s at output.trajectory_rate 10 Hz: samples at 0.0 ... 3.0 s. The estimate is sampled after the
  // agents decided, so the last instant (the run ends before deciding on it) has none.
  EXPECT_EQ(topics.size(), 17u);
  // config/rviz/uvswarm.rviz shows this bag: each of its displays' topics is one of the bag's.
  const YAML::Node rviz = YAML::LoadFile(UVSWARM_SOURCE_DIR "/config/rviz/uvswarm.rviz");
  EXPECT_EQ(rviz["Visualization Manager"]["Global Options"]["Fixed Frame"].as<std::string>(), "world");
  int shown = 0;
  for (const auto& d : rviz["Visualization Manager"]["Displays"])
    for (const char* key : {"Topic", "Marker Topic"})
      if (d[key]) {
        EXPECT_EQ(topics.count(d[key].as<std::string>()), 1u) << d[key].as<std::string>();
        ++shown;
      }
  EXPECT_EQ(shown, 8);  // Per UAV: markers and estimated odometry.
  EXPECT_EQ(topics["/tf"], std::make_pair(std::string("tf2_msgs/TFMessage"), 31L));
  for (int i = 0; i < 4; ++i) {
    const std::string ns = "/uav" + std::to_string(i);
    EXPECT_EQ(topics[ns + "/odometry/true"], std::make_pair(std::string("nav_msgs/Odometry"), 31L)) << ns;
    EXPECT_EQ(topics[ns + "/odometry/estimated"], std::make_pair(std::string("nav_msgs/Odometry"), 30L)) << ns;
    // Sampled with the estimate: what the model used at its last step.
    EXPECT_EQ(topics[ns + "/uvswarm/neighbors"], std::make_pair(std::string("mrs_msgs/PoseWithCovarianceArrayStamped"), 30L)) << ns;
    EXPECT_EQ(topics[ns + "/uvswarm/markers"], std::make_pair(std::string("visualization_msgs/MarkerArray"), 30L)) << ns;
  }
  EXPECT_DOUBLE_EQ(y["duration"].as<double>(), 3.0);
}

TEST_F(RosbagRun, TrueOdometryIsTheTrajectoryAndTheEstimateIsNearIt) {
  // trajectories.csv: t_s,agent,x_m,y_m,z_m,... (4 decimals).
  Truth truth;
  ASSERT_NO_FATAL_FAILURE(read_truth(tmp_ / "run/trajectories.csv", truth));
  rosbag::Bag bag(tmp_ / "run.bag", rosbag::bagmode::Read);
  int matched = 0, estimates = 0, tfs = 0;
  double max_error_m = 0.0;
  std::map<long, std::array<double, 3>> true_uav1;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    if (m.getTopic() == "/tf") {
      const auto tf = m.instantiate<TFMessage>();
      ASSERT_TRUE(tf);
      ASSERT_EQ(tf->transforms.size(), 4u);
      EXPECT_EQ(tf->transforms[2].header.frame_id, "world");
      EXPECT_EQ(tf->transforms[2].child_frame_id, "uav2/fcu");
      ++tfs;
      continue;
    }
    if (m.getTopic() != "/uav1/odometry/true" && m.getTopic() != "/uav1/odometry/estimated") continue;
    const auto o = m.instantiate<Odometry>();
    ASSERT_TRUE(o);
    EXPECT_EQ(o->header.frame_id, "world");
    EXPECT_EQ(o->child_frame_id, "uav1/fcu");
    const long k = std::lround(o->header.stamp.toSec() * 10);
    const auto& q = o->pose.pose.orientation;
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-9);
    const std::array<double, 3> p{o->pose.pose.position.x, o->pose.pose.position.y, o->pose.pose.position.z};
    if (m.getTopic() == "/uav1/odometry/true") {
      const auto& r = truth.at({k, 1});
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[static_cast<std::size_t>(c)], r[static_cast<std::size_t>(c)], 0.6e-4);
      true_uav1[k] = p;
      ++matched;
    } else {
      ++estimates;
      if (k < 10) continue;  // The estimator starts from its first GNSS fix.
      const auto& r = truth.at({k, 1});
      double e2 = 0.0;
      for (int c = 0; c < 3; ++c) e2 += (p[static_cast<std::size_t>(c)] - r[static_cast<std::size_t>(c)]) * (p[static_cast<std::size_t>(c)] - r[static_cast<std::size_t>(c)]);
      max_error_m = std::max(max_error_m, std::sqrt(e2));
    }
  }
  EXPECT_EQ(tfs, 31);
  EXPECT_EQ(matched, 31);
  EXPECT_EQ(estimates, 30);
  EXPECT_GT(max_error_m, 1e-3);  // An estimate, not the truth copied...
  EXPECT_LT(max_error_m, 2.0);   // ...of the same UAV (the UAVs start >= 3 m apart).
  // It took off: the truth climbed.
  EXPECT_GT(true_uav1.rbegin()->second[2], true_uav1.begin()->second[2] + 0.5);
}

// forest_9 for 5 s at the kinematic level, ideal neighbors, each UAV's own laser: the neighbors its
// model used are where the truth has them (ideal detections through the alpha-beta tracker: within
// 1 m), in its fcu frame and the markers' world; the laser's trunks appear as obstacles.
TEST_F(RosbagRun, ModelNeighborsAndMarkersAreWhatTheUavsSaw) {
  const std::string bag_path = (tmp_ / "forest.bag").string();
  const std::string cmd = std::string(UVSWARM_CLI) + " run " UVSWARM_SOURCE_DIR "/scenarios/forest_9.yaml --seed 1 --quiet" +
                          " --set duration=5 --set perception.neighbors.model=ideal --set perception.obstacles.model=lidar" +
                          " --set flight.model=kinematic --out " + (tmp_ / "forest").string() + " --rosbag " + bag_path + " 2>&1";
  int status = 0;
  const std::string log = output_of(cmd, status);
  ASSERT_EQ(status, 0) << log;
  Truth truth;
  ASSERT_NO_FATAL_FAILURE(read_truth(tmp_ / "forest/trajectories.csv", truth));
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  long poses = 0, cylinders = 0, particles = 0, checked = 0;
  std::map<std::pair<long, int>, std::size_t> neighbor_count, marker_count;  // (sample, agent) -> neighbors
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    const std::string& topic = m.getTopic();
    if (topic.size() < 5 || topic.rfind("/uav", 0) != 0) continue;
    const int agent = std::atoi(topic.c_str() + 4);
    if (topic.find("/uvswarm/neighbors") != std::string::npos) {
      const auto a = m.instantiate<PoseArray>();
      ASSERT_TRUE(a);
      EXPECT_EQ(std::string(a->header.frame_id.c_str()), "uav" + std::to_string(agent) + "/fcu");
      const long k = std::lround(a->header.stamp.toSec() * 10);
      neighbor_count[{k, agent}] = a->poses.size();
      const auto& own = truth.at({k, agent});
      for (const auto& p : a->poses) {
        ++poses;
        ASSERT_LT(p.id, 9u);
        EXPECT_NE(static_cast<int>(p.id), agent);
        EXPECT_EQ(p.covariance[35], 1e6);  // No orientation estimate.
        // Kinematic flight is level: fcu is H, rotated by the heading (0 in forest_9) from W.
        const auto& other = truth.at({k, static_cast<int>(p.id)});
        const double dx = own[0] + p.pose.position.x - other[0], dy = own[1] + p.pose.position.y - other[1],
                     dz = own[2] + p.pose.position.z - other[2];
        EXPECT_LT(std::sqrt(dx * dx + dy * dy + dz * dz), 1.0) << topic << " t " << k / 10.0 << " id " << p.id;
      }
    } else if (topic.find("/uvswarm/markers") != std::string::npos) {
      const auto a = m.instantiate<MarkerArray>();
      ASSERT_TRUE(a);
      ASSERT_FALSE(a->markers.empty());
      EXPECT_EQ(a->markers.front().action, Marker::DELETEALL);
      const long k = std::lround(a->markers.front().header.stamp.toSec() * 10);
      for (const auto& mk : a->markers) {
        if (mk.action == Marker::DELETEALL) continue;
        EXPECT_EQ(mk.header.frame_id, "world");
        if (mk.ns == "obstacles" && mk.type == Marker::CYLINDER) ++cylinders;
        if (mk.ns == "particles") particles += static_cast<long>(mk.points.size());
        if (mk.ns == "neighbors") marker_count[{k, agent}] = mk.points.size();
      }
    }
  }
  // Each sample's neighbor markers are its neighbor poses (a bag orders messages of one time by topic).
  EXPECT_EQ(marker_count, neighbor_count);
  checked = static_cast<long>(marker_count.size());
  EXPECT_GT(poses, 9 * 50);  // About a neighbor or more per UAV and sample (the swarm is compact).
  EXPECT_EQ(checked, 9 * 50);  // 5 s at 10 Hz, each sample after the agents decided.
  EXPECT_GT(cylinders, 0);   // Trunks seen by the laser,
  EXPECT_GT(particles, 0);   // and their virtual particles.
}

}  // namespace
