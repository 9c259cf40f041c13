// uvswarm_uvdar_node against a roscore of its own on loopback: the 11 real UV images of
// ../shared/data/uvdar-real published as sensor_msgs/Image give 48 points each (the detector's
// real-data test: tests/uvdar/detector_test.cpp), and bad images are dropped and counted while the
// node keeps running. A rendered neighbor gives fixes in B and tracks: in B without odometry, in the
// odometry's frame W with it (bad odometry dropped and counted). roscore and the node are stopped
// after every test, also when one fails (RAII; and each child gets SIGTERM if this process dies).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "child_process.hpp"
#include "ros_messages.hpp"
#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"
#include "uvswarm/uvdar/led_layout.hpp"
#include "uvswarm/uvdar/renderer.hpp"
#include "test_util.hpp"

namespace {

using uvswarm::ros1::test::free_loopback_port;
using uvswarm::ros1::test::wait_for;

using namespace std::chrono_literals;
using uvswarm::ros1::Image;
using uvswarm::ros1::ImagePoints;
using uvswarm::ros1::PoseArray;

const std::string kRealDir = UVSWARM_SOURCE_DIR "/../shared/data/uvdar-real";

using Child = uvswarm::ros1::ChildProcess;

// The messages received on one topic, by stamp.
struct Received {
  std::mutex mutex;
  std::map<double, ImagePoints> by_stamp;
  void on(const boost::shared_ptr<const ImagePoints>& m) {
    std::lock_guard<std::mutex> lock(mutex);
    by_stamp[m->stamp.toSec()] = *m;
  }
  bool has(double t_s) {
    std::lock_guard<std::mutex> lock(mutex);
    return by_stamp.count(t_s) > 0;
  }
  ImagePoints at(double t_s) {
    std::lock_guard<std::mutex> lock(mutex);
    return by_stamp.at(t_s);
  }
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return by_stamp.size();
  }
};

Image mono8_image(const std::string& path, double t_s) {
  const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
  Image img;
  img.header.stamp = ros::Time(t_s);
  img.height = static_cast<std::uint32_t>(gray.rows);
  img.width = static_cast<std::uint32_t>(gray.cols);
  img.encoding = "mono8";
  img.step = img.width;
  img.data.assign(gray.data, gray.data + gray.total());
  return img;
}

