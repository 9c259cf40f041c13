// Software-in-the-loop over ROS 1 (`uvswarm run --sil ros1`, docs/ros.md).
// SilMessages: a SensorFrame and a Command with its status survive to_msg, ROS serialization and
// from_msg bit for bit (every field set, none left at its default); a fresh UV image crosses as
// mono8 pixel for pixel, a stale one not at all, and an unreadable one is named.
// SilRun: a short open_4 through --sil ros1 (4 uvswarm_onboard_node processes, a roscore that
// uvswarm starts itself on a free loopback port) gives the in-process run's trajectories.csv byte
// for byte and its summary.json (wall time and real-time factor aside); uvswarm stops the roscore
// it started. A second pair (UV marker points, laser scans, kinematic flight) against a roscore of
// the test's own leaves that roscore running. The complete system (UV images) gives the same too.
// OnboardNode: the node alone, fed by hand: each good frame answered once with its tick; frames whose
// tick or time go back, or whose time is not finite, dropped and counted, and the node goes on; a
// bad parameter (also a scenario key as a parameter): exit 2 with one line; an unreadable UV image
// counted, its tick still answered; under /use_sim_time its ROS time is its frames', not /clock's.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "sil_convert.hpp"
#include "test_util.hpp"

namespace {

using uvswarm::ros1::test::free_loopback_port;
using uvswarm::ros1::test::listening;
using uvswarm::ros1::test::read_all;
using uvswarm::ros1::test::wait_for;

using namespace uvswarm;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

template <class M>
M round_trip(const M& m) {
  const std::uint32_t n = ros::serialization::serializationLength(m);
  std::vector<std::uint8_t> buf(n);
  ros::serialization::OStream out(buf.data(), n);
  ros::serialization::serialize(out, m);
  M back;
  ros::serialization::IStream in(buf.data(), n);
  ros::serialization::deserialize(in, back);
  return back;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const geometry::Vec3& a, const geometry::Vec3& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0; }
bool same_bits(const geometry::Mat3& a, const geometry::Mat3& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 9) == 0; }

// Doubles no decimal text or float would keep: the last bits matter.
double odd(int k) { return std::nextafter(0.1 * k + 1.0 / 3.0, 1e9); }
geometry::Vec3 odd3(int k) { return {odd(k), -odd(k + 1), odd(k + 2) * 1e-7}; }
geometry::Mat3 odd9(int k) {
  geometry::Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = odd(k + 3 * r + c);  // Not symmetric: a transposition shows.
  return R;
}

