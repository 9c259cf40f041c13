#include "bag_recorder.hpp"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <stdexcept>

#include "ros_messages.hpp"
#include "swarm_markers.hpp"

namespace uvswarm::ros1 {

namespace {

using TFMessage = tf2_msgs::TFMessage_<Allocator<void>>;
using Transform = geometry_msgs::TransformStamped_<Allocator<void>>;

// A bag's record time must be >= ros::TIME_MIN (t = 0 is not).
ros::Time bag_time(double t_s) { return std::max(ros::Time(t_s), ros::TIME_MIN); }

// R_WB = Rz(yaw) R_HB.
geometry::Mat3 attitude_WB(double yaw_rad, const geometry::Mat3& R_HB) {
  return Eigen::AngleAxisd(yaw_rad, geometry::Vec3::UnitZ()).toRotationMatrix() * R_HB;
}

template <class Q>
void put_quaternion(const geometry::Mat3& R, Q& q) {
  const Eigen::Quaterniond e(R);
  q.x = e.x(), q.y = e.y(), q.z = e.z(), q.w = e.w();
}

void fill_odometry(double t_s, const std::string& child, const geometry::Vec3& p_W, const geometry::Vec3& v_W,
                   const geometry::Mat3& R_WB, Odometry& m) {
  m.header.stamp = ros::Time(t_s);
  m.header.frame_id = "world";
  m.child_frame_id = child;
  m.pose.pose.position.x = p_W.x(), m.pose.pose.position.y = p_W.y(), m.pose.pose.position.z = p_W.z();
  put_quaternion(R_WB, m.pose.pose.orientation);
  const geometry::Vec3 v_B = R_WB.transpose() * v_W;  // REP 105: the twist in the child frame.
  m.twist.twist.linear.x = v_B.x(), m.twist.twist.linear.y = v_B.y(), m.twist.twist.linear.z = v_B.z();
}

}  // namespace

struct BagRecorder::Impl {
  std::string path;
  rosbag::Bag bag;
  bool open = false;
  TFMessage tf;
  Odometry odom;
  PoseArray neighbors;
  MarkerArray markers;
};

BagRecorder::BagRecorder(const std::string& path, const sim::Scenario& sc) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot create the bag: " + e.what());
  }
  impl_->open = true;
  impl_->tf.transforms.resize(static_cast<std::size_t>(sc.swarm.count));
}

BagRecorder::~BagRecorder() {
  if (!impl_->open) return;
  try {
    impl_->bag.close();
  } catch (...) {  // Failing anyway: the file goes.
  }
  std::error_code ec;
  std::filesystem::remove(impl_->path, ec);
}

void BagRecorder::on_trajectory(const sim::SimState& s) {
  const ros::Time t = bag_time(s.t_s);
  for (std::size_t i = 0; i < s.p_W.size(); ++i) {
    const std::string child = "uav" + std::to_string(i) + "/fcu";
    const geometry::Mat3 R_WB = attitude_WB(s.yaw_rad[i], s.R_HB[i]);
    Transform& tr = impl_->tf.transforms[i];
    tr.header.stamp = ros::Time(s.t_s);
    tr.header.frame_id = "world";
    tr.child_frame_id = child;
    tr.transform.translation.x = s.p_W[i].x(), tr.transform.translation.y = s.p_W[i].y(), tr.transform.translation.z = s.p_W[i].z();
    put_quaternion(R_WB, tr.transform.rotation);
    fill_odometry(s.t_s, child, s.p_W[i], s.v_W[i], R_WB, impl_->odom);
    impl_->bag.write("/uav" + std::to_string(i) + "/odometry/true", t, impl_->odom);
  }
  impl_->bag.write("/tf", t, impl_->tf);
}

void BagRecorder::on_sample(const sim::Simulator& sim) {
  const sim::SimState& s = sim.state();
  const ros::Time t = bag_time(s.t_s);
  for (std::size_t i = 0; i < s.p_W.size(); ++i) {
    const agent::Onboard& onboard = sim.onboard(static_cast<int>(i));
    const agent::OwnState& own = onboard.own();
    const std::string ns = "/uav" + std::to_string(i);
    fill_odometry(s.t_s, "uav" + std::to_string(i) + "/fcu", own.p_W, own.v_W, attitude_WB(own.yaw_rad, own.R_HB), impl_->odom);
    impl_->bag.write(ns + "/odometry/estimated", t, impl_->odom);
    // What its model used at its last step: the neighbors (as uvdar_core's tracks) and the markers.
    neighbor_poses(onboard, "uav" + std::to_string(i) + "/fcu", ros::Time(s.t_s), impl_->neighbors);
    impl_->bag.write(ns + "/uvswarm/neighbors", t, impl_->neighbors);
    swarm_markers(onboard, "world", ros::Time(s.t_s), impl_->markers);
    impl_->bag.write(ns + "/uvswarm/markers", t, impl_->markers);
  }
}

void BagRecorder::close() {
  if (!impl_->open) return;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw std::runtime_error(impl_->path + ": cannot write the bag: " + e.what());
  }
  impl_->open = false;
}

}  // namespace uvswarm::ros1
