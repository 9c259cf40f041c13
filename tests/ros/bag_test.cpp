// `uvswarm run --rosbag FILE.bag` (docs/ros.md): a 3 s open_4 at the full flight level recorded as a
// bag. `rosbag info --yaml` (Debian's rosbag, Python) lists /tf and each UAV's true and estimated
// odometry with their types and counts; read back with rosbag's C++ API, the true odometry is
// trajectories.csv's truth and the estimate is the onboard estimator's (near the truth, not equal).
// Each UAV's model neighbors and markers are there too; in a forest (kinematic flight, ideal
// neighbors, the laser) they hold the neighbors where they truly are and the trunks the laser saw.
// Under --sil ros1 (the agents in their nodes, which report what they used) the bag holds the same
// topics, counts and message bytes as the in-process one; a run whose node dies leaves no bag.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <signal.h>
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

#include "child_process.hpp"
#include "ros_messages.hpp"
#include "test_util.hpp"

namespace {

using uvswarm::ros1::test::free_loopback_port;
using uvswarm::ros1::test::listening;
using uvswarm::ros1::test::output_of;
using uvswarm::ros1::test::wait_for;
using namespace std::chrono_literals;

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

// `rosbag info --yaml`: topic -> (type, messages), and the duration.
using TopicCounts = std::map<std::string, std::pair<std::string, long>>;
TopicCounts rosbag_info(const fs::path& bag, const fs::path& ros_home, double* duration_s = nullptr) {
  int status = 0;
  // ROS_HOME: rosbag's Python may want a log directory; keep it out of ~/.ros.
  const std::string info = output_of("ROS_HOME=" + ros_home.string() + " " UVSWARM_ROSBAG " info --yaml " + bag.string(), status);
  EXPECT_EQ(status, 0) << info;
  TopicCounts topics;
  if (status != 0) return topics;
  const YAML::Node y = YAML::Load(info);
  for (const auto& t : y["topics"]) topics[t["topic"].as<std::string>()] = {t["type"].as<std::string>(), t["messages"].as<long>()};
  if (duration_s) *duration_s = y["duration"].as<double>();
  return topics;
}

// Every message of a bag, per topic in the order recorded: (record time, serialized bytes).
using BagBytes = std::map<std::string, std::vector<std::pair<ros::Time, std::vector<std::uint8_t>>>>;
BagBytes bag_bytes(const fs::path& path) {
  BagBytes out;
  rosbag::Bag bag(path.string(), rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    std::vector<std::uint8_t> bytes(m.size());
    ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
    m.write(stream);
    out[m.getTopic()].emplace_back(m.getTime(), std::move(bytes));
  }
  return out;
}

class RosbagRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = fs::temp_directory_path() / ("uvswarm_bag_test_" + std::to_string(getpid()));
    fs::create_directories(tmp_);
    status_ = 0;
    log_ = output_of(open4_command("run", ""), status_);
  }
  // 3 s of open_4 at full flight into tmp_/NAME and tmp_/NAME.bag, with `options` (--sil ros1).
  static std::string open4_command(const std::string& name, const std::string& options) {
    return std::string(UVSWARM_CLI) + " run " UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml --seed 1 --quiet" +
           " --set duration=3 --set perception.neighbors.model=ideal --set perception.obstacles.model=known" +
           " --set flight.model=full --out " + (tmp_ / name).string() + " --rosbag " + (tmp_ / (name + ".bag")).string() + " " +
           options + " 2>&1";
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
  double duration_s = 0.0;
  TopicCounts topics = rosbag_info(tmp_ / "run.bag", tmp_, &duration_s);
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
  EXPECT_DOUBLE_EQ(duration_s, 3.0);
}