// One roscore on a free loopback port and ros::init per test suite (roscpp initializes once per
// process); the node (left camera only, the real calibration) and this process's publisher and
// subscribers per test. The images show a calibration grid, not taken from a UAV: without
// _own_body_mask:=false the left camera's own-body mask hides 5 of the 48 LEDs.
class UvdarNodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(kRealDir + "/bluefox_fisheye_uv_markers_test/image_01.jpg")) return;
    const int port = free_loopback_port();
    if (port <= 0) return;
    uri_ = "http://127.0.0.1:" + std::to_string(port);
    ros_home_ = std::filesystem::temp_directory_path() / ("uvswarm_ros_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(ros_home_);
    setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    setenv("ROS_HOME", ros_home_.c_str(), 1);  // roscore's logs, not ~/.ros
    unsetenv("ROS_HOSTNAME");
    roscore_ = new Child({UVSWARM_ROSCORE, "-p", std::to_string(port)}, (ros_home_ / "roscore.log").string());
    const std::map<std::string, std::string> remap{{"__master", uri_}, {"__ip", "127.0.0.1"}};
    ros::init(remap, "uvswarm_uvdar_node_test", ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
    master_up_ = wait_for([] { return ros::master::check(); }, 30s);
  }

  static void TearDownTestSuite() {
    if (ros::isInitialized()) ros::shutdown();
    delete roscore_;
    roscore_ = nullptr;
    if (!ros_home_.empty()) std::filesystem::remove_all(ros_home_);
  }

  void SetUp() override {
    if (!std::filesystem::exists(kRealDir + "/bluefox_fisheye_uv_markers_test/image_01.jpg"))
      GTEST_SKIP() << "real UVDAR images not found in " << kRealDir << " (../shared absent)";
    ASSERT_TRUE(master_up_) << "roscore did not come up on " << uri_;
    nh_ = std::make_unique<ros::NodeHandle>();
    spinner_ = std::make_unique<ros::AsyncSpinner>(1);
    spinner_->start();
    pub_ = nh_->advertise<Image>("uvdar_bluefox/left/image_raw", 20);
    points_sub_ = nh_->subscribe<ImagePoints>("uvdar/points_seen_left", 20, &Received::on, &points_);
    blinkers_sub_ = nh_->subscribe<ImagePoints>("uvdar/blinkers_seen_left", 20, &Received::on, &blinkers_);
    poses_sub_ = nh_->subscribe<PoseArray>("uvdar/measuredPoses", 50, [this](const boost::shared_ptr<const PoseArray>& m) {
      std::lock_guard<std::mutex> lock(poses_mutex_);
      measured_.push_back(*m);
    });
    tracks_sub_ = nh_->subscribe<PoseArray>("uvdar/filteredPoses", 50, [this](const boost::shared_ptr<const PoseArray>& m) {
      std::lock_guard<std::mutex> lock(poses_mutex_);
      filtered_.push_back(*m);
    });
    dropped_sub_ = nh_->subscribe<uvswarm::ros1::UInt64>(
        "uvswarm_uvdar_node/dropped_images", 5,
        [this](const boost::shared_ptr<const uvswarm::ros1::UInt64>& m) { dropped_ = static_cast<long>(m->data); });
    ASSERT_NO_FATAL_FAILURE(start_node("_use_odometry:=false"));  // The tracks in B.
  }

  // (Re)starts the node with one extra option and waits until it is connected.
  void start_node(const std::string& option) {
    node_.reset();
    dropped_ = -1;
    node_ = std::make_unique<Child>(std::vector<std::string>{
        UVSWARM_UVDAR_NODE, "_cameras:=[left]", "_own_body_mask:=false",
        "_calibration_file:=" + kRealDir + "/calib_results_bf_uv_fe.txt", option}, (ros_home_ / "node.log").string());
    ASSERT_TRUE(wait_for([this] {
      return pub_.getNumSubscribers() > 0 && points_sub_.getNumPublishers() > 0 &&
             blinkers_sub_.getNumPublishers() > 0 && poses_sub_.getNumPublishers() > 0 &&
             tracks_sub_.getNumPublishers() > 0 && dropped_ >= 0;
    }, 30s)) << "the node did not connect (running: " << node_->running() << "): " << node_->log_tail(20);
  }

  void TearDown() override {
    if (spinner_) spinner_->stop();
    pub_.shutdown();
    points_sub_.shutdown();
    blinkers_sub_.shutdown();
    dropped_sub_.shutdown();
    poses_sub_.shutdown();
    tracks_sub_.shutdown();
    nh_.reset();
    node_.reset();
  }

  // Publishes `img` and waits for the node's answer on both topics.
  bool publish_and_wait(const Image& img) {
    pub_.publish(img);
    const double t = img.header.stamp.toSec();
    return wait_for([&] { return points_.has(t) && blinkers_.has(t); }, 10s);
  }

  // Publishes the frames one by one (each answered before the next), then waits for a confirmed track.
  void publish_until_tracked(const std::vector<Image>& images) {
    for (std::size_t k = 0; k < images.size(); ++k) ASSERT_TRUE(publish_and_wait(images[k])) << "frame " << k;
    ASSERT_TRUE(wait_for([this] {
      std::lock_guard<std::mutex> lock(poses_mutex_);
      return !filtered_.empty() && !filtered_.back().poses.empty();
    }, 5s)) << "no confirmed track";
  }

  static inline std::string uri_;
  static inline std::filesystem::path ros_home_;
  static inline Child* roscore_ = nullptr;
  static inline bool master_up_ = false;
  std::unique_ptr<Child> node_;
  std::unique_ptr<ros::NodeHandle> nh_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Publisher pub_;
  ros::Subscriber points_sub_, blinkers_sub_, dropped_sub_, poses_sub_, tracks_sub_;
  Received points_, blinkers_;
  std::mutex poses_mutex_;
  std::vector<PoseArray> measured_, filtered_;
  std::atomic<long> dropped_{-1};
};