TEST(SilMessages, SensorFrameRoundTripsBitExactly) {
  agent::SensorFrame f;
  f.t_s = odd(1);
  f.own.p_W = odd3(2);
  f.own.v_W = odd3(3);
  f.own.yaw_rad = odd(4);
  f.own.R_HB = odd9(5);
  f.neighbors_updated = true;
  f.neighbors = {{3, odd3(6), odd(7)}, {1, odd3(8), odd(9)}};
  f.obstacles_updated = true;
  f.circles = {{odd3(10), odd(11)}};
  f.lines = {{odd3(12), odd3(13)}};
  f.uv.resize(2);
  f.uv[1].fresh = true;
  f.uv[1].t_s = odd(14);
  f.uv[1].points = {{odd(15), odd(16), 201, odd(17)}};
  f.scan.fresh = true;
  f.scan.t_s = odd(18);
  f.scan.angle_min_rad = odd(19);
  f.scan.angle_increment_rad = odd(20);
  f.scan.range_min_m = odd(21);
  f.scan.range_max_m = odd(22);
  f.scan.roll_rad = odd(23);
  f.scan.pitch_rad = odd(24);
  f.scan.ranges_m = {1.25f, std::nextafter(3.0f, 4.0f), std::numeric_limits<float>::infinity()};
  f.flight.t_s = odd(25);
  f.flight.imu = {odd(26), odd3(27), odd3(28)};
  f.flight.attitude = {odd(29), odd9(30)};
  f.flight.gnss_fresh = true;
  f.flight.gnss = {odd(31), odd3(32)};
  f.flight.range_fresh = true;
  f.flight.range = {odd(33), true, odd(34)};

  ros1::SilFrame m;
  ros1::to_msg(f, 123456789012L, m);
  const ros1::SilFrame back_msg = round_trip(m);
  EXPECT_EQ(back_msg.tick, 123456789012UL);
  agent::SensorFrame g;
  ros1::from_msg(back_msg, g);
  EXPECT_TRUE(same_bits(g.t_s, f.t_s));
  EXPECT_TRUE(same_bits(g.own.p_W, f.own.p_W));
  EXPECT_TRUE(same_bits(g.own.v_W, f.own.v_W));
  EXPECT_TRUE(same_bits(g.own.yaw_rad, f.own.yaw_rad));
  EXPECT_TRUE(same_bits(g.own.R_HB, f.own.R_HB));
  EXPECT_TRUE(g.neighbors_updated);
  ASSERT_EQ(g.neighbors.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(g.neighbors[k].id, f.neighbors[k].id);
    EXPECT_TRUE(same_bits(g.neighbors[k].p_H, f.neighbors[k].p_H));
    EXPECT_TRUE(same_bits(g.neighbors[k].t_s, f.neighbors[k].t_s));
  }
  EXPECT_TRUE(g.obstacles_updated);
  ASSERT_EQ(g.circles.size(), 1u);
  EXPECT_TRUE(same_bits(g.circles[0].c_H, f.circles[0].c_H));
  EXPECT_TRUE(same_bits(g.circles[0].radius_m, f.circles[0].radius_m));
  ASSERT_EQ(g.lines.size(), 1u);
  EXPECT_TRUE(same_bits(g.lines[0].n_H, f.lines[0].n_H));
  EXPECT_TRUE(same_bits(g.lines[0].p_nearest_H, f.lines[0].p_nearest_H));
  ASSERT_EQ(g.uv.size(), 2u);
  EXPECT_FALSE(g.uv[0].fresh);
  EXPECT_TRUE(g.uv[1].fresh);
  EXPECT_TRUE(same_bits(g.uv[1].t_s, f.uv[1].t_s));
  ASSERT_EQ(g.uv[1].points.size(), 1u);
  EXPECT_TRUE(same_bits(g.uv[1].points[0].x_px, f.uv[1].points[0].x_px));
  EXPECT_TRUE(same_bits(g.uv[1].points[0].y_px, f.uv[1].points[0].y_px));
  EXPECT_EQ(g.uv[1].points[0].peak, 201);
  EXPECT_TRUE(same_bits(g.uv[1].points[0].sum, f.uv[1].points[0].sum));
  EXPECT_TRUE(g.scan.fresh);
  for (auto [a, b] : {std::pair{g.scan.t_s, f.scan.t_s}, {g.scan.angle_min_rad, f.scan.angle_min_rad},
                      {g.scan.angle_increment_rad, f.scan.angle_increment_rad}, {g.scan.range_min_m, f.scan.range_min_m},
                      {g.scan.range_max_m, f.scan.range_max_m}, {g.scan.roll_rad, f.scan.roll_rad},
                      {g.scan.pitch_rad, f.scan.pitch_rad}})
    EXPECT_TRUE(same_bits(a, b));
  EXPECT_EQ(g.scan.ranges_m, f.scan.ranges_m);
  EXPECT_TRUE(same_bits(g.flight.t_s, f.flight.t_s));
  EXPECT_TRUE(same_bits(g.flight.imu.t_s, f.flight.imu.t_s));
  EXPECT_TRUE(same_bits(g.flight.imu.accel_B, f.flight.imu.accel_B));
  EXPECT_TRUE(same_bits(g.flight.imu.gyro_B, f.flight.imu.gyro_B));
  EXPECT_TRUE(same_bits(g.flight.attitude.t_s, f.flight.attitude.t_s));
  EXPECT_TRUE(same_bits(g.flight.attitude.R_WB, f.flight.attitude.R_WB));
  EXPECT_TRUE(g.flight.gnss_fresh);
  EXPECT_TRUE(same_bits(g.flight.gnss.t_s, f.flight.gnss.t_s));
  EXPECT_TRUE(same_bits(g.flight.gnss.p_W, f.flight.gnss.p_W));
  EXPECT_TRUE(g.flight.range_fresh);
  EXPECT_TRUE(g.flight.range.valid);
  EXPECT_TRUE(same_bits(g.flight.range.t_s, f.flight.range.t_s));
  EXPECT_TRUE(same_bits(g.flight.range.range_m, f.flight.range.range_m));
}

