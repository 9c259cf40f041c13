// What one UAV's swarm model saw and did at its last step, for RViz: the uvswarm_swarm_node
// publishes it live and `uvswarm run --rosbag` records it (docs/ros.md). Conversion only.
#pragma once

#include <string>

#include "ros_messages.hpp"
#include "uvswarm/agent/onboard.hpp"

namespace uvswarm::ros1 {

/// Marker namespaces, one per kind (RViz lists them; config/rviz/uvswarm.rviz shows them all).
inline constexpr const char* kMarkerNamespaces[] = {"neighbors", "neighbor_ids", "particles", "obstacles", "forces"};

/// `out` = a DELETEALL, then in `frame_id` (the odometry frame W), stamped `stamp`:
///   neighbors     SPHERE_LIST at the model's neighbors (blue), 0.5 m
///   neighbor_ids  TEXT_VIEW_FACING above each: the ID it was perceived under
///   particles     SPHERE_LIST at the obstacles' virtual particles (red), 0.2 m
///   obstacles     a CYLINDER per perceived circle (2 m tall, at the UAV's height), a LINE_LIST of
///                 4 m across each perceived line's nearest point (grey)
///   forces        ARROWs from the UAV: the Boids force f_b (green), the navigation force f_n
///                 (orange), both in m, and the swarming velocity v_i over one model period (white)
/// Each position is the own estimate's p_W + Rz(yaw) x_H (the model's frame H). Marker ids are
/// stable per namespace, so RViz replaces rather than accumulates.
void swarm_markers(const agent::Onboard& onboard, const std::string& frame_id, const ros::Time& stamp, MarkerArray& out);

/// The model's neighbors as uvdar_core's tracks: one pose per neighbor, id = its perceived ID, in
/// the body frame B named `body_frame` (p_B = R_HB^T x_H with the own tilt), orientation identity,
/// covariance unknown (zero position block, 1e6 on the rotation diagonal: the direct-localization
/// tracks carry none).
void neighbor_poses(const agent::Onboard& onboard, const std::string& body_frame, const ros::Time& stamp, PoseArray& out);

/// R_WB = Rz(yaw) R_HB.
geometry::Mat3 attitude_WB(double yaw_rad, const geometry::Mat3& R_HB);

/// An odometry at t_s: pose (p_W, R_WB) in `world`, the twist in `child` (REP 105: v_B = R_WB^T v_W),
/// no covariance.
void fill_odometry(double t_s, const std::string& child, const geometry::Vec3& p_W, const geometry::Vec3& v_W,
                   const geometry::Mat3& R_WB, Odometry& out);

/// What agent `agent` used at its step at t_s, as `uvswarm run --rosbag` records it: its own state
/// (estimated odometry, child uavN/fcu), its model's neighbors (neighbor_poses, in uavN/fcu) and
/// markers (swarm_markers, in world), all stamped t_s. In process (the recorder) and in the SIL
/// node alike, so a bag under SIL holds the same bytes.
void agent_report(const agent::Onboard& onboard, int agent, double t_s, SilReport& out);

}  // namespace uvswarm::ros1
