#include "bag_recorder.hpp"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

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

}  // namespace

struct BagRecorder::Impl {
  std::string path;
  rosbag::Bag bag;
  bool open = false;
  TFMessage tf;
  Odometry odom;
  SilReport report;
  long sampled_tick = -1;
  // An agent's report, written at the sample's time.
  void write(int agent, double t_s, const SilReport& r) {
    const std::string ns = "/uav" + std::to_string(agent);
    const ros::Time t = bag_time(t_s);
    bag.write(ns + "/odometry/estimated", t, r.estimated);
    bag.write(ns + "/uvswarm/neighbors", t, r.neighbors);
    bag.write(ns + "/uvswarm/markers", t, r.markers);
  }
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
  impl_->sampled_tick = s.tick;
  const ros::Time t = bag_time(s.t_s);
  for (std::size_t i = 0; i < s.p_W.size(); ++i) {
    const std::string child = "uav" + std::to_string(i) + "/fcu";
    const geometry::Mat3 R_WB = attitude_WB(s.yaw_rad[i], s.R_HB[i]);
    Transform& tr = impl_->tf.transforms[i];
    tr.header.stamp = ros::Time(s.t_s);
    tr.header.frame_id = "world";
    tr.child_frame_id = child;
    tr.transform.translation.x = s.p_W[i].x(), tr.transform.translation.y = s.p_W[i].y(), tr.transform.translation.z = s.p_W[i].z();
    fill_odometry(s.t_s, child, s.p_W[i], s.v_W[i], R_WB, impl_->odom);
    tr.transform.rotation = impl_->odom.pose.pose.orientation;
    impl_->bag.write("/uav" + std::to_string(i) + "/odometry/true", t, impl_->odom);
  }
  impl_->bag.write("/tf", t, impl_->tf);
}

void BagRecorder::on_sample(const sim::Simulator& sim) {
  const sim::SimState& s = sim.state();
  for (int i = 0; i < static_cast<int>(s.p_W.size()); ++i) {
    agent_report(sim.onboard(i), i, s.t_s, impl_->report);
    impl_->write(i, s.t_s, impl_->report);
  }
}

long BagRecorder::sampled_tick() const { return impl_->sampled_tick; }

template <class Report>
void BagRecorder::on_reports(double t_s, const std::vector<Report>& reports) {
  for (std::size_t i = 0; i < reports.size(); ++i) impl_->write(static_cast<int>(i), t_s, reports[i]);
}
template void BagRecorder::on_reports<SilReport>(double, const std::vector<SilReport>&);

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