TEST(SilMessages, AFreshUvImageCrossesAsMono8RowByRowAndAStaleOneStaysHome) {
  // A 5x3 image inside a buffer 8 bytes to the row: the stride is not sent, the pixels are.
  std::vector<std::uint8_t> buf(8 * 3);
  for (std::size_t k = 0; k < buf.size(); ++k) buf[k] = static_cast<std::uint8_t>(7 * k + 1);
  agent::SensorFrame f;
  f.uv.resize(2);
  for (auto& u : f.uv) u.image = {buf.data(), 5, 3, 8};
  f.uv[0].fresh = true;
  f.uv[0].t_s = 1.25;
  f.uv[1].fresh = false;  // This tick's view is last frame's: not sent.
  ros1::SilFrame m;
  ros1::to_msg(f, 1, m);
  EXPECT_EQ(m.uv[0].image.encoding, "mono8");
  EXPECT_EQ(m.uv[0].image.width, 5u);
  EXPECT_EQ(m.uv[0].image.height, 3u);
  EXPECT_EQ(m.uv[0].image.step, 5u);
  EXPECT_NEAR(m.uv[0].image.header.stamp.toSec(), 1.25, 1e-9);
  EXPECT_TRUE(m.uv[1].image.data.empty());
  agent::SensorFrame g;
  const ros1::SilFrame back = round_trip(m);
  ros1::from_msg(back, g);
  ASSERT_EQ(g.uv.size(), 2u);
  const uvdar::ImageView& v = g.uv[0].image;
  ASSERT_NE(v.data, nullptr);
  EXPECT_EQ(v.width_px, 5);
  EXPECT_EQ(v.height_px, 3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 5; ++c) EXPECT_EQ(v.at(r, c), f.uv[0].image.at(r, c)) << r << "," << c;
  EXPECT_EQ(g.uv[1].image.data, nullptr);
  EXPECT_TRUE(g.uv[1].points.empty());
}

TEST(SilMessages, AnImageThatCannotBeReadIsNamedAndGivesNoView) {
  ros1::SilFrame m;
  m.uv.resize(1);
  m.uv[0].fresh = true;
  auto& img = m.uv[0].image;
  EXPECT_EQ(ros1::image_problem(img), nullptr);  // Empty: nothing to read (the points level).
  img.width = 4, img.height = 2, img.step = 4, img.encoding = "mono8";
  img.data.assign(8, 50);
  EXPECT_EQ(ros1::image_problem(img), nullptr);
  img.encoding = "rgb8";
  EXPECT_STREQ(ros1::image_problem(img), "an encoding other than mono8");
  img.encoding = "mono8";
  img.step = 3;
  EXPECT_STREQ(ros1::image_problem(img), "a width, height or step that do not fit");
  img.step = 4;
  img.data.assign(7, 50);
  EXPECT_STREQ(ros1::image_problem(img), "fewer bytes than step x height");
  agent::SensorFrame f;
  ros1::from_msg(m, f);
  EXPECT_EQ(f.uv[0].image.data, nullptr);
}

TEST(SilMessages, CommandAndStatusRoundTripBitExactly) {
  agent::Command c;
  c.v_ref_W = odd3(1);
  c.p_ref_W = odd3(2);
  c.yaw_ref_rad = odd(3);
  c.throttle.resize(4);
  c.throttle << odd(4), odd(5), odd(6), odd(7);
  sim::AgentStatus st;
  st.estimate.valid = true;
  st.estimate.t_s = odd(8);
  st.estimate.p_W = odd3(9);
  st.estimate.v_W = odd3(10);
  st.takeoff_done_s = odd(11);
  st.mpc = {11, 12, 13, 14, 15, 16, 17};
  st.avoidance_manoeuvres = 18;
  st.lidar = {19, 20, 21, 22, 23, 24};
  st.failsafe = agent::Failsafe::kLaserLost;
  st.failsafe_t_s = odd(26);
  st.frame_jump_m = odd(27);
  st.frame_jump_t_s = odd(28);
  st.cameras_doubts = 29;
  ros1::SilCommand m;
  ros1::to_msg(c, st, 42, odd(25), m);
  agent::Command d;
  sim::AgentStatus su;
  ros1::from_msg(round_trip(m), d, su);
  EXPECT_TRUE(same_bits(d.v_ref_W, c.v_ref_W));
  EXPECT_TRUE(same_bits(d.p_ref_W, c.p_ref_W));
  EXPECT_TRUE(same_bits(d.yaw_ref_rad, c.yaw_ref_rad));
  ASSERT_EQ(d.throttle.size(), 4);
  EXPECT_EQ(std::memcmp(d.throttle.data(), c.throttle.data(), 4 * sizeof(double)), 0);
  EXPECT_TRUE(su.estimate.valid);
  EXPECT_TRUE(same_bits(su.estimate.t_s, st.estimate.t_s));
  EXPECT_TRUE(same_bits(su.estimate.p_W, st.estimate.p_W));
  EXPECT_TRUE(same_bits(su.estimate.v_W, st.estimate.v_W));
  ASSERT_TRUE(su.takeoff_done_s);
  EXPECT_TRUE(same_bits(*su.takeoff_done_s, *st.takeoff_done_s));
  EXPECT_FALSE(su.landed_s);
  EXPECT_EQ(su.mpc.solves, 11);
  EXPECT_EQ(su.mpc.iterations, 12);
  EXPECT_EQ(su.mpc.max_iterations, 13);
  EXPECT_EQ(su.mpc.inexact, 14);
  EXPECT_EQ(su.mpc.failures, 15);
  EXPECT_EQ(su.mpc.skipped, 16);
  EXPECT_EQ(su.mpc.softened, 17);
  EXPECT_EQ(su.avoidance_manoeuvres, 18);
  EXPECT_EQ(su.lidar.scans, 19);
  EXPECT_EQ(su.lidar.lines, 24);
  EXPECT_EQ(su.failsafe, agent::Failsafe::kLaserLost);
  EXPECT_TRUE(same_bits(su.failsafe_t_s, st.failsafe_t_s));
  EXPECT_TRUE(same_bits(su.frame_jump_m, st.frame_jump_m));
  EXPECT_TRUE(same_bits(su.frame_jump_t_s, st.frame_jump_t_s));
  EXPECT_EQ(su.cameras_doubts, st.cameras_doubts);
}

