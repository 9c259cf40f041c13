#include "uvswarm/agent/onboard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uvswarm/geometry/check.hpp"
#include "uvswarm/lidar/scan.hpp"  // tilt_of

namespace uvswarm::agent {

using geometry::rotate_yaw;
using geometry::unrotate_yaw;

Onboard::Onboard(AgentConfig config)
    : config_(std::move(config)), tracker_(config_.tracker), filter_(config_.uvdar_filter) {
  if (config_.flight && config_.flight->approach_decel_fraction > 0.0) {
    const FlightStackConfig& fc = *config_.flight;
    ApproachCap c;
    c.decel_mps2 = fc.approach_decel_fraction * fc.constraints.horizontal.a_max;
    c.latency_s = fc.approach_latency_s;
    c.clearance_m = fc.approach_clearance_m;
    c.neighbor_clearance_m = fc.approach_neighbor_clearance_m;
    c.max_speed_mps = config_.model.max_speed_mps;
    c.printed_neighbor_velocity = config_.model.neighbor_velocity == swarm::NeighborVelocity::kPrinted;
    approach_cap_ = c;
  }
  if (config_.uvdar) {
    UVSWARM_CHECK(config_.uvdar_rate_hz > 0.0, "positive UVDAR rate");
    pipeline_ = std::make_unique<uvdar::Pipeline>(*config_.uvdar);
    filter_.reserve(64);
  }
  if (config_.lidar) {
    extractor_ = std::make_unique<lidar::Extractor>(*config_.lidar);
    neighbors_scan_H_.reserve(64);
    circles_.reserve(256);
    lines_.reserve(128);
  }
  UVSWARM_CHECK(config_.model.rate_hz > 0.0 && config_.base_rate_hz > 0.0, "positive rates");
  if (config_.flight) flight_ = std::make_unique<FlightStack>(*config_.flight, config_.takeoff_altitude_m);
  const auto n = static_cast<std::size_t>(std::ceil(config_.own_history_s * config_.base_rate_hz)) + 2;
  history_t_s_.assign(n, -1e300);
  history_.assign(n, OwnState{});
  tracker_.reserve(64);
  circles_.reserve(64);
  lines_.reserve(16);
  neighbors_.reserve(64);
  neighbor_ids_.reserve(64);
  grounded_.reserve(64);
  particles_.reserve(80);
  heard_.reserve(64);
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
  // Our own state: the sample, or at the full flight level the estimator's output.
  own_ = flight_ ? flight_->estimate(frame.flight) : frame.own;
  // Remember our own state, to place detections that arrive with latency.
  history_t_s_[history_next_] = frame.t_s;
  history_[history_next_] = own_;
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
      // A body-fixed rig: the ranging takes the targets upright in H, with our own tilt now.
      for (const uvdar::NeighborFix& fx : pipeline_->measure(config_.uvdar_body_fixed ? own_.R_HB : geometry::Mat3::Identity())) {
        // The fix is in the cameras' frame B at the frame time: body-fixed, R_WB = Rz(yaw) R_HB of our
        // own estimate then; on a level mount Rz(yaw).
        const OwnState& o = own_at(fx.t_s);
        const geometry::Mat3 R = config_.uvdar_body_fixed ? geometry::Mat3(geometry::yaw_matrix(o.yaw_rad) * o.R_HB)
                                                           : geometry::yaw_matrix(o.yaw_rad);
        const Vec3 bearing_W = fx.fix.markers == 1 ? Vec3(R * fx.fix.p_B) : Vec3::Zero();
        filter_.update(fx.id, o.p_W + R * fx.fix.p_B, R * fx.fix.cov_B * R.transpose(), fx.t_s, fx.fix.markers >= 3, bearing_W);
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
  if (extractor_) {
    if (frame.scan.fresh) extract_obstacles(frame);
  } else if (frame.obstacles_updated) {
    circles_.assign(frame.circles.begin(), frame.circles.end());
    lines_.assign(frame.lines.begin(), frame.lines.end());
  }

  if (config_.supervisor) supervise(frame);

  if (flight_ && flight_->swarming() && swarm_start_t_s_ < 0.0) swarm_start_t_s_ = frame.t_s;
  // The model runs at its own rate lambda (at the full flight level: once airborne).
  bool model_ran = false;
  if (frame.t_s + 1e-9 >= next_model_t_s_ && (!flight_ || flight_->swarming())) {
    run_model(frame);
    model_ran = true;
    // The steps after the first fall on whole multiples of the period (the first comes when the UAV
    // starts swarming, at any time at the full flight level), so every agent's model runs on the same
    // ticks: recordings sample them all at once (sim/recorder.cpp).
    const double period = 1.0 / config_.model.rate_hz;
    next_model_t_s_ = next_model_t_s_ < 0.0 ? (std::floor(frame.t_s / period + 1e-6) + 1.0) * period : next_model_t_s_ + period;
    if (next_model_t_s_ <= frame.t_s) next_model_t_s_ = frame.t_s + period;
  }
  if (flight_) {
    // Land once the final goal was reached and dwelt at (the UAVs behind get there meanwhile).
    if (final_reached_ && goal_entered_t_s_ >= 0.0 && frame.t_s - goal_entered_t_s_ >= config_.goal_dwell_s)
      flight_->request_landing(frame.t_s);
    flight_->control(frame.t_s, command_, model_ran, command_.throttle);
  }
  return command_;
}

namespace {
// A neighbor estimated below this height (the odometry's z: the ground is z = 0 of W) is on the ground.
constexpr double kGroundedBelow_m = 2.0;
constexpr double kAirborneAbove_m = 2.5;  // And above this, in flight.
// Every UAV of the swarm has taken off this long after we started swarming (the take-offs start together
// and take 4.9-6.6 s: docs/flight.md "Take-off"), s.
constexpr double kTakeoffWindow_s = 10.0;
}  // namespace

template <class F>
void Onboard::for_each_track(double tracker_coast_s, F&& f) const {
  if (pipeline_) {
    for (const uvdar::NeighborTrack& t : filter_.tracks())
      if (filter_.is_confirmed(t)) f(t.id, t.p_W, t.v_W, t.t_s, config_.uvdar_coast_s);
  } else {
    for (const Track& t : tracker_.tracks()) f(t.id, t.p_W, t.v_W, t.t_s, tracker_coast_s);
  }
}

void Onboard::remember_grounded(bool landing) {
  // Neighbors last seen low (landing, landed, or not yet taken off) are remembered where they were
  // seen: a UAV that lands stays put, and once we descend near it, it is below our cameras' view. One
  // seen high again is forgotten.
  // One seen descending is remembered too: it is landing, and it leaves our cameras' view downward
  // long before it is low when it lands below us.
  constexpr double kDescending_mps = 0.25;
  auto consider = [&](int id, const Vec3& p_W, const Vec3& v_W) {
    auto it = std::find_if(grounded_.begin(), grounded_.end(), [&](const Grounded& g) { return g.id == id; });
    if (p_W.z() < kGroundedBelow_m || v_W.z() < -kDescending_mps) {
      if (it == grounded_.end()) grounded_.push_back({id, p_W});
      else it->p_W = p_W;
    } else if (it != grounded_.end() && p_W.z() > kAirborneAbove_m) {
      grounded_.erase(it);
    }
  };
  for_each_track(0.0, [&](int id, const Vec3& p_W, const Vec3& v_W, double, double) { consider(id, p_W, v_W); });
  if (!landing) return;
  // While landing they count as neighbors (at our own height, like the others), unless tracked now.
  for (const Grounded& g : grounded_) {
    if (std::find(neighbor_ids_.begin(), neighbor_ids_.end(), g.id) != neighbor_ids_.end()) continue;
    Vec3 x_H = unrotate_yaw(own_.yaw_rad, g.p_W - own_.p_W);
    x_H.z() = 0.0;
    if (x_H.norm() > config_.model.neighbor_radius_m) continue;
    neighbors_.push_back({x_H, Vec3::Zero()});
    neighbor_ids_.push_back(g.id);
  }
}

void Onboard::extract_obstacles(const SensorFrame& frame) {
  // Our neighbor estimates at the scan's time, in H: their returns are not obstacles.
  const OwnState& own = own_;
  neighbors_scan_H_.clear();
  for_each_track(1.0, [&](int, const Vec3& p_W, const Vec3& v_W, double t_s, double coast_s) {
    const Vec3 p_now_W = p_W + v_W * std::clamp(frame.scan.t_s - t_s, 0.0, coast_s);
    neighbors_scan_H_.push_back(unrotate_yaw(own.yaw_rad, p_now_W - own.p_W));
  });
  // Height above the ground: the odometry's z (the ground is z = 0 of W at this level). The scan plane
  // is B's xy plane, tilted in H by our own attitude estimate (the AHRS; level at the kinematic level),
  // or level on a stabilized mount.
  const lidar::Tilt tilt = config_.lidar_body_fixed ? lidar::tilt_of(own.R_HB) : lidar::Tilt{};
  const lidar::ScanStats& st = extractor_->extract(frame.scan, tilt.roll_rad, tilt.pitch_rad, own.p_W.z(), neighbors_scan_H_);
  ++lidar_counts_.scans;
  lidar_counts_.invalid_returns += st.nan + st.too_close + st.out_of_range;
  lidar_counts_.neighbor_groups += st.neighbor_groups;
  if (st.garbage) {
    // Unusable: hold the previous obstacles a little, then forget them.
    ++lidar_counts_.garbage_scans;
    if (frame.scan.t_s - lidar_good_t_s_ > config_.lidar_hold_s) {
      circles_.clear();
      lines_.clear();
    }
    return;
  }
  lidar_good_t_s_ = frame.scan.t_s;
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
  lidar_counts_.circles += static_cast<long>(circles_.size());
  lidar_counts_.lines += static_cast<long>(lines_.size());
}

namespace {
// The dwell at an intermediate goal lasts on while we get this much closer within a third of it, m,
constexpr double kDwellCloser_m = 0.1;
// and at most this many times as long.
constexpr double kDwellMaxFactor = 3.0;
}  // namespace

bool Onboard::dwelt(double t_s) const {
  const double in_s = t_s - goal_entered_t_s_, dwell = config_.goal_dwell_s;
  return in_s + 1e-9 >= dwell &&
         (t_s - goal_closer_t_s_ + 1e-9 >= dwell / 3.0 || in_s + 1e-9 >= kDwellMaxFactor * dwell);
}

void Onboard::run_model(const SensorFrame& frame) {
  const OwnState& own = own_;
  const Vec3 v_i_H = unrotate_yaw(own.yaw_rad, own.v_W);

  // Neighbors: tracks predicted to now, expressed in our heading frame. While landing (full flight
  // level) they count at our own height, so the model spreads the UAVs apart horizontally before
  // they touch down next to each other.
  const bool landing = flight_ && flight_->landing();
  neighbors_.clear();
  neighbor_ids_.clear();
  auto add_neighbor = [&](int id, const Vec3& p_W, const Vec3& v_track_W, double t_s, double coast_s) {
    const Vec3 p_now_W = p_W + v_track_W * std::min(frame.t_s - t_s, coast_s);
    const Vec3 v_W = config_.model.neighbor_velocity == swarm::NeighborVelocity::kPrinted
                         ? Vec3(v_track_W - 2.0 * own.v_W)  // printed eq. (2): v_j - 2 v_i
                         : v_track_W;
    // In flight, a neighbor on the ground once the take-off is over (it landed) is no neighbor of the
    // model: its cohesion would hold us over it, the altitude floor or band keeping us up, far from our
    // goal. (During the take-off window one still on the ground counts: it is about to climb.)
    if (flight_ && !landing && frame.t_s - swarm_start_t_s_ > kTakeoffWindow_s && p_now_W.z() < kGroundedBelow_m &&
        own.p_W.z() > kGroundedBelow_m)
      return;
    Vec3 x_H = unrotate_yaw(own.yaw_rad, p_now_W - own.p_W);
    if (landing) x_H.z() = 0.0;
    neighbors_.push_back({x_H, unrotate_yaw(own.yaw_rad, v_W)});
    neighbor_ids_.push_back(id);
  };
  for_each_track(std::numeric_limits<double>::infinity(), add_neighbor);
  if (flight_) remember_grounded(landing);

  // Obstacles: virtual swarm particles (eqs. (10)-(13)).
  particles_.clear();
  // Obstacles are inflated by our own radius (the model's UAVs are points). Nearer than that, the
  // particle is held kMinClearance_m away so it still pushes us out along the right direction.
  constexpr double kMinClearance_m = 0.05;
  double margin = config_.obstacle_margin_m;
  if (flight_) {
    // Full flight: obstacles also inflated by the tracker's horizontal braking distance at our speed,
    // factor x v²/(2 a_max) (docs/flight.md, "Integration").
    const double v2 = own.v_W.head<2>().squaredNorm();
    margin += config_.flight->braking_margin_factor * v2 / (2.0 * config_.flight->constraints.horizontal.a_max);
  }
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
  // While landing (full flight level) the model only keeps us apart: no goal.
  const bool has_goal = !goals.empty() && !landing;
  Vec3 goal_H = Vec3::Zero();
  if (has_goal) {
    const double radius = std::max(0.5 * config_.goal_radius_m, config_.goal_radius_m - config_.goal_margin_m);
    // An intermediate goal, once entered, is held within the full radius for the dwell (a UAV at the
    // edge of the crowd there jostles in and out of the margin); the last one, where the UAV lands, within
    // the margin (landing at the edge would leave the truth outside more often).
    const double dist = (goals[goal_index_] - own.p_W).norm();
    const bool last = goal_index_ + 1 == static_cast<int>(goals.size());
    if (dist <= radius || (goal_entered_t_s_ >= 0.0 && !last && dist <= config_.goal_radius_m)) {
      if (goal_entered_t_s_ < 0.0) {
        goal_entered_t_s_ = goal_closer_t_s_ = frame.t_s;
        goal_closest_m_ = dist;
      } else if (dist < goal_closest_m_ - kDwellCloser_m) {
        goal_closest_m_ = dist;
        goal_closer_t_s_ = frame.t_s;
      }
      if (last) {
        final_reached_ = true;
      } else if (dwelt(frame.t_s)) {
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
      swarm::circulation_side(circulation_sign_, particles_, goal_H - centroid_H, has_goal, config_.model);
  circulation_sign_ = swarm::circulation_after_stall(circulation_sign_, frame.t_s, own.p_W, circulation_stall_, config_.model);
  trace_.out = swarm::step(neighbors_, particles_, goal_H, has_goal, config_.model, circulation_sign_);
  trace_.neighbors = static_cast<int>(neighbors_.size());
  trace_.t_s = frame.t_s;
  trace_.obstacles = static_cast<int>(particles_.size());

  // Full flight: cap the approach speed toward each perceived obstacle (FlightStackConfig).
  Vec3 v_H = trace_.out.v_mps;
  const bool yielding = config_.supervisor && avoiding(frame.t_s) && !(flight_ && flight_->landing());
  if (yielding) {
    // Yielding to a higher-priority UAV (collision_supervisor.hpp): slower, and up to its altitude +
    // climb; before the approach cap, so that the climb never closes on a neighbor faster than it.
    v_H.head<2>() *= config_.supervisor->slow_factor;
    v_H.z() = std::clamp(avoid_z_m_ - own.p_W.z(), -config_.model.max_speed_mps, config_.model.max_speed_mps);
  }
  if (approach_cap_) v_H = cap_approach(v_H, v_i_H, circles_, lines_, neighbors_, *approach_cap_);

  // Figure 5: r_k = r_{k-1} + r_d with r_{k-1} the own position estimate.
  command_.v_ref_W = rotate_yaw(own.yaw_rad, v_H);
  if (config_.altitude_band_m > 0.0 && has_goal && !yielding) {
    // Outside the band, no vertical velocity away from it; near its edge, slow down toward it.
    const double dz = own.p_W.z() - goals[goal_index_].z();
    const double room_up = config_.altitude_band_m - dz, room_down = config_.altitude_band_m + dz;
    double& vz = command_.v_ref_W.z();
    const double k = 1.0;  // 1/s: the vertical speed allowed per metre of room left
    vz = std::clamp(vz, -std::max(0.0, k * room_down), std::max(0.0, k * room_up));
    if (room_up < 0.0) vz = std::min(vz, k * room_up);
    if (room_down < 0.0) vz = std::max(vz, -k * room_down);
  }
  if (config_.min_altitude_m > 0.0 && !(flight_ && flight_->landing())) {
    // The same ramp toward the floor, and back up from below it.
    const double room = own.p_W.z() - config_.min_altitude_m;
    double& vz = command_.v_ref_W.z();
    vz = std::max(vz, -1.0 * room);
  }
  // r_d = v_i / lambda (eq. (8)); with the approach cap, of the capped velocity.
  command_.p_ref_W = own.p_W + rotate_yaw(own.yaw_rad, v_H == trace_.out.v_mps ? trace_.out.r_d_m : Vec3(v_H / config_.model.rate_hz));
  command_.yaw_ref_rad = own.yaw_rad;
}

void Onboard::supervise(const SensorFrame& frame) {
  const SupervisorParams& p = *config_.supervisor;
  for (const PredictionMessage& m : frame.radio) {
    if (m.sender == config_.radio_id) continue;
    auto it = std::find_if(heard_.begin(), heard_.end(), [&](const PredictionMessage& h) { return h.sender == m.sender; });
    if (it == heard_.end()) heard_.push_back(m);
    else if (m.t_s >= it->t_s) *it = m;
  }
  broadcast_fresh_ = false;
  if (!flight_ || !flight_->swarming() || frame.t_s + 1e-9 < next_broadcast_t_s_) return;
  broadcast_.sender = config_.radio_id;
  broadcast_.t_s = frame.t_s;
  flight_->predict_positions(PredictionMessage::kStep_s, broadcast_.p_W);
  broadcast_fresh_ = true;
  next_broadcast_t_s_ = frame.t_s + p.broadcast_period_s;
  if (flight_->landing()) return;
  for (const PredictionMessage& m : heard_) {
    if (frame.t_s - m.t_s > p.message_timeout_s) continue;
    const Conflict c = find_conflict(broadcast_, m, p);
    if (!c.found) continue;
    if (!avoiding(frame.t_s)) {
      ++avoidance_manoeuvres_;
      avoid_z_m_ = c.other_z_m + p.climb_m;
    } else {
      avoid_z_m_ = std::max(avoid_z_m_, c.other_z_m + p.climb_m);
    }
    avoid_until_s_ = frame.t_s + p.hold_s;
  }
}

}  // namespace uvswarm::agent
