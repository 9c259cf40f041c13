#include "uvswarm/agent/onboard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::agent {

using geometry::rotate_yaw;
using geometry::unrotate_yaw;

Onboard::Onboard(AgentConfig config)
    : config_(std::move(config)), tracker_(config_.tracker), filter_(config_.uvdar_filter) {
  if (config_.uvdar) {
    UVSWARM_CHECK(config_.uvdar_rate_hz > 0.0, "positive UVDAR rate");
    pipeline_ = std::make_unique<uvdar::Pipeline>(*config_.uvdar);
    filter_.reserve(64);
  }
  UVSWARM_CHECK(config_.model.rate_hz > 0.0 && config_.base_rate_hz > 0.0, "positive rates");
  const auto n = static_cast<std::size_t>(std::ceil(config_.own_history_s * config_.base_rate_hz)) + 2;
  history_t_s_.assign(n, -1e300);
  history_.assign(n, OwnState{});
  tracker_.reserve(64);
  circles_.reserve(64);
  lines_.reserve(16);
  neighbors_.reserve(64);
  particles_.reserve(80);
}

const OwnState& Onboard::own_at(double t_s) const {
  // Newest stored state not after t_s (the newest one if all are older or the ring is short).
  const std::size_t n = history_.size();
  std::size_t best = (history_next_ + n - 1) % n;
  for (std::size_t k = 0; k < history_size_; ++k) {
    const std::size_t i = (history_next_ + n - 1 - k) % n;
    best = i;
    if (history_t_s_[i] <= t_s + 1e-9) break;
  }
  return history_[best];
}

const Command& Onboard::step(const SensorFrame& frame) {
  // Remember our own state, to place detections that arrive with latency.
  history_t_s_[history_next_] = frame.t_s;
  history_[history_next_] = frame.own;
  history_next_ = (history_next_ + 1) % history_.size();
  history_size_ = std::min(history_size_ + 1, history_.size());

  if (pipeline_) {
    // UVDAR: every camera frame is decoded; fixes at the output rate go to the per-neighbor filter,
    // placed in W with our own state at the time the frames were taken.
    for (std::size_t c = 0; c < frame.uv.size() && static_cast<int>(c) < pipeline_->cameras(); ++c) {
      const UvFrame& f = frame.uv[c];
      if (!f.fresh) continue;
      if (f.image.data != nullptr) pipeline_->push_image(static_cast<int>(c), f.t_s, f.image);
      else pipeline_->push_points(static_cast<int>(c), f.t_s, f.points);
    }
    if (frame.t_s + 1e-9 >= next_uvdar_t_s_) {
      for (const uvdar::NeighborFix& fx : pipeline_->measure()) {
        const OwnState& o = own_at(fx.t_s);
        const geometry::Mat3 R = geometry::yaw_matrix(o.yaw_rad);
        filter_.update(fx.id, o.p_W + R * fx.fix.p_B, R * fx.fix.cov_B * R.transpose(), fx.t_s);
      }
      const double period = 1.0 / config_.uvdar_rate_hz;
      next_uvdar_t_s_ = next_uvdar_t_s_ < 0.0 ? frame.t_s + period : next_uvdar_t_s_ + period;
      if (next_uvdar_t_s_ <= frame.t_s) next_uvdar_t_s_ = frame.t_s + period;
    }
    filter_.prune(frame.t_s);
  }
  if (frame.neighbors_updated) {
    for (const NeighborDetection& det : frame.neighbors) tracker_.update(det, own_at(det.t_s));
  }
  tracker_.prune(frame.t_s);
  if (frame.obstacles_updated) {
    circles_.assign(frame.circles.begin(), frame.circles.end());
    lines_.assign(frame.lines.begin(), frame.lines.end());
  }

  // The model runs at its own rate lambda.
  if (frame.t_s + 1e-9 >= next_model_t_s_) {
    run_model(frame);
    const double period = 1.0 / config_.model.rate_hz;
    next_model_t_s_ = next_model_t_s_ < 0.0 ? frame.t_s + period : next_model_t_s_ + period;
    if (next_model_t_s_ <= frame.t_s) next_model_t_s_ = frame.t_s + period;
  }
  return command_;
}