// --- The whole run, through processes. ---

using Child = ros1::ChildProcess;

nlohmann::json summary_without_timing(const fs::path& dir) {
  nlohmann::json j = nlohmann::json::parse(read_all(dir / "summary.json"));
  j.erase("wall_time_s");
  j.erase("realtime_factor");
  return j;
}

const std::vector<std::string> kRun{UVSWARM_CLI, "run", UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml", "--seed", "1",
                                    "--quiet", "--threads", "1", "--set", "duration=3"};
// Ideal neighbors, known obstacles and the full flight stack (estimator, MPC, SO(3), autopilot: GNSS,
// IMU, AHRS and range finder over ROS), take-off included.
const std::vector<std::string> kFull{"--set", "perception.neighbors.model=ideal", "--set", "perception.obstacles.model=known",
                                     "--set", "flight.model=full"};
// UV marker points and laser scans over ROS, kinematic flight (own state as odometry).
const std::vector<std::string> kPointsLidar{"--set", "perception.neighbors.model=uvdar-points", "--set",
                                            "perception.obstacles.model=lidar", "--set", "flight.model=kinematic"};

// The complete system (the scenario's own levels: UV images rendered by the simulator and decoded
// in the nodes, laser scans, the full flight stack), past the take-off (about 5.5 s) so that the
// UAVs flock on what the nodes saw.
const std::vector<std::string> kComplete{"--set", "duration=7"};

class SilRun : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp_ = fs::temp_directory_path() / ("uvswarm_sil_test_" + std::to_string(getpid()));
    fs::create_directories(tmp_ / "ros_home");
    port_ = free_loopback_port();
    ASSERT_GT(port_, 0);
    ASSERT_FALSE(listening(port_));
    // Loopback only; roscore's and the nodes' logs in the temporary directory, not ~/.ros.
    setenv("ROS_MASTER_URI", ("http://127.0.0.1:" + std::to_string(port_)).c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    unsetenv("ROS_HOSTNAME");
    setenv("ROS_HOME", (tmp_ / "ros_home").c_str(), 1);
  }
  void TearDown() override { fs::remove_all(tmp_); }

  int run(const std::string& out, bool sil, const std::vector<std::string>& levels) {
    std::vector<std::string> argv = kRun;
    argv.insert(argv.end(), levels.begin(), levels.end());
    argv.insert(argv.end(), {"--out", (tmp_ / out).string()});
    if (sil) argv.insert(argv.end(), {"--sil", "ros1"});
    Child c(argv, (tmp_ / (out + ".log")).string());
    return c.wait(120s);
  }
  std::string log(const std::string& out) { return read_all(tmp_ / (out + ".log")); }

  // The two runs' outputs agree (wall time and real-time factor aside).
  void expect_same(const std::string& a_dir, const std::string& b_dir) {
    const std::string a = read_all(tmp_ / a_dir / "trajectories.csv"), b = read_all(tmp_ / b_dir / "trajectories.csv");
    EXPECT_GT(a.size(), 4u * 30u * 40u);  // 4 UAVs x 31 rows at 10 Hz.
    EXPECT_TRUE(a == b) << "trajectories.csv differ";
    // Both CSVs print 4 decimals; the summary's doubles are complete (17 digits) and catch the rest.
    EXPECT_TRUE(read_all(tmp_ / a_dir / "metrics.csv") == read_all(tmp_ / b_dir / "metrics.csv")) << "metrics.csv differ";
    const nlohmann::json sa = summary_without_timing(tmp_ / a_dir), sb = summary_without_timing(tmp_ / b_dir);
    EXPECT_EQ(sa, sb) << sa.dump(1) << "\n" << sb.dump(1);
    // The UAVs moved: runs that did nothing would match trivially.
    EXPECT_NE(a.substr(a.find('\n') + 1, 60), a.substr(a.rfind('\n', a.size() - 2) + 1, 60));
  }

  fs::path tmp_;
  int port_ = -1;
};