// The 11 frames are separate photographs, not a video: 1 s apart in stamp time, so the decoder
// drops every track of the previous frame (60 lost frames > max_misses) and follows 48 new ones.
TEST_F(UvdarNodeTest, RealImagesGive48PointsEach) {
  // _cameras:=[left] took: only the left camera's topics exist.
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  auto advertised = [&](const std::string& name) {
    for (const auto& t : topics)
      if (t.name == name) return true;
    return false;
  };
  EXPECT_TRUE(advertised("/uvdar/points_seen_left"));
  EXPECT_TRUE(advertised("/uvdar/measuredPoses"));
  EXPECT_FALSE(advertised("/uvdar/points_seen_right"));
  EXPECT_FALSE(advertised("/uvdar/blinkers_seen_back"));

  for (int i = 1; i <= 11; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/bluefox_fisheye_uv_markers_test/image_%02d.jpg", i);
    const double t = 100.0 + i;
    ASSERT_TRUE(publish_and_wait(mono8_image(kRealDir + name, t))) << name << ": no answer";
    const ImagePoints pts = points_.at(t), blk = blinkers_.at(t);
    EXPECT_EQ(pts.points.size(), 48u) << name;
    EXPECT_EQ(blk.points.size(), 48u) << name;
    EXPECT_EQ(pts.image_width, 752u);
    EXPECT_EQ(pts.image_height, 480u);
    // A LED that does not blink never gets an ID; a detected point's value is its peak, >= threshold.
    for (const auto& p : blk.points) EXPECT_EQ(p.value, -1.0) << name;
    for (const auto& p : pts.points) {
      EXPECT_GE(p.value, 1.0) << name;
      EXPECT_LE(p.value, 255.0) << name;
      EXPECT_TRUE(p.x >= 0 && p.x < 752 && p.y >= 0 && p.y < 480) << name;
    }
  }
  EXPECT_EQ(dropped_.load(), 0);
}

TEST_F(UvdarNodeTest, BadImagesAreDroppedCountedAndTheNodeGoesOn) {
  const std::string good = kRealDir + "/bluefox_fisheye_uv_markers_test/image_01.jpg";
  Image rgb = mono8_image(good, 10.0);
  rgb.encoding = "rgb8";
  rgb.step = 3 * rgb.width;
  rgb.data.resize(static_cast<std::size_t>(rgb.step) * rgb.height);
  pub_.publish(rgb);
  ASSERT_TRUE(wait_for([this] { return dropped_ == 1; }, 10s)) << "dropped: " << dropped_;

  Image small = mono8_image(good, 11.0);
  small.width = 100;
  small.step = 100;
  pub_.publish(small);
  ASSERT_TRUE(wait_for([this] { return dropped_ == 2; }, 10s)) << "dropped: " << dropped_;

  Image short_data = mono8_image(good, 12.0);
  short_data.data.resize(1000);
  pub_.publish(short_data);
  ASSERT_TRUE(wait_for([this] { return dropped_ == 3; }, 10s)) << "dropped: " << dropped_;

  // Still alive and answering, and none of the bad images was answered.
  ASSERT_TRUE(publish_and_wait(mono8_image(good, 13.0)));
  EXPECT_EQ(points_.at(13.0).points.size(), 48u);
  Image backwards = mono8_image(good, 12.5);  // a stamp before the previous frame's
  pub_.publish(backwards);
  ASSERT_TRUE(wait_for([this] { return dropped_ == 4; }, 10s)) << "dropped: " << dropped_;
  EXPECT_EQ(points_.size(), 1u);
  EXPECT_EQ(blinkers_.size(), 1u);
  EXPECT_TRUE(node_->running());
}

