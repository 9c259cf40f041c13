// Software-in-the-loop over ROS 1: agent::SensorFrame and agent::Command (with the agent's
// sim::AgentStatus) to and from uvswarm_msgs/SensorFrame and uvswarm_msgs/Command. Every double is a
// float64 and every matrix its 9 entries, so a round trip is bit-exact (tests/ros/sil_test.cpp).
// At the uvdar level a fresh camera frame carries its image as a sensor_msgs/Image (mono8).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "ros_messages.hpp"
#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/sim/simulator.hpp"

namespace uvswarm::ros1 {

template <class M>
void put(const geometry::Vec3& v, M& m) {
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
}
template <class M>
geometry::Vec3 get(const M& m) {
  return {m.x, m.y, m.z};
}
template <class A>
void put(const geometry::Mat3& R, A& a) {  // Row-major.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[static_cast<std::size_t>(3 * r + c)] = R(r, c);
}
template <class A>
geometry::Mat3 get_mat3(const A& a) {
  geometry::Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = a[static_cast<std::size_t>(3 * r + c)];
  return R;
}

/// A header stamp for a time (for tools only: the exact time is the float64 beside it). ros::Time
/// throws outside [0, 2^32) s: such a time (or a NaN) is stamped 0.
inline ros::Time stamp_of(double t_s) { return std::isfinite(t_s) && t_s >= 0.0 && t_s < 4.0e9 ? ros::Time(t_s) : ros::Time(0); }

/// A fresh UV frame's image (the uvdar level) into `img`, row by row (the view may have a stride);
/// otherwise an empty image: only fresh frames are read.
template <class I>
void put_image(const agent::UvFrame& f, std::size_t camera, I& img) {
  const uvdar::ImageView& v = f.image;
  if (!f.fresh || v.data == nullptr || v.width_px <= 0 || v.height_px <= 0) {
    img.height = img.width = img.step = 0;
    img.encoding.clear();
    img.data.clear();
    return;
  }
  img.header.stamp = stamp_of(f.t_s);
  img.header.frame_id = "uv" + std::to_string(camera);
  img.height = static_cast<std::uint32_t>(v.height_px);
  img.width = static_cast<std::uint32_t>(v.width_px);
  img.encoding = "mono8";
  img.is_bigendian = 0;
  img.step = img.width;
  img.data.resize(static_cast<std::size_t>(v.width_px) * static_cast<std::size_t>(v.height_px));
  for (int r = 0; r < v.height_px; ++r)
    std::memcpy(img.data.data() + static_cast<std::size_t>(r) * img.step,
                v.data + static_cast<std::ptrdiff_t>(r) * v.stride_bytes, img.width);
}

/// Why an image the node received cannot be read as the UV frame (nullptr: it can, or it is empty).
template <class I>
const char* image_problem(const I& img) {
  if (img.data.empty() && img.width == 0 && img.height == 0) return nullptr;
  if (img.encoding != "mono8" && img.encoding != "8UC1") return "an encoding other than mono8";
  if (img.width == 0 || img.height == 0 || img.width > 65535 || img.height > 65535 || img.step < img.width)
    return "a width, height or step that do not fit";
  if (img.data.size() < static_cast<std::size_t>(img.step) * img.height) return "fewer bytes than step x height";
  return nullptr;
}

/// The simulator's side: agent i's frame of `tick` into `m` (its containers keep their capacity).
inline void to_msg(const agent::SensorFrame& f, long tick, SilFrame& m) {
  m.header.stamp = stamp_of(f.t_s);
  m.header.frame_id = "world";
  m.tick = static_cast<std::uint64_t>(tick);
  m.t_s = f.t_s;
  put(f.own.p_W, m.own_p_W);
  put(f.own.v_W, m.own_v_W);
  m.own_yaw_rad = f.own.yaw_rad;
  put(f.own.R_HB, m.own_R_HB);
  m.neighbors_updated = f.neighbors_updated;
  m.neighbors.resize(f.neighbors.size());
  for (std::size_t k = 0; k < f.neighbors.size(); ++k) {
    m.neighbors[k].id = f.neighbors[k].id;
    put(f.neighbors[k].p_H, m.neighbors[k].p_H);
    m.neighbors[k].t_s = f.neighbors[k].t_s;
  }
  m.obstacles_updated = f.obstacles_updated;
  m.circles.resize(f.circles.size());
  for (std::size_t k = 0; k < f.circles.size(); ++k) {
    put(f.circles[k].c_H, m.circles[k].c_H);
    m.circles[k].radius_m = f.circles[k].radius_m;
  }
  m.lines.resize(f.lines.size());
  for (std::size_t k = 0; k < f.lines.size(); ++k) {
    put(f.lines[k].n_H, m.lines[k].n_H);
    put(f.lines[k].p_nearest_H, m.lines[k].p_nearest_H);
  }
  m.uv.resize(f.uv.size());
  for (std::size_t c = 0; c < f.uv.size(); ++c) {
    m.uv[c].fresh = f.uv[c].fresh;
    m.uv[c].t_s = f.uv[c].t_s;
    put_image(f.uv[c], c, m.uv[c].image);
    m.uv[c].points.resize(f.uv[c].points.size());
    for (std::size_t k = 0; k < f.uv[c].points.size(); ++k) {
      const uvdar::Point& p = f.uv[c].points[k];
      auto& q = m.uv[c].points[k];
      q.x_px = p.x_px, q.y_px = p.y_px, q.peak = p.peak, q.sum = p.sum;
    }
  }
  const lidar::LaserScan& s = f.scan;
  m.scan.fresh = s.fresh;
  m.scan.t_s = s.t_s;
  m.scan.angle_min_rad = s.angle_min_rad;
  m.scan.angle_increment_rad = s.angle_increment_rad;
  m.scan.range_min_m = s.range_min_m;
  m.scan.range_max_m = s.range_max_m;
  m.scan.roll_rad = s.roll_rad;
  m.scan.pitch_rad = s.pitch_rad;
  if (s.fresh) m.scan.ranges_m.assign(s.ranges_m.begin(), s.ranges_m.end());
  else m.scan.ranges_m.clear();  // Not read unless fresh: not sent.
  const flight::FlightSensors& fl = f.flight;
  m.flight.t_s = fl.t_s;
  m.flight.imu_t_s = fl.imu.t_s;
  put(fl.imu.accel_B, m.flight.imu_accel_B);
  put(fl.imu.gyro_B, m.flight.imu_gyro_B);
  m.flight.attitude_t_s = fl.attitude.t_s;
  put(fl.attitude.R_WB, m.flight.attitude_R_WB);
  m.flight.gnss_fresh = fl.gnss_fresh;
  m.flight.gnss_t_s = fl.gnss.t_s;
  put(fl.gnss.p_W, m.flight.gnss_p_W);
  m.flight.range_fresh = fl.range_fresh;
  m.flight.range_t_s = fl.range.t_s;
  m.flight.range_valid = fl.range.valid;
  m.flight.range_m = fl.range.range_m;
}

/// The node's side: the message into the agent's frame (containers keep their capacity). The
/// frame's scan keeps its last ranges when the message's is not fresh, as the simulator's does.
inline void from_msg(const SilFrame& m, agent::SensorFrame& f) {
  f.clear_outputs();
  f.t_s = m.t_s;
  f.own.p_W = get(m.own_p_W);
  f.own.v_W = get(m.own_v_W);
  f.own.yaw_rad = m.own_yaw_rad;
  f.own.R_HB = get_mat3(m.own_R_HB);
  f.neighbors_updated = m.neighbors_updated;
  for (const auto& d : m.neighbors) f.neighbors.push_back({d.id, get(d.p_H), d.t_s});
  f.obstacles_updated = m.obstacles_updated;
  for (const auto& c : m.circles) f.circles.push_back({get(c.c_H), c.radius_m});
  for (const auto& l : m.lines) f.lines.push_back({get(l.n_H), get(l.p_nearest_H)});
  f.uv.resize(m.uv.size());
  for (std::size_t c = 0; c < m.uv.size(); ++c) {
    f.uv[c].fresh = m.uv[c].fresh;
    f.uv[c].t_s = m.uv[c].t_s;
    // The view points into the message, which outlives the agent's step on it.
    const auto& img = m.uv[c].image;
    f.uv[c].image = img.data.empty() || image_problem(img) ? uvdar::ImageView{}
                                                             : uvdar::ImageView{img.data.data(), static_cast<int>(img.width),
                                                                                static_cast<int>(img.height), static_cast<int>(img.step)};
    f.uv[c].points.clear();
    for (const auto& q : m.uv[c].points) f.uv[c].points.push_back({q.x_px, q.y_px, q.peak, q.sum});
  }
  lidar::LaserScan& s = f.scan;
  s.fresh = m.scan.fresh;
  s.t_s = m.scan.t_s;
  s.angle_min_rad = m.scan.angle_min_rad;
  s.angle_increment_rad = m.scan.angle_increment_rad;
  s.range_min_m = m.scan.range_min_m;
  s.range_max_m = m.scan.range_max_m;
  s.roll_rad = m.scan.roll_rad;
  s.pitch_rad = m.scan.pitch_rad;
  if (s.fresh) s.ranges_m.assign(m.scan.ranges_m.begin(), m.scan.ranges_m.end());
  flight::FlightSensors& fl = f.flight;
  fl.t_s = m.flight.t_s;
  fl.imu.t_s = m.flight.imu_t_s;
  fl.imu.accel_B = get(m.flight.imu_accel_B);
  fl.imu.gyro_B = get(m.flight.imu_gyro_B);
  fl.attitude.t_s = m.flight.attitude_t_s;
  fl.attitude.R_WB = get_mat3(m.flight.attitude_R_WB);
  fl.gnss_fresh = m.flight.gnss_fresh;
  fl.gnss.t_s = m.flight.gnss_t_s;
  fl.gnss.p_W = get(m.flight.gnss_p_W);
  fl.range_fresh = m.flight.range_fresh;
  fl.range.t_s = m.flight.range_t_s;
  fl.range.valid = m.flight.range_valid;
  fl.range.range_m = m.flight.range_m;
}

/// The node's side: its command and status for the frame of `tick` at `t_s`.
inline void to_msg(const agent::Command& c, const sim::AgentStatus& st, long tick, double t_s, SilCommand& m) {
  m.header.stamp = stamp_of(t_s);
  m.header.frame_id = "world";
  m.tick = static_cast<std::uint64_t>(tick);
  put(c.v_ref_W, m.v_ref_W);
  put(c.p_ref_W, m.p_ref_W);
  m.yaw_ref_rad = c.yaw_ref_rad;
  m.throttle.assign(c.throttle.data(), c.throttle.data() + c.throttle.size());
  auto& s = m.status;
  s.estimate_valid = st.estimate.valid;
  s.estimate_t_s = st.estimate.t_s;
  put(st.estimate.p_W, s.estimate_p_W);
  put(st.estimate.v_W, s.estimate_v_W);
  s.took_off = st.takeoff_done_s.has_value();
  s.takeoff_done_s = st.takeoff_done_s.value_or(0.0);
  s.landed = st.landed_s.has_value();
  s.landed_s = st.landed_s.value_or(0.0);
  s.landing = st.landing;
  s.mpc_solves = st.mpc.solves;
  s.mpc_iterations = st.mpc.iterations;
  s.mpc_max_iterations = st.mpc.max_iterations;
  s.mpc_inexact = st.mpc.inexact;
  s.mpc_failures = st.mpc.failures;
  s.mpc_skipped = st.mpc.skipped;
  s.mpc_softened = st.mpc.softened;
  s.avoidance_manoeuvres = st.avoidance_manoeuvres;
  s.lidar_scans = st.lidar.scans;
  s.lidar_garbage_scans = st.lidar.garbage_scans;
  s.lidar_invalid_returns = st.lidar.invalid_returns;
  s.lidar_neighbor_groups = st.lidar.neighbor_groups;
  s.lidar_circles = st.lidar.circles;
  s.lidar_lines = st.lidar.lines;
  s.failsafe = static_cast<std::uint8_t>(st.failsafe);
  s.failsafe_t_s = st.failsafe_t_s;
  s.frame_jump_m = st.frame_jump_m;
  s.cameras_doubts = st.cameras_doubts;
  s.frame_jump_t_s = st.frame_jump_t_s;
}

/// The simulator's side: the node's answer into the command and status.
inline void from_msg(const SilCommand& m, agent::Command& c, sim::AgentStatus& st) {
  c.v_ref_W = get(m.v_ref_W);
  c.p_ref_W = get(m.p_ref_W);
  c.yaw_ref_rad = m.yaw_ref_rad;
  c.throttle.resize(static_cast<Eigen::Index>(m.throttle.size()));
  for (std::size_t k = 0; k < m.throttle.size(); ++k) c.throttle[static_cast<Eigen::Index>(k)] = m.throttle[k];
  const auto& s = m.status;
  st.estimate.valid = s.estimate_valid;
  st.estimate.t_s = s.estimate_t_s;
  st.estimate.p_W = get(s.estimate_p_W);
  st.estimate.v_W = get(s.estimate_v_W);
  st.takeoff_done_s = s.took_off ? std::optional<double>(s.takeoff_done_s) : std::nullopt;
  st.landed_s = s.landed ? std::optional<double>(s.landed_s) : std::nullopt;
  st.landing = s.landing;
  st.mpc.solves = s.mpc_solves;
  st.mpc.iterations = s.mpc_iterations;
  st.mpc.max_iterations = s.mpc_max_iterations;
  st.mpc.inexact = s.mpc_inexact;
  st.mpc.failures = s.mpc_failures;
  st.mpc.skipped = s.mpc_skipped;
  st.mpc.softened = s.mpc_softened;
  st.avoidance_manoeuvres = s.avoidance_manoeuvres;
  st.lidar = {s.lidar_scans, s.lidar_garbage_scans, s.lidar_invalid_returns, s.lidar_neighbor_groups, s.lidar_circles, s.lidar_lines};
  st.failsafe = s.failsafe <= static_cast<std::uint8_t>(agent::Failsafe::kCamerasLost) ? static_cast<agent::Failsafe>(s.failsafe)
                                                                                       : agent::Failsafe::kNone;
  st.failsafe_t_s = s.failsafe_t_s;
  st.frame_jump_m = s.frame_jump_m;
  st.cameras_doubts = s.cameras_doubts;
  st.frame_jump_t_s = s.frame_jump_t_s;
}

}  // namespace uvswarm::ros1
