#include "uvswarm/agent/obstacle_perception.hpp"

#include <algorithm>

#include "uvswarm/lidar/scan.hpp"  // tilt_of

namespace uvswarm::agent {

ObstaclePerception::ObstaclePerception(const ObstaclePerceptionParams& params) : params_(params) {
  if (params_.lidar) {
    extractor_ = std::make_unique<lidar::Extractor>(*params_.lidar);
    circles_.reserve(256);
    lines_.reserve(128);
  }
  circles_.reserve(64);
  lines_.reserve(16);
  particles_.reserve(80);
}

void ObstaclePerception::update(const ObstacleInput& in) {
  if (extractor_) {
    if (in.frame.scan.fresh) extract(in);
  } else if (in.frame.obstacles_updated) {
    circles_.assign(in.frame.circles.begin(), in.frame.circles.end());
    lines_.assign(in.frame.lines.begin(), in.frame.lines.end());
  }
}

void ObstaclePerception::extract(const ObstacleInput& in) {
  const lidar::LaserScan& scan = in.frame.scan;
  const OwnState& own = in.own;
  // Height above the ground: the odometry's z (the ground is z = 0 of W). The scan plane is B's xy
  // plane, tilted in H by our own attitude estimate (the AHRS; level at the kinematic level), or
  // level on a stabilized mount.
  const lidar::Tilt tilt = params_.lidar_body_fixed ? lidar::tilt_of(own.R_HB) : lidar::Tilt{};
  const lidar::ScanStats& st = extractor_->extract(scan, tilt.roll_rad, tilt.pitch_rad, own.p_W.z(), in.neighbors_H);
  ++counts_.scans;
  counts_.invalid_returns += st.nan + st.too_close + st.out_of_range;
  counts_.neighbor_groups += st.neighbor_groups;
  if (st.garbage) {
    // Unusable: hold the previous obstacles a little, then forget them.
    ++counts_.garbage_scans;
    if (scan.t_s - lidar_good_t_s_ > params_.lidar_hold_s) {
      circles_.clear();
      lines_.clear();
    }
    return;
  }
  lidar_good_t_s_ = scan.t_s;
  circles_.clear();
  lines_.clear();
  for (const lidar::ExtractedCircle& c : extractor_->circles()) circles_.push_back({c.c_H, c.radius_m});
  // A segment becomes a line through its point nearest to us, with the normal from that point toward
  // us, as the known level reports walls: beyond a segment's end the line turns about the end point,
  // so a UAV past a wall's end is not held back by the wall's infinite extension (eqs. (12)-(13)).
  for (const lidar::ExtractedSegment& l : extractor_->segments()) {
    const double d = l.p_nearest_H.norm();
    lines_.push_back({d > 1e-9 ? Vec3(-l.p_nearest_H / d) : l.n_H, l.p_nearest_H});
  }
  counts_.circles += static_cast<long>(circles_.size());
  counts_.lines += static_cast<long>(lines_.size());
}

const std::vector<swarm::VirtualParticle>& ObstaclePerception::particles(const ParticleInput& in) {
  particles_.clear();
  // An obstacle nearer than its inflated size: its particle is held this far in front of us.
  constexpr double kMinClearance_m = 0.05;
  double margin = params_.margin_m;
  if (params_.braking_margin_factor > 0.0) {
    const double v2 = in.own.v_W.head<2>().squaredNorm();
    margin += params_.braking_margin_factor * v2 / (2.0 * params_.braking_decel_mps2);
  }
  for (const ObstacleCircle& c : circles_) {
    const double dist = c.c_H.norm();
    if (dist <= 1e-9) continue;
    const double r = std::min(c.radius_m + margin, dist - kMinClearance_m);
    if (r > 0.0) particles_.push_back(swarm::circle_particle(c.c_H, r, in.v_own_H));
  }
  for (const ObstacleLine& l : lines_) {
    const double along = l.n_H.dot(-l.p_nearest_H);  // Distance to the line along its normal.
    const Vec3 shift = l.n_H * std::min(margin, std::max(0.0, along - kMinClearance_m));
    const Vec3 p = l.p_nearest_H + shift;
    if (p.norm() > 0.0) particles_.push_back(swarm::line_particle(l.n_H, p, in.v_own_H));
  }
  return particles_;
}

}  // namespace uvswarm::agent