// A neighbor blinking `id` at target_B in the observer's B (level, in the left camera's view),
// rendered by the simulator's renderer into 1.5 s of 60 fps frames from stamp t0_s (seeded: the same
// frames every run).
std::vector<Image> rendered_neighbor(int id, const uvswarm::geometry::Vec3& target_B, double t0_s) {
  using namespace uvswarm;
  const uvdar::OcamModel camera = uvdar::load_ocam_model(kRealDir + "/calib_results_bf_uv_fe.txt");
  const uvdar::CameraMount left = uvdar::camera_rig("three").front();
  const uvdar::LedLayout layout = uvdar::quadrotor_layout();
  const uvdar::Codebook book = uvdar::binary_codebook();
  const uvdar::RenderParams params = uvdar::default_render_params();
  world::Rng seed_rng(1, 0, 100), rng(1, 0, 101);
  const uvdar::Renderer renderer(params, seed_rng);
  std::vector<std::uint8_t> frame;
  std::vector<Image> images;
  for (int k = 0; k < 90; ++k) {
    std::vector<uvdar::Blob> blobs;
    if (book.bit(id, k)) {
      for (const uvdar::Led& led : layout.leds) {
        const geometry::Vec3 p_B = target_B + led.p_B;  // target level with yaw 0: its B is ours shifted
        const geometry::Vec3 to_lens = left.t_BC_m - p_B;
        const double cos_off = led.axis_B.dot(to_lens.normalized());
        const double intensity = layout.relative_intensity(cos_off);
        if (intensity <= 0.0) continue;
        const uvdar::Pixel px = uvdar::project_C(camera, left.R_BC.transpose() * (p_B - left.t_BC_m));
        blobs.push_back({px.col_px, px.row_px, uvdar::led_energy_dn(params, to_lens.norm(), intensity, 1.0)});
      }
    }
    renderer.render(blobs, {}, nullptr, rng, frame);
    Image& img = images.emplace_back();
    img.header.stamp = ros::Time(t0_s + k / book.bit_rate_hz);
    img.width = static_cast<std::uint32_t>(params.width_px);
    img.height = static_cast<std::uint32_t>(params.height_px);
    img.encoding = "mono8";
    img.step = img.width;
    img.data.assign(frame.begin(), frame.end());
  }
  return images;
}

// A neighbor blinking ID 5, 3 m to the left (in the left camera's view, level, yaw 0), rendered
// into 1.5 s of 60 fps frames by the simulator's renderer: once decoded, the node's fixes and
// tracks give ID 5 near the truth, with a positive-definite position covariance. No odometry
// (_use_odometry:=false): the tracks are in B too.
TEST_F(UvdarNodeTest, RenderedNeighborGivesFixesAndTracks) {
  using namespace uvswarm;
  ASSERT_EQ(uvdar::camera_rig("three").front().name, "left");
  constexpr int kId = 5;
  const geometry::Vec3 target_B(0.0, 3.0, 0.0);  // truth, observer's B, m
  ASSERT_NO_FATAL_FAILURE(publish_until_tracked(rendered_neighbor(kId, target_B, 200.0)));
  std::lock_guard<std::mutex> lock(poses_mutex_);
  const auto check = [&](const PoseArray& a, const char* what) {
    ASSERT_EQ(a.poses.size(), 1u) << what;
    const auto& p = a.poses[0];
    EXPECT_EQ(p.id, static_cast<std::uint64_t>(kId)) << what;
    EXPECT_EQ(std::string(a.header.frame_id.c_str()), "fcu") << what;
    const geometry::Vec3 est(p.pose.position.x, p.pose.position.y, p.pose.position.z);
    // Distance: 0.23 m off here (deterministic: seeded renderer, every frame answered before the
    // next); uvdar-eval's 2-10 m distance RMSE is 0.2-0.26 m (docs/uvdar.md). 0.5 m still catches a
    // wrong frame or axis (the mirrored side is 6 m off). Bearing: within 0.05 rad.
    EXPECT_LT((est - target_B).norm(), 0.5) << what << ": (" << est.transpose() << ")";
    EXPECT_GT(est.normalized().dot(target_B.normalized()), std::cos(0.05)) << what << ": (" << est.transpose() << ")";
    for (int i = 0; i < 3; ++i) EXPECT_GT(p.covariance[static_cast<std::size_t>(7 * i)], 0.0) << what;
    EXPECT_EQ(p.covariance[1], p.covariance[6]) << what << ": symmetric";
  };
  const auto last_measured = std::find_if(measured_.rbegin(), measured_.rend(), [](const PoseArray& a) { return !a.poses.empty(); });
  ASSERT_NE(last_measured, measured_.rend()) << "no fix";
  check(*last_measured, "measuredPoses");
  check(filtered_.back(), "filteredPoses");
  EXPECT_EQ(dropped_.load(), 0);
}

