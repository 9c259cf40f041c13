// uvswarm_swarm_node: the swarming part of one UAV's onboard software as a ROS 1 node beside the
// MRS UAV system (docs/ros.md). agent::Onboard at the kinematic level (own state, neighbor tracks,
// the laser's obstacles, the mission, the swarm model, command shaping); the UAV's own control
// manager flies the velocity. Conversion and timing only.
//
//   in:  odometry                             nav_msgs/Odometry: the own state (pose in W, twist in the child frame)
//        uvdar/filteredPoses                  mrs_msgs/PoseWithCovarianceArrayStamped: tracked neighbors in W
//                                             (frame_id the odometry's) or B (any other frame_id)
//        scan                                 sensor_msgs/LaserScan: the 2D laser (its frame L = B)
//        goal                                 mrs_msgs/ReferenceStamped: a new goal in W (replaces the goals)
//   out: control_manager/velocity_reference   mrs_msgs/VelocityReferenceStamped: the swarming velocity in W
//        ~markers                             visualization_msgs/MarkerArray: neighbors, particles, obstacles, forces
//        ~dropped_messages                    std_msgs/UInt64 (latched): input messages dropped as bad
//
// Timing: every odometry message is one step of the onboard loop at its stamp, with the neighbors
// and the scan that came since the previous one; the model runs at its rate (swarm/model/rate) of
// stamp time and each run publishes one velocity reference and the markers. No wall clock.
// Configuration: the scenario keys as private parameters (`~swarm/goal_radius`,
// `~swarm/model/max_speed`, `~perception/obstacles/lidar/body_fixed`, ...), resolved by the
// scenario loader on top of `~scenario` (a file; default: a one-UAV scenario), agent `~agent`.
#include <ros/ros.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "node_main.hpp"
#include "ros_messages.hpp"
#include "scenario_params.hpp"
#include "swarm_markers.hpp"
#include "uvswarm/agent/onboard.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/sim/simulator.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace {

using namespace uvswarm;
using geometry::Mat3;
using geometry::Vec3;

// The scenario keys the node reads from its private parameters (the rest of a scenario is the
// simulator's), and the levels it runs: tracks in, a laser, a control manager that flies.
constexpr const char* kScenarioSections[] = {"dt", "swarm", "perception"};
const std::vector<std::pair<std::string, std::string>> kLevels = {
    {"perception.neighbors.model", "ideal"}, {"perception.obstacles.model", "lidar"}, {"flight.model", "kinematic"}};


struct NodeConfig {
  agent::AgentConfig agent;      // The onboard stages' configuration (kinematic level, lidar).
  std::string frame_id;          // ~frame_id: the odometry's frame W (empty: the first message's).
  bool twist_in_child_frame = true;  // ~twist_in_child_frame: nav_msgs' convention (false: in W).
};

NodeConfig read_config(const ros::NodeHandle& pnh) {
  NodeConfig c;
  std::string path;
  int index = 0;
  pnh.getParam("scenario", path);
  pnh.getParam("agent", index);
  pnh.getParam("frame_id", c.frame_id);
  pnh.getParam("twist_in_child_frame", c.twist_in_child_frame);
  std::vector<std::string> sets = ros1::scenario_sets(pnh, kScenarioSections);
  for (const auto& [key, level] : kLevels)
    for (const std::string& s : sets)
      if (s.rfind(key + "=", 0) == 0 && s != key + "=" + level)
        throw world::InputError("~" + ros1::slashed(key) + ": the swarm node runs " + key + "=" + level + " (its inputs are tracks, a laser scan and odometry)");
  for (const auto& [key, level] : kLevels) sets.push_back(key + "=" + level);
  sim::Scenario sc;
  try {
    if (!path.empty()) {
      sc = sim::load_scenario(path, sets);
    } else {
      YAML::Node root = YAML::Load("{name: uvswarm_swarm_node, swarm: {count: 1}}");
      auto source = std::make_shared<world::YamlSource>();
      source->file = "(the node's parameters)";
      for (const std::string& s : sets) world::apply_override(root, s, *source);
      sc = sim::load_scenario(root, source);
    }
  } catch (const world::InputError& e) {
    throw ros1::as_parameter_error(e);
  }
  if (index < 0 || index >= sc.swarm.count)
    throw world::InputError("~agent: " + std::to_string(index) + ": the scenario has " + std::to_string(sc.swarm.count) + " UAVs");
  for (const std::string& w : sc.warnings) ROS_WARN("uvswarm_swarm_node: %s", w.c_str());
  c.agent = sim::agent_config(sc, index);
  // A laser on a real airframe tilts with it: the extraction levels the scan with the own attitude
  // (odometry) when perception.obstacles.lidar.body_fixed says so, as in the simulator's full level.
  c.agent.obstacles.lidar_body_fixed = sc.obstacles.lidar.body_fixed;
  return c;
}