TEST_F(SilRun, Open4GivesTheInProcessResultsAndStopsItsRoscore) {
  ASSERT_EQ(run("in_process", false, kFull), 0) << log("in_process");
  ASSERT_EQ(run("sil", true, kFull), 0) << log("sil");
  expect_same("in_process", "sil");
  const nlohmann::json j = summary_without_timing(tmp_ / "sil");
  EXPECT_EQ(j["flight"], "full");
  EXPECT_GT(j["flight_stack"]["mpc_solves"].get<long>(), 0);  // The nodes' status came across.
  EXPECT_GT(j["flight_stack"]["estimator_rmse_m"].get<double>(), 0.0);  // And the estimates.
  // The launch file for other machines: one node per UAV.
  const std::string launch = read_all(tmp_ / "sil/sil.launch");
  for (int i = 0; i < 4; ++i) EXPECT_NE(launch.find("<group ns=\"uav" + std::to_string(i) + "\">"), std::string::npos);
  EXPECT_EQ(launch.find("uav4"), std::string::npos);
  // uvswarm started the roscore (none was reachable) and stopped it.
  EXPECT_FALSE(listening(port_));
}

TEST_F(SilRun, TheCompleteSystemWithUvImagesGivesTheInProcessResults) {
  ASSERT_EQ(run("in_process", false, kComplete), 0) << log("in_process");
  ASSERT_EQ(run("sil", true, kComplete), 0) << log("sil");
  expect_same("in_process", "sil");
  const nlohmann::json j = summary_without_timing(tmp_ / "sil");
  EXPECT_EQ(j["perception"]["neighbors"], "uvdar");
  EXPECT_GT(j["uvdar"]["frames"].get<long>(), 3 * 4 * 60 * 6);  // 3 cameras x 4 UAVs x 60 fps, 7 s.
  EXPECT_EQ(j["flight_stack"]["took_off"].get<int>(), 4);
}

TEST_F(SilRun, PointsAndLidarAgainstARunningRoscoreWhichStaysUp) {
  Child roscore({UVSWARM_ROSCORE, "-p", std::to_string(port_)}, (tmp_ / "roscore.log").string());
  for (int i = 0; i < 1500 && !listening(port_); ++i) std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(listening(port_)) << read_all(tmp_ / "roscore.log");
  ASSERT_EQ(run("in_process", false, kPointsLidar), 0) << log("in_process");
  ASSERT_EQ(run("sil", true, kPointsLidar), 0) << log("sil");
  expect_same("in_process", "sil");
  const nlohmann::json j = summary_without_timing(tmp_ / "sil");
  EXPECT_GT(j["lidar"]["scans"].get<long>(), 0);  // The scans crossed, and the nodes' counts came back.
  EXPECT_TRUE(listening(port_));
  EXPECT_FALSE(fs::exists(tmp_ / "sil/sil_logs/roscore.log"));
}

// During a run on a roscore uvswarm started, /clock is published and nobody takes it: the onboard
// nodes take their time from their frames, and /use_sim_time is set only once roscore's rosout is up
// (it reads it as it starts), so no process wakes for each tick's clock. Seen from the master
// (getSystemState, by XML-RPC) while the run goes.
TEST_F(SilRun, NoProcessTakesTheClockOnARoscoreItStarted) {
  std::vector<std::string> argv = kRun;
  argv.back() = "duration=3600";  // Cannot end while the master is asked twice (a 60 s run could, at 20x real time); stopped below.
  argv.insert(argv.end(), {"--set", "perception.neighbors.model=ideal", "--set", "perception.obstacles.model=known", "--set",
                           "flight.model=kinematic", "--out", (tmp_ / "clock").string(), "--sil", "ros1"});
  Child run(argv, (tmp_ / "clock.log").string());
  // "pub /clock ..." and "sub /clock ..." lines, from the master of the run.
  const std::string query = std::string("/usr/bin/python3 -c \"import xmlrpc.client as x; s = x.ServerProxy('http://127.0.0.1:") +
                            std::to_string(port_) +
                            "').getSystemState('/test')[2]; [print(k, t, ' '.join(n)) for k, l in (('pub', s[0]), ('sub', s[1])) "
                            "for t, n in l if t == '/clock']\" 2>/dev/null";
  std::string clock;
  const auto published = [&] {
    int status = 0;
    clock = uvswarm::ros1::test::output_of(query, status);
    return clock.find("pub /clock /uvswarm_sim") != std::string::npos;
  };
  ASSERT_TRUE(wait_for(published, 60s)) << clock << read_all(tmp_ / "clock.log");
  std::this_thread::sleep_for(500ms);  // Every node connected and stepping.
  ASSERT_TRUE(published());
  EXPECT_EQ(clock.find("sub /clock"), std::string::npos) << clock;
  run.stop();
}