// A run in process and through --sil ros1 (uvswarm starts a roscore on a free loopback port and the
// 4 nodes), both with --rosbag: the nodes report what their agents used at each sample, so the two
// bags hold the same topics and counts and the same messages byte for byte (stamps included).
// Returns the number of neighbor poses in the bags (what the comparison had to agree on).
long compare_sil_bag(const fs::path& tmp, const std::string& name, const std::string& levels) {
  const std::string run = std::string(UVSWARM_CLI) + " run " UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml --seed 1 --quiet --set duration=3 " +
                          levels + " --out " + (tmp / name).string();
  int status = 0;
  std::string log = output_of(run + " --rosbag " + (tmp / (name + ".bag")).string() + " 2>&1", status);
  EXPECT_EQ(status, 0) << log;
  const int port = free_loopback_port();
  EXPECT_GT(port, 0);
  EXPECT_FALSE(listening(port));
  const std::string env = "ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port) + " ROS_HOME=" + tmp.string() + " ";
  log = output_of(env + run + "_sil --sil ros1 --rosbag " + (tmp / (name + "_sil.bag")).string() + " 2>&1", status);
  EXPECT_EQ(status, 0) << log;
  if (status != 0) return 0;
  EXPECT_FALSE(listening(port));  // Its roscore is gone.
  EXPECT_EQ(rosbag_info(tmp / (name + "_sil.bag"), tmp), rosbag_info(tmp / (name + ".bag"), tmp));
  const BagBytes sil = bag_bytes(tmp / (name + "_sil.bag")), in_process = bag_bytes(tmp / (name + ".bag"));
  EXPECT_EQ(sil.size(), 17u);
  long messages = 0;
  for (const auto& [topic, expected] : in_process) {
    const auto it = sil.find(topic);
    if (it == sil.end() || it->second.size() != expected.size()) {
      ADD_FAILURE() << topic << ": not in the SIL bag, or another count";
      continue;
    }
    for (std::size_t k = 0; k < expected.size(); ++k, ++messages) {
      EXPECT_EQ(it->second[k].first, expected[k].first) << topic << " #" << k;
      EXPECT_TRUE(it->second[k].second == expected[k].second) << topic << " #" << k << " at " << expected[k].first.toSec() << " s";
    }
  }
  EXPECT_EQ(messages, 31 + 4 * 31 + 4 * 3 * 30);  // /tf; per UAV the truth, then estimate, neighbors, markers.
  long poses = 0;
  rosbag::Bag bag((tmp / (name + "_sil.bag")).string(), rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m : rosbag::View(bag))
    if (const auto a = m.getTopic().find("/uvswarm/neighbors") != std::string::npos ? m.instantiate<PoseArray>() : nullptr)
      poses += static_cast<long>(a->poses.size());
  return poses;
}

// Full flight (the estimator's odometry; the model waits for the take-off: no neighbors yet).
TEST_F(RosbagRun, UnderSilTheBagIsTheInProcessBagAtFullFlight) {
  compare_sil_bag(tmp_, "full", "--set perception.neighbors.model=ideal --set perception.obstacles.model=known --set flight.model=full");
}

// Kinematic flight with UV marker points: the neighbors the nodes decoded, and their markers.
TEST_F(RosbagRun, UnderSilTheBagIsTheInProcessBagWithUvdarPoints) {
  const long poses = compare_sil_bag(tmp_, "points", "--set perception.neighbors.model=uvdar-points --set flight.model=kinematic");
  EXPECT_GT(poses, 4 * 15);  // Neighbors tracked in at least half the samples: the bytes compared hold them.
}

// A node that dies during a --sil ros1 --rosbag run: the run fails (exit 1) and leaves neither the
// bag nor the run's directory.
TEST_F(RosbagRun, UnderSilARunWhoseNodeDiesLeavesNoBag) {
  const int port = free_loopback_port();
  ASSERT_GT(port, 0);
  setenv("ROS_MASTER_URI", ("http://127.0.0.1:" + std::to_string(port)).c_str(), 1);
  setenv("ROS_HOME", tmp_.c_str(), 1);
  const fs::path bag = tmp_ / "dies.bag", out = tmp_ / "dies";
  uvswarm::ros1::ChildProcess run({UVSWARM_CLI, "run", UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml", "--quiet", "--sil", "ros1",
                                   "--set", "duration=600", "--set", "perception.neighbors.model=ideal", "--set",
                                   "perception.obstacles.model=known", "--out", out.string(), "--rosbag", bag.string()},
                                  (tmp_ / "dies.log").string());
  // uvswarm's onboard nodes: its children running uvswarm_onboard_node.
  const auto nodes = [&] {
    std::vector<pid_t> pids;
    for (const auto& e : fs::directory_iterator("/proc")) {
      const pid_t pid = std::atoi(e.path().filename().c_str());
      std::ifstream stat(e.path() / "stat");
      std::string line;
      if (pid <= 0 || !std::getline(stat, line)) continue;
      // pid (comm) state ppid ...
      const auto close = line.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream rest(line.substr(close + 2));
      char state = 0;
      pid_t ppid = 0;
      rest >> state >> ppid;
      std::error_code ec;
      if (ppid == run.pid() && fs::read_symlink(e.path() / "exe", ec).filename() == "uvswarm_onboard_node") pids.push_back(pid);
    }
    return pids;
  };
  ASSERT_TRUE(wait_for([&] { return nodes().size() == 4 && fs::exists(bag); }, 30s)) << run.log_tail();
  std::this_thread::sleep_for(2s);  // Connected and flying, or still connecting: it must fail either way.
  const std::vector<pid_t> pids = nodes();
  ASSERT_FALSE(pids.empty());
  kill(pids.front(), SIGKILL);
  EXPECT_EQ(run.wait(30s), 1) << run.log_tail();
  EXPECT_NE(uvswarm::ros1::test::read_all(tmp_ / "dies.log").find("onboard node exited"), std::string::npos) << run.log_tail();
  EXPECT_FALSE(fs::exists(bag));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(listening(port));
  unsetenv("ROS_MASTER_URI");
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