void Onboard::run_model(const SensorFrame& frame) {
  const OwnState& own = frame.own;
  const Vec3 v_i_H = unrotate_yaw(own.yaw_rad, own.v_W);

  // Neighbors: tracks predicted to now, expressed in our heading frame.
  neighbors_.clear();
  auto add_neighbor = [&](const Vec3& p_W, const Vec3& v_track_W, double t_s, double coast_s) {
    const Vec3 p_now_W = p_W + v_track_W * std::min(frame.t_s - t_s, coast_s);
    const Vec3 v_W = config_.model.neighbor_velocity == swarm::NeighborVelocity::kPrinted
                         ? Vec3(v_track_W - 2.0 * own.v_W)  // printed eq. (2): v_j - 2 v_i
                         : v_track_W;
    neighbors_.push_back({unrotate_yaw(own.yaw_rad, p_now_W - own.p_W), unrotate_yaw(own.yaw_rad, v_W)});
  };
  if (pipeline_) {
    for (const uvdar::NeighborTrack& t : filter_.tracks())
      if (filter_.is_confirmed(t)) add_neighbor(t.p_W, t.v_W, t.t_s, config_.uvdar_coast_s);
  } else {
    for (const Track& t : tracker_.tracks()) add_neighbor(t.p_W, t.v_W, t.t_s, std::numeric_limits<double>::infinity());
  }

  // Obstacles: virtual swarm particles (eqs. (10)-(13)).
  particles_.clear();
  // Obstacles are inflated by our own radius (the model's UAVs are points). Nearer than that, the
  // particle is held kMinClearance_m away so it still pushes us out along the right direction.
  constexpr double kMinClearance_m = 0.05;
  const double margin = config_.obstacle_margin_m;
  for (const ObstacleCircle& c : circles_) {
    const double dist = c.c_H.norm();
    if (dist <= 1e-9) continue;
    const double r = std::min(c.radius_m + margin, dist - kMinClearance_m);
    if (r > 0.0) particles_.push_back(swarm::circle_particle(c.c_H, r, v_i_H));
  }
  for (const ObstacleLine& l : lines_) {
    const double along = l.n_H.dot(-l.p_nearest_H);  // Distance to the line along its normal.
    const Vec3 shift = l.n_H * std::min(margin, std::max(0.0, along - kMinClearance_m));
    const Vec3 p = l.p_nearest_H + shift;
    if (p.norm() > 0.0) particles_.push_back(swarm::line_particle(l.n_H, p, v_i_H));
  }

  // Goal sequence: advance when the current goal is within the goal radius.
  const auto& goals = config_.goals_W;
  Vec3 goal_H = Vec3::Zero();
  if (!goals.empty()) {
    if ((goals[goal_index_] - own.p_W).norm() <= config_.goal_radius_m) {
      if (goal_entered_t_s_ < 0.0) goal_entered_t_s_ = frame.t_s;
      if (goal_index_ + 1 == static_cast<int>(goals.size())) {
        final_reached_ = true;
      } else if (frame.t_s - goal_entered_t_s_ >= config_.goal_dwell_s) {
        ++goal_index_;
        goal_entered_t_s_ = -1.0;
      }
    } else {
      goal_entered_t_s_ = -1.0;
    }
    goal_H = unrotate_yaw(own.yaw_rad, goals[goal_index_] - own.p_W);
  }

  // The side to circulate obstacles on is chosen from the goal as seen from the centroid of us and
  // our neighbors, so that neighbors agree without talking.
  Vec3 centroid_H = Vec3::Zero();
  int group = 1;
  for (const swarm::Neighbor& nb : neighbors_)
    if (nb.x_m.norm() < config_.model.neighbor_radius_m) {
      centroid_H += nb.x_m;
      ++group;
    }
  centroid_H /= group;
  circulation_sign_ =
      swarm::circulation_side(circulation_sign_, particles_, goal_H - centroid_H, !goals.empty(), config_.model);
  trace_.out = swarm::step(neighbors_, particles_, goal_H, !goals.empty(), config_.model, circulation_sign_);
  trace_.neighbors = static_cast<int>(neighbors_.size());
  trace_.obstacles = static_cast<int>(particles_.size());

  // Figure 5: r_k = r_{k-1} + r_d with r_{k-1} the own position estimate.
  command_.v_ref_W = rotate_yaw(own.yaw_rad, trace_.out.v_mps);
  if (config_.altitude_band_m > 0.0 && !goals.empty()) {
    // Outside the band, no vertical velocity away from it; near its edge, slow down toward it.
    const double dz = own.p_W.z() - goals[goal_index_].z();
    const double room_up = config_.altitude_band_m - dz, room_down = config_.altitude_band_m + dz;
    double& vz = command_.v_ref_W.z();
    const double k = 1.0;  // 1/s: the vertical speed allowed per metre of room left
    vz = std::clamp(vz, -std::max(0.0, k * room_down), std::max(0.0, k * room_up));
    if (room_up < 0.0) vz = std::min(vz, k * room_up);
    if (room_down < 0.0) vz = std::max(vz, -k * room_down);
  }
  command_.p_ref_W = own.p_W + rotate_yaw(own.yaw_rad, trace_.out.r_d_m);
  command_.yaw_ref_rad = own.yaw_rad;
}

}  // namespace uvswarm::agent
