// `uvswarm run --rosbag FILE.bag` (docs/ros.md): a run recorded as a ROS 1 bag, written directly with
// rosbag's storage library (no roscore), for `rosbag play` into RViz. No ROS header here: the CLI
// includes this, and links uvswarm_rosbag only when UVSWARM_ROS is on.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "uvswarm/sim/simulator.hpp"

namespace uvswarm::ros1 {

/// At every trajectory sample (output.trajectory_rate), stamped with the simulated time:
///   /tf                         tf2_msgs/TFMessage: world -> uavN/fcu, the truth, every UAV
///   /uavN/odometry/true         nav_msgs/Odometry: the truth (pose in world, twist in uavN/fcu)
///   /uavN/odometry/estimated    nav_msgs/Odometry: the agent's own state (the estimator's at full
///                               flight; the ideal odometry at the kinematic level), same frames
///   /uavN/uvswarm/neighbors     mrs_msgs/PoseWithCovarianceArrayStamped: the neighbors its model used
///                               at its last step, id = perceived ID, in uavN/fcu (swarm_markers.hpp)
///   /uavN/uvswarm/markers       visualization_msgs/MarkerArray: neighbors, virtual particles,
///                               perceived obstacles, forces, in world (as uvswarm_swarm_node's)
/// Under --sil ros1 the agents are in their nodes and the simulator calls no on_sample: the SIL
/// link asks each node for its report at sampled_tick() and hands them to on_reports (the same
/// messages, made by the same code: swarm_markers.hpp's agent_report).
class BagRecorder : public sim::RunObserver {
 public:
  /// Creates `path`; throws std::runtime_error when it cannot.
  BagRecorder(const std::string& path, const sim::Scenario& scenario);
  /// Without close(): the file is removed (a failed run leaves no bag).
  ~BagRecorder() override;
  void on_trajectory(const sim::SimState& s) override;
  void on_sample(const sim::Simulator& sim) override;
  /// The tick of the last on_trajectory (-1: none yet).
  long sampled_tick() const;
  /// Every agent's report (ros1::SilReport, in agent order) of the sample at t_s, written as
  /// on_sample writes them. Instantiated for ros1::SilReport only (this header stays ROS-free).
  template <class Report>
  void on_reports(double t_s, const std::vector<Report>& reports);
  /// Finishes the bag; throws std::runtime_error on failure.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uvswarm::ros1