class SwarmNode {
 public:
  SwarmNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, NodeConfig config)
      : frame_id_(config.frame_id), twist_in_child_frame_(config.twist_in_child_frame), onboard_(std::move(config.agent)) {
    velocity_pub_ = nh.advertise<ros1::VelocityReference>("control_manager/velocity_reference", 10);
    markers_pub_ = pnh.advertise<ros1::MarkerArray>("markers", 5);
    dropped_pub_ = pnh.advertise<ros1::UInt64>("dropped_messages", 1, /*latch=*/true);
    publish_dropped();
    frame_.neighbors.reserve(32);
    odom_sub_ = nh.subscribe<ros1::Odometry>("odometry", 20, [this](const boost::shared_ptr<const ros1::Odometry>& m) { on_odometry(*m); });
    poses_sub_ = nh.subscribe<ros1::PoseArray>("uvdar/filteredPoses", 10, [this](const boost::shared_ptr<const ros1::PoseArray>& m) { on_poses(*m); });
    scan_sub_ = nh.subscribe<ros1::LaserScan>("scan", 5, [this](const boost::shared_ptr<const ros1::LaserScan>& m) { on_scan(*m); });
    goal_sub_ = nh.subscribe<ros1::Reference>("goal", 5, [this](const boost::shared_ptr<const ros1::Reference>& m) { on_goal(*m); });
    ROS_INFO("uvswarm_swarm_node: %zu goals, model at %.1f Hz, v_m %.2f m/s, odometry frame %s", onboard_.config().mission.goals_W.size(),
             onboard_.config().model.rate_hz, onboard_.config().model.max_speed_mps, frame_id_.empty() ? "(the first message's)" : frame_id_.c_str());
  }

 private:
  // One dropped message: a log line (throttled), the counter.
  void drop(const char* what, double t_s, const std::string& why) {
    ++dropped_;
    ROS_WARN_THROTTLE(1.0, "uvswarm_swarm_node: dropped %s stamped %.3f s: %s (%llu dropped so far)", what, t_s, why.c_str(),
                      static_cast<unsigned long long>(dropped_));
    publish_dropped();
  }

  // The own state of one odometry message, or why it cannot be used.
  std::optional<std::string> own_of(const ros1::Odometry& m, agent::OwnState& own) const {
    const auto& p = m.pose.pose.position;
    const auto& q = m.pose.pose.orientation;
    const auto& v = m.twist.twist.linear;
    const Eigen::Quaterniond e(q.w, q.x, q.y, q.z);
    if (!std::isfinite(p.x + p.y + p.z + v.x + v.y + v.z) || !std::isfinite(e.norm()) || e.norm() < 0.5)
      return "a position, velocity or orientation that is not finite (or a zero quaternion)";
    const Mat3 R_WB = e.normalized().toRotationMatrix();
    own.p_W = {p.x, p.y, p.z};
    own.yaw_rad = std::atan2(R_WB(1, 0), R_WB(0, 0));
    own.R_HB = geometry::yaw_matrix(own.yaw_rad).transpose() * R_WB;
    own.v_W = twist_in_child_frame_ ? Vec3(R_WB * Vec3(v.x, v.y, v.z)) : Vec3(v.x, v.y, v.z);
    return std::nullopt;
  }

  // One step of the onboard loop per odometry message.
  void on_odometry(const ros1::Odometry& m) {
    const double t_s = m.header.stamp.toSec();
    const std::string frame(m.header.frame_id.c_str());
    if (!frame_id_.empty() && frame != frame_id_)
      return drop("an odometry message", t_s, "frame '" + frame + "', the odometry's frame is '" + frame_id_ + "'");
    if (t_s <= last_odom_t_s_) return drop("an odometry message", t_s, "a stamp not after the previous one's");
    agent::OwnState own;
    if (const auto why = own_of(m, own)) return drop("an odometry message", t_s, *why);
    if (frame_id_.empty()) {
      frame_id_ = frame;
      ROS_INFO("uvswarm_swarm_node: the odometry's frame is '%s'", frame_id_.c_str());
    }
    last_odom_t_s_ = t_s;
    last_R_HB_ = own.R_HB;
    history_.push_back({t_s, own.p_W, own.yaw_rad});
    while (history_.front().t_s < t_s - kHistory_s) history_.pop_front();
    frame_.t_s = t_s;
    frame_.own = own;
    const double model_t_s = onboard_.trace().t_s;
    const agent::Command& c = onboard_.step(frame_);
    frame_.clear_outputs();
    if (onboard_.trace().t_s == model_t_s) return;  // The model did not run at this step.
    // The swarming velocity to the control manager, in the odometry's frame, the heading held.
    ros1::VelocityReference ref;
    ref.header.stamp = m.header.stamp;
    ref.header.frame_id = frame_id_;
    ref.reference.velocity.x = c.v_ref_W.x(), ref.reference.velocity.y = c.v_ref_W.y(), ref.reference.velocity.z = c.v_ref_W.z();
    ref.reference.heading = c.yaw_ref_rad;
    ref.reference.use_heading = true;
    velocity_pub_.publish(ref);
    ros1::swarm_markers(onboard_, frame_id_, m.header.stamp, markers_);
    markers_pub_.publish(markers_);
  }

  // Tracks in B (any frame but the odometry's: uvswarm_uvdar_node without odometry), taken to H
  // with the latest own tilt; or in W (the odometry's frame: uvdar_core's, uvswarm_uvdar_node's
  // with odometry), taken to H relative to the own pose at their stamp as the onboard loop will
  // place them back (agent::OwnStateStage::own_at: the latest at or before it). Placed at their
  // stamp onboard.
  void on_poses(const ros1::PoseArray& m) {
    const double t_s = m.header.stamp.toSec();
    if (t_s <= last_poses_t_s_) return drop("a neighbor message", t_s, "a stamp not after the previous one's");
    for (const auto& p : m.poses) {
      if (!std::isfinite(p.pose.position.x + p.pose.position.y + p.pose.position.z))
        return drop("a neighbor message", t_s, "neighbor " + std::to_string(p.id) + "'s position is not finite");
      if (p.id > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
        return drop("a neighbor message", t_s, "an id beyond " + std::to_string(std::numeric_limits<int>::max()));
    }
    const bool in_W = !frame_id_.empty() && std::string(m.header.frame_id.c_str()) == frame_id_;
    const OwnPose* own = nullptr;
    if (in_W) {
      for (auto it = history_.rbegin(); it != history_.rend() && !own; ++it)
        if (it->t_s <= t_s + 1e-9) own = &*it;
      if (!own) own = &history_.front();  // Older than the history: its oldest, as own_at.
    }
    last_poses_t_s_ = t_s;
    frame_.neighbors_updated = true;
    frame_.neighbors.clear();
    for (const auto& p : m.poses) {
      const Vec3 x(p.pose.position.x, p.pose.position.y, p.pose.position.z);
      const Vec3 p_H = in_W ? Vec3(geometry::yaw_matrix(own->yaw_rad).transpose() * (x - own->p_W)) : Vec3(last_R_HB_ * x);
      frame_.neighbors.push_back({static_cast<int>(p.id), p_H, t_s});
    }
  }

  // The laser's revolution, in the extraction's convention (increasing azimuth).
  void on_scan(const ros1::LaserScan& m) {
    const double t_s = m.header.stamp.toSec();
    const char* what = "a laser scan";
    if (t_s <= last_scan_t_s_) return drop(what, t_s, "a stamp not after the previous one's");
    if (m.ranges.empty()) return drop(what, t_s, "no ranges");
    if (!std::isfinite(m.angle_min) || !std::isfinite(m.angle_increment) || m.angle_increment == 0.0f)
      return drop(what, t_s, "angle_min or angle_increment not finite, or a zero increment");
    if (!std::isfinite(m.range_min) || !std::isfinite(m.range_max) || !(m.range_max > m.range_min))
      return drop(what, t_s, "range_min and range_max not finite, or range_max <= range_min");
    bool any = false;
    for (float r : m.ranges) any = any || !std::isnan(r);
    if (!any) return drop(what, t_s, "every range is NaN (no measurement)");
    last_scan_t_s_ = t_s;
    lidar::LaserScan& s = frame_.scan;
    s.fresh = true;
    s.t_s = t_s;
    s.range_min_m = m.range_min;
    s.range_max_m = m.range_max;
    s.ranges_m.assign(m.ranges.begin(), m.ranges.end());
    s.angle_min_rad = m.angle_min;
    s.angle_increment_rad = m.angle_increment;
    if (m.angle_increment < 0.0f) {  // A clockwise scanner: the same beams, the other way round.
      s.angle_min_rad = m.angle_min + static_cast<double>(m.angle_increment) * static_cast<double>(m.ranges.size() - 1);
      s.angle_increment_rad = -s.angle_increment_rad;
      std::reverse(s.ranges_m.begin(), s.ranges_m.end());
    }
  }

  // A new goal in the odometry's frame: the mission restarts at it.
  void on_goal(const ros1::Reference& m) {
    const double t_s = m.header.stamp.toSec();
    const std::string frame(m.header.frame_id.c_str());
    const auto& p = m.reference.position;
    if (!frame.empty() && frame != frame_id_)
      return drop("a goal", t_s, "frame '" + frame + "', the odometry's frame is '" + (frame_id_.empty() ? "(none yet)" : frame_id_) + "'");
    if (!std::isfinite(p.x + p.y + p.z)) return drop("a goal", t_s, "a position that is not finite");
    onboard_.set_goals({Vec3(p.x, p.y, p.z)});
    ROS_INFO("uvswarm_swarm_node: goal (%.2f, %.2f, %.2f) m in %s", p.x, p.y, p.z, frame_id_.c_str());
  }

  void publish_dropped() {
    ros1::UInt64 msg;
    msg.data = dropped_;
    dropped_pub_.publish(msg);
  }

  std::string frame_id_;
  bool twist_in_child_frame_;
  agent::Onboard onboard_;
  agent::SensorFrame frame_;            // The next step's input: what came since the last odometry.
  Mat3 last_R_HB_ = Mat3::Identity();   // The latest own tilt (for the tracks' B -> H).
  struct OwnPose {
    double t_s;    // the odometry's stamp, s
    Vec3 p_W;      // m
    double yaw_rad;
  };
  static constexpr double kHistory_s = 2.0;  // Own poses kept for tracks in W (their stamps lag), s.
  std::deque<OwnPose> history_;              // The accepted odometry's, oldest first.
  double last_odom_t_s_ = -1e300, last_poses_t_s_ = -1e300, last_scan_t_s_ = -1e300;  // Latest accepted stamps, s.
  std::uint64_t dropped_ = 0;
  ros1::MarkerArray markers_;
  ros::Publisher velocity_pub_, markers_pub_, dropped_pub_;
  ros::Subscriber odom_sub_, poses_sub_, scan_sub_, goal_sub_;
};

}  // namespace

int main(int argc, char** argv) {
  return uvswarm::ros1::node_main(argc, argv, "uvswarm_swarm_node", [](ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    SwarmNode node(nh, pnh, read_config(pnh));
    ros::spin();
  });
}