// --- The node alone, against a roscore of the test's own. ---

class OnboardNode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = fs::temp_directory_path() / ("uvswarm_onboard_node_test_" + std::to_string(getpid()));
    fs::create_directories(tmp_);
    port_ = free_loopback_port();
    uri_ = "http://127.0.0.1:" + std::to_string(port_);
    setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    unsetenv("ROS_HOSTNAME");
    setenv("ROS_HOME", tmp_.c_str(), 1);
    roscore_ = new Child({UVSWARM_ROSCORE, "-p", std::to_string(port_)}, (tmp_ / "roscore.log").string());
    ros::init(std::map<std::string, std::string>{{"__master", uri_}, {"__ip", "127.0.0.1"}}, "uvswarm_onboard_node_test",
              ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
    for (int i = 0; i < 1500 && !ros::master::check(); ++i) std::this_thread::sleep_for(20ms);
    master_up_ = ros::master::check();
  }
  static void TearDownTestSuite() {
    if (ros::isInitialized()) ros::shutdown();
    delete roscore_;
    roscore_ = nullptr;
    fs::remove_all(tmp_);
  }

  void SetUp() override { ASSERT_TRUE(master_up_) << "roscore did not come up on " << uri_; }

  static fs::path tmp_;
  static int port_;
  static std::string uri_;
  static Child* roscore_;
  static bool master_up_;
};
fs::path OnboardNode::tmp_;
int OnboardNode::port_ = -1;
std::string OnboardNode::uri_;
Child* OnboardNode::roscore_ = nullptr;
bool OnboardNode::master_up_ = false;

// One node's topics as the test sees them: its frames out, its commands and one latched counter
// (under the node's private namespace) in.
struct NodeTopics {
  NodeTopics(ros::NodeHandle& nh, const std::string& ns, const std::string& counter_name) {
    frames = nh.advertise<ros1::SilFrame>(ns + "/sensor_frame", 10);
    commands_sub = nh.subscribe<ros1::SilCommand>(ns + "/command", 10, [this](const boost::shared_ptr<const ros1::SilCommand>& c) {
      std::lock_guard<std::mutex> lock(mutex);
      commands_.push_back(*c);
    });
    counter_sub = nh.subscribe<ros1::UInt64>(ns + "/onboard/" + counter_name, 5, [this](const boost::shared_ptr<const ros1::UInt64>& m) {
      std::lock_guard<std::mutex> lock(mutex);
      counter_ = static_cast<long>(m->data);
    });
  }
  bool connected() const { return frames.getNumSubscribers() > 0 && commands_sub.getNumPublishers() > 0; }
  std::vector<ros1::SilCommand> commands() {
    std::lock_guard<std::mutex> lock(mutex);
    return commands_;
  }
  long counter() {  // -1 until the first value.
    std::lock_guard<std::mutex> lock(mutex);
    return counter_;
  }

  ros::Publisher frames;
  ros::Subscriber commands_sub, counter_sub;
  std::mutex mutex;
  std::vector<ros1::SilCommand> commands_;
  long counter_ = -1;
};

