#include "swarm_markers.hpp"

#include <Eigen/Geometry>
#include <cstdio>

namespace uvswarm::ros1 {

namespace {

using geometry::Vec3;

constexpr double kUnknownRotationVariance_rad2 = 1e6;  // As uvswarm_uvdar_node's poses.

template <class P>
void put(const Vec3& v, P& p) {
  p.x = v.x(), p.y = v.y(), p.z = v.z();
}

Marker& add(MarkerArray& out, const char* ns, int id, int type, const std::string& frame_id, const ros::Time& stamp,
            float r, float g, float b) {
  Marker& m = out.markers.emplace_back();
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.r = r, m.color.g = g, m.color.b = b, m.color.a = 1.0f;
  return m;
}

}  // namespace

void swarm_markers(const agent::Onboard& onboard, const std::string& frame_id, const ros::Time& stamp, MarkerArray& out) {
  const agent::OwnState& own = onboard.own();
  const auto to_W = [&](const Vec3& x_H) -> Vec3 { return own.p_W + geometry::rotate_yaw(own.yaw_rad, x_H); };
  out.markers.clear();
  // Clear what the previous step drew (a neighbor lost, an obstacle passed).
  Marker& clear = out.markers.emplace_back();
  clear.header.frame_id = frame_id;
  clear.header.stamp = stamp;
  clear.action = Marker::DELETEALL;

  // Neighbors and their IDs.
  const auto& neighbors = onboard.model_neighbors();
  const auto& ids = onboard.model_neighbor_ids();
  Marker& nb = add(out, "neighbors", 0, Marker::SPHERE_LIST, frame_id, stamp, 0.2f, 0.4f, 1.0f);
  nb.scale.x = nb.scale.y = nb.scale.z = 0.5;
  for (const auto& n : neighbors) put(to_W(n.x_m), nb.points.emplace_back());
  for (std::size_t k = 0; k < neighbors.size() && k < ids.size(); ++k) {
    Marker& t = add(out, "neighbor_ids", static_cast<int>(k), Marker::TEXT_VIEW_FACING, frame_id, stamp, 1.0f, 1.0f, 1.0f);
    put(to_W(neighbors[k].x_m) + Vec3(0, 0, 0.6), t.pose.position);
    t.scale.z = 0.4;  // Text height, m.
    t.text = std::to_string(ids[k]);
  }
  // Virtual particles.
  Marker& vp = add(out, "particles", 0, Marker::SPHERE_LIST, frame_id, stamp, 1.0f, 0.2f, 0.2f);
  vp.scale.x = vp.scale.y = vp.scale.z = 0.2;
  for (const auto& p : onboard.model_particles()) put(to_W(p.x_m), vp.points.emplace_back());
  // Obstacles as perceived: circles, and 4 m of each line across its nearest point.
  int id = 0;
  for (const agent::ObstacleCircle& c : onboard.obstacle_circles()) {
    Marker& m = add(out, "obstacles", id++, Marker::CYLINDER, frame_id, stamp, 0.6f, 0.6f, 0.6f);
    put(to_W(c.c_H), m.pose.position);
    m.scale.x = m.scale.y = 2.0 * c.radius_m;
    m.scale.z = 2.0;
    m.color.a = 0.6f;
  }
  Marker& lines = add(out, "obstacles", id, Marker::LINE_LIST, frame_id, stamp, 0.6f, 0.6f, 0.6f);
  lines.scale.x = 0.05;  // Line width, m.
  for (const agent::ObstacleLine& l : onboard.obstacle_lines()) {
    const Vec3 along_H = Vec3(-l.n_H.y(), l.n_H.x(), 0.0).normalized();
    put(to_W(l.p_nearest_H - 2.0 * along_H), lines.points.emplace_back());
    put(to_W(l.p_nearest_H + 2.0 * along_H), lines.points.emplace_back());
  }
  // Forces and the velocity, from the UAV (none before the first model step).
  const agent::ModelTrace& tr = onboard.trace();
  if (tr.t_s >= 0.0) {
    const double period_s = 1.0 / onboard.config().model.rate_hz;
    const struct {
      Vec3 d_H;
      float r, g, b;
    } arrows[] = {{tr.out.f_b, 0.2f, 0.9f, 0.2f}, {tr.out.f_n, 1.0f, 0.6f, 0.1f}, {tr.out.v_mps * period_s, 1.0f, 1.0f, 1.0f}};
    for (int k = 0; k < 3; ++k) {
      Marker& a = add(out, "forces", k, Marker::ARROW, frame_id, stamp, arrows[k].r, arrows[k].g, arrows[k].b);
      a.scale.x = 0.05, a.scale.y = 0.12, a.scale.z = 0.15;  // Shaft and head diameter, head length, m.
      put(own.p_W, a.points.emplace_back());
      put(to_W(arrows[k].d_H), a.points.emplace_back());
    }
  }
}

void neighbor_poses(const agent::Onboard& onboard, const std::string& body_frame, const ros::Time& stamp, PoseArray& out) {
  const agent::OwnState& own = onboard.own();
  out.header.stamp = stamp;
  out.header.frame_id = body_frame;
  out.poses.clear();
  const auto& neighbors = onboard.model_neighbors();
  const auto& ids = onboard.model_neighbor_ids();
  for (std::size_t k = 0; k < neighbors.size() && k < ids.size(); ++k) {
    PoseIdentified& p = out.poses.emplace_back();
    p.id = static_cast<std::uint64_t>(ids[k]);
    put(Vec3(own.R_HB.transpose() * neighbors[k].x_m), p.pose.position);
    p.pose.orientation.w = 1.0;
    p.covariance.fill(0.0);
    for (int i = 3; i < 6; ++i) p.covariance[static_cast<std::size_t>(7 * i)] = kUnknownRotationVariance_rad2;
  }
}

geometry::Mat3 attitude_WB(double yaw_rad, const geometry::Mat3& R_HB) {
  return Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix() * R_HB;
}

void fill_odometry(double t_s, const std::string& child, const Vec3& p_W, const Vec3& v_W, const geometry::Mat3& R_WB,
                   Odometry& m) {
  m.header.stamp = ros::Time(t_s);
  m.header.frame_id = "world";
  m.child_frame_id = child;
  put(p_W, m.pose.pose.position);
  const Eigen::Quaterniond q(R_WB);
  m.pose.pose.orientation.x = q.x(), m.pose.pose.orientation.y = q.y(), m.pose.pose.orientation.z = q.z(),
  m.pose.pose.orientation.w = q.w();
  put(Vec3(R_WB.transpose() * v_W), m.twist.twist.linear);
}

void agent_report(const agent::Onboard& onboard, int agent, double t_s, SilReport& out) {
  const agent::OwnState& own = onboard.own();
  const std::string body = "uav" + std::to_string(agent) + "/fcu";
  fill_odometry(t_s, body, own.p_W, own.v_W, attitude_WB(own.yaw_rad, own.R_HB), out.estimated);
  neighbor_poses(onboard, body, ros::Time(t_s), out.neighbors);
  swarm_markers(onboard, "world", ros::Time(t_s), out.markers);
}

}  // namespace uvswarm::ros1