// The node with odometry (its default): the same rendered neighbor seen by an observer at
// (10, 20, 5) m in W, heading +90 deg (north), so the neighbor 3 m to its left is at (7, 20, 5) m in
// W. Fixes stay in B; tracks are in the odometry's frame at the neighbor's W position. Odometry
// with a NaN, in another frame or with a stamp going back is dropped and counted, and the good
// odometry still places the fixes.
TEST_F(UvdarNodeTest, WithOdometryTracksAreInTheOdometrysFrame) {
  using namespace uvswarm;
  // (Its default; given, since SetUp's node left _use_odometry:=false on the parameter server.)
  ASSERT_NO_FATAL_FAILURE(start_node("_use_odometry:=true"));
  using Odometry = uvswarm::ros1::Odometry;
  ros::Publisher odometry = nh_->advertise<Odometry>("odometry", 200);
  std::atomic<long> dropped_odometry{-1};
  ros::Subscriber dropped_sub = nh_->subscribe<uvswarm::ros1::UInt64>(
      "uvswarm_uvdar_node/dropped_odometry", 5,
      [&](const boost::shared_ptr<const uvswarm::ros1::UInt64>& m) { dropped_odometry = static_cast<long>(m->data); });
  ASSERT_TRUE(wait_for([&] { return odometry.getNumSubscribers() > 0 && dropped_odometry == 0; }, 10s))
      << odometry.getNumSubscribers() << " " << dropped_odometry << node_->log_tail(20);
  const geometry::Vec3 p_WB(10.0, 20.0, 5.0), target_B(0.0, 3.0, 0.0), target_W(7.0, 20.0, 5.0);
  const auto odom = [&](double t_s, const char* frame, double x) {
    Odometry m;
    m.header.stamp = ros::Time(t_s);
    m.header.frame_id = frame;
    m.child_frame_id = "uav1/fcu";
    m.pose.pose.position.x = x, m.pose.pose.position.y = p_WB.y(), m.pose.pose.position.z = p_WB.z();
    m.pose.pose.orientation.z = std::sin(M_PI / 4), m.pose.pose.orientation.w = std::cos(M_PI / 4);  // yaw +90 deg
    return m;
  };
  // 10 Hz over the frames' 1.5 s, then the bad ones (each after the good stream, so only it is bad).
  for (int k = 0; k <= 16; ++k) odometry.publish(odom(200.0 + 0.1 * k, "uav1/local_origin", p_WB.x()));
  odometry.publish(odom(150.0, "uav1/local_origin", p_WB.x()));                               // A stamp going back.
  odometry.publish(odom(202.0, "uav1/local_origin", std::numeric_limits<double>::quiet_NaN()));  // Not finite.
  odometry.publish(odom(203.0, "uav1/gps_origin", p_WB.x()));                                 // Another frame.
  ASSERT_TRUE(wait_for([&] { return dropped_odometry == 3; }, 10s)) << dropped_odometry;
  ASSERT_NO_FATAL_FAILURE(publish_until_tracked(rendered_neighbor(5, target_B, 200.0)));
  std::lock_guard<std::mutex> lock(poses_mutex_);
  const auto position = [](const PoseArray& a) {
    const auto& p = a.poses.at(0).pose.position;
    return geometry::Vec3(p.x, p.y, p.z);
  };
  const auto last_measured = std::find_if(measured_.rbegin(), measured_.rend(), [](const PoseArray& a) { return !a.poses.empty(); });
  ASSERT_NE(last_measured, measured_.rend()) << "no fix";
  EXPECT_EQ(std::string(last_measured->header.frame_id.c_str()), "fcu");
  EXPECT_LT((position(*last_measured) - target_B).norm(), 0.5) << position(*last_measured).transpose();
  const PoseArray& tracks = filtered_.back();
  ASSERT_EQ(tracks.poses.size(), 1u);
  EXPECT_EQ(tracks.poses[0].id, 5u);
  EXPECT_EQ(std::string(tracks.header.frame_id.c_str()), "uav1/local_origin");
  // As accurate as in B (the ranging's 0.23 m at 3 m); in B the track would be near (0, 3, 0), 11 m off.
  EXPECT_LT((position(tracks) - target_W).norm(), 0.5) << position(tracks).transpose();
  // The covariance turned with the observer: in B the range (y) is the uncertain axis, in W it is x.
  EXPECT_GT(tracks.poses[0].covariance[0], tracks.poses[0].covariance[7]);
  EXPECT_EQ(dropped_odometry.load(), 3);
  EXPECT_TRUE(node_->running());
}

}  // namespace