TEST_F(OnboardNode, AnswersEachGoodFrameOnceAndDropsAndCountsBadOnes) {
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  NodeTopics topics(nh, "/uav2", "dropped_frames");
  ros::param::set("/uav2/onboard/scenario", std::string(UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml"));
  ros::param::set("/uav2/onboard/agent", 2);
  ros::param::set("/uav2/onboard/seed", std::string("1"));
  ros::param::set("/uav2/onboard/set", std::vector<std::string>{"perception.neighbors.model=ideal", "perception.obstacles.model=known"});
  ros::param::set("/uav2/onboard/flight/model", std::string("kinematic"));  // A scenario key as a parameter.
  Child node({UVSWARM_ONBOARD_NODE, "__ns:=/uav2", "__name:=onboard"}, (tmp_ / "node.log").string());
  ASSERT_TRUE(wait_for([&] { return topics.connected(); }, 15s)) << read_all(tmp_ / "node.log");
  ASSERT_TRUE(wait_for([&] { return topics.counter() == 0; }, 15s));
  const auto count = [&] { return topics.commands().size(); };
  const auto frame = [](long tick, double t_s) {
    agent::SensorFrame f;
    f.t_s = t_s;
    f.own.p_W = {1.0, 2.0, 5.0};
    f.own.yaw_rad = 0.3;
    f.obstacles_updated = f.neighbors_updated = true;
    ros1::SilFrame m;
    ros1::to_msg(f, tick, m);
    return m;
  };
  topics.frames.publish(frame(10, 0.10));
  ASSERT_TRUE(wait_for([&] { return count() == 1; }, 15s));
  topics.frames.publish(frame(9, 0.11));                                        // A tick that goes back.
  topics.frames.publish(frame(11, 0.05));                                       // A time that goes back.
  topics.frames.publish(frame(12, std::numeric_limits<double>::quiet_NaN()));  // A time that is not a number.
  topics.frames.publish(frame(13, 0.13));                                       // Good again.
  ASSERT_TRUE(wait_for([&] { return count() == 2; }, 15s));
  ASSERT_TRUE(wait_for([&] { return topics.counter() == 3; }, 15s)) << topics.counter();
  std::this_thread::sleep_for(200ms);  // Nothing else comes.
  const std::vector<ros1::SilCommand> commands = topics.commands();
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(commands[0].tick, 10u);
  EXPECT_EQ(commands[1].tick, 13u);
  EXPECT_NEAR(commands[1].header.stamp.toSec(), 0.13, 1e-9);
  EXPECT_EQ(commands[0].throttle.size(), 0u);  // Kinematic (~flight/model): no motors.
  for (const auto& c : commands) EXPECT_TRUE(std::isfinite(c.v_ref_W.x) && std::isfinite(c.yaw_ref_rad));
  EXPECT_TRUE(node.running());
}

TEST_F(OnboardNode, AnUnreadableUvImageIsCountedAsALostFrameAndTheTickIsAnswered) {
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  NodeTopics topics(nh, "/uav3", "dropped_images");
  ros::param::set("/uav3/onboard/scenario", std::string(UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml"));
  ros::param::set("/uav3/onboard/agent", 3);
  ros::param::set("/uav3/onboard/set", std::vector<std::string>{"perception.obstacles.model=known", "flight.model=kinematic"});
  Child node({UVSWARM_ONBOARD_NODE, "__ns:=/uav3", "__name:=onboard"}, (tmp_ / "node_uv.log").string());
  ASSERT_TRUE(wait_for([&] { return topics.connected(); }, 15s)) << read_all(tmp_ / "node_uv.log");
  ASSERT_TRUE(wait_for([&] { return topics.counter() == 0; }, 15s));
  std::vector<std::uint8_t> pixels(752 * 480, 20);
  const auto frame = [&](long tick, const char* encoding, std::size_t bytes) {
    agent::SensorFrame f;
    f.t_s = 0.01 * static_cast<double>(tick);
    f.own.p_W = {1.0, 2.0, 5.0};
    f.uv.resize(3);
    for (auto& u : f.uv) u = {true, f.t_s, {pixels.data(), 752, 480, 752}, {}};
    ros1::SilFrame m;
    ros1::to_msg(f, tick, m);
    m.uv[1].image.encoding = encoding;
    m.uv[1].image.data.resize(bytes);
    return m;
  };
  topics.frames.publish(frame(1, "mono8", pixels.size()));      // Good.
  topics.frames.publish(frame(2, "bgr8", pixels.size()));       // Another encoding.
  topics.frames.publish(frame(3, "mono8", pixels.size() - 1));  // A byte short.
  topics.frames.publish(frame(4, "mono8", pixels.size()));      // Good again.
  ASSERT_TRUE(wait_for([&] { return topics.commands().size() == 4 && topics.counter() == 2; }, 15s))
      << topics.counter() << "\n" << read_all(tmp_ / "node_uv.log");
  std::vector<std::uint64_t> ticks;
  for (const auto& c : topics.commands()) ticks.push_back(c.tick);
  EXPECT_EQ(ticks, (std::vector<std::uint64_t>{1, 2, 3, 4}));
  EXPECT_NE(read_all(tmp_ / "node_uv.log").find("UV camera 1's image has an encoding other than mono8"), std::string::npos);
  EXPECT_TRUE(node.running());
}

TEST_F(OnboardNode, ABadParameterIsOneLineAndExit2) {
  ros::param::set("/uav7/onboard/scenario", std::string(UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml"));
  ros::param::set("/uav7/onboard/agent", 7);  // open_4 has 4 UAVs.
  Child node({UVSWARM_ONBOARD_NODE, "__ns:=/uav7", "__name:=onboard"}, (tmp_ / "bad.log").string());
  EXPECT_EQ(node.wait(std::chrono::seconds(30)), 2);
  const std::string log = read_all(tmp_ / "bad.log");
  EXPECT_NE(log.find("uvswarm_onboard_node: ~agent: 7: the scenario has 4 UAVs"), std::string::npos) << log;
  // A scenario key as a parameter, with a bad value: named as the parameter.
  ros::param::set("/uav6/onboard/scenario", std::string(UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml"));
  ros::param::set("/uav6/onboard/agent", 1);
  ros::param::set("/uav6/onboard/swarm/model/max_speed", -1.0);
  Child keyed({UVSWARM_ONBOARD_NODE, "__ns:=/uav6", "__name:=onboard"}, (tmp_ / "bad_key.log").string());
  EXPECT_EQ(keyed.wait(std::chrono::seconds(30)), 2);
  const std::string key_log = read_all(tmp_ / "bad_key.log");
  EXPECT_NE(key_log.find("uvswarm_onboard_node: ~swarm/model/max_speed (-1): 'swarm.model.max_speed' must be > 0, got -1"),
            std::string::npos)
      << key_log;
}

// Under /use_sim_time the node takes its ROS time from its frames and subscribes no /clock (whose
// messages would wake two of its threads every tick): the master lists no /clock subscription of it,
// and the stamp of its throttled warning is the last good frame's time, not the 100 s on /clock.
TEST_F(OnboardNode, UnderSimTimeItsTimeIsItsFramesAndItTakesNoClock) {
  using Log = rosgraph_msgs::Log_<ros1::Allocator<void>>;
  using ClockMsg = rosgraph_msgs::Clock_<ros1::Allocator<void>>;
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ros::param::set("/use_sim_time", true);
  NodeTopics topics(nh, "/uav1", "dropped_frames");
  std::mutex mutex;
  std::vector<Log> warnings;
  ros::Subscriber rosout = nh.subscribe<Log>("/rosout", 100, [&](const boost::shared_ptr<const Log>& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m->name == "/uav1/onboard" && m->level == Log::WARN) warnings.push_back(*m);
  });
  ros::Publisher clock = nh.advertise<ClockMsg>("/clock", 1, /*latch=*/true);
  ClockMsg c;
  c.clock = ros::Time(100.0);
  clock.publish(c);
  ros::param::set("/uav1/onboard/scenario", std::string(UVSWARM_SOURCE_DIR "/scenarios/open_4.yaml"));
  ros::param::set("/uav1/onboard/agent", 1);
  ros::param::set("/uav1/onboard/set", std::vector<std::string>{"perception.neighbors.model=ideal", "perception.obstacles.model=known",
                                                                "flight.model=kinematic"});
  Child node({UVSWARM_ONBOARD_NODE, "__ns:=/uav1", "__name:=onboard"}, (tmp_ / "node_time.log").string());
  ASSERT_TRUE(wait_for([&] { return topics.connected() && topics.counter() == 0; }, 15s)) << read_all(tmp_ / "node_time.log");
  ros::param::set("/use_sim_time", false);  // The other tests' nodes: wall time, as before.
  // The master's subscriptions: /clock's subscribers are not the node.
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  ASSERT_TRUE(ros::master::execute("getSystemState", request, response, payload, true));
  bool node_takes_clock = false, listed = false;
  for (int k = 0; k < payload[1].size(); ++k) {
    const std::string topic = payload[1][k][0];
    for (int n = 0; n < payload[1][k][1].size(); ++n) {
      const std::string who = payload[1][k][1][n];
      if (who != "/uav1/onboard") continue;
      listed = listed || topic == "/uav1/sensor_frame";
      node_takes_clock = node_takes_clock || topic == "/clock";
    }
  }
  EXPECT_TRUE(listed);  // The listing does show the node's subscriptions.
  EXPECT_FALSE(node_takes_clock);
  const auto frame = [](long tick, double t_s) {
    agent::SensorFrame f;
    f.t_s = t_s;
    f.own.p_W = {1.0, 2.0, 5.0};
    ros1::SilFrame m;
    ros1::to_msg(f, tick, m);
    return m;
  };
  topics.frames.publish(frame(200, 2.0));  // Good: the node's time is now 2 s.
  ASSERT_TRUE(wait_for([&] { return topics.commands().size() == 1; }, 15s));
  topics.frames.publish(frame(150, 2.5));  // A tick that goes back: dropped, with a warning.
  ASSERT_TRUE(wait_for([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return !warnings.empty();
  }, 15s)) << read_all(tmp_ / "node_time.log");
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(warnings.front().header.stamp, ros::Time(2.0));
  EXPECT_NE(warnings.front().msg.find("dropped the frame of tick 150"), std::string::npos) << warnings.front().msg;
  EXPECT_TRUE(node.running());
}

}  // namespace
