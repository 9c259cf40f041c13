#include "uvswarm/agent/neighbor_perception.hpp"

#include <algorithm>
#include <limits>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::agent {

using geometry::unrotate_yaw;

namespace {
// A neighbor estimated below this height (the odometry's z: the ground is z = 0 of W) is on the ground,
constexpr double kGroundedBelow_m = 2.0;
constexpr double kAirborneAbove_m = 2.5;  // and above this, in flight;
constexpr double kDescending_mps = 0.25;  // one sinking faster than this, and lower than us
constexpr double kBelowUs_m = 1.0;        // by this much, is landing (the swarm flies at one altitude).
// A landing UAV only goes down: its memory is wrong (it is flying) once it is seen higher than it was
// remembered by more than the tracks' vertical error, m.
constexpr double kClimbedBy_m = 1.0;
// A remembered landed neighbor and a track of its ID closer than this are the same UAV (two airframes
// cannot be closer), m.
constexpr double kSameNeighbor_m = 1.0;
// Every UAV of the swarm has taken off this long after we started swarming (the take-offs start
// together: docs/flight.md, "Take-off"), s.
constexpr double kTakeoffWindow_s = 10.0;
// Direct-localization tracks are predicted for at most this long to drop the laser's returns from them, s.
constexpr double kScanTrackerCoast_s = 1.0;
}  // namespace

NeighborPerception::NeighborPerception(const NeighborPerceptionParams& params, const swarm::ModelParams& model)
    : params_(params),
      printed_velocity_(model.neighbor_velocity == swarm::NeighborVelocity::kPrinted),
      neighbor_radius_m_(model.neighbor_radius_m),
      tracker_(params_.tracker),
      filter_(params_.uvdar_filter) {
  if (params_.uvdar) {
    UVSWARM_CHECK(params_.uvdar_rate_hz > 0.0, "positive UVDAR rate");
    pipeline_ = std::make_unique<uvdar::Pipeline>(*params_.uvdar);
    filter_.reserve(64);
  }
  tracker_.reserve(64);
  grounded_.reserve(64);
  list_.neighbors.reserve(64);
  list_.ids.reserve(64);
}

Vec3 bound_by_ground(const Vec3& origin_W, const Vec3& z_W) {
  if (!(z_W.z() < 0.0) || !(origin_W.z() > 0.0)) return z_W;
  return origin_W + (origin_W.z() / (origin_W.z() - z_W.z())) * (z_W - origin_W);
}

void NeighborPerception::update(const NeighborInput& in) {
  const SensorFrame& frame = in.frame;
  if (in.swarming && swarm_start_t_s_ < 0.0) swarm_start_t_s_ = frame.t_s;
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
      const bool body_fixed = params_.uvdar_body_fixed;
      for (const uvdar::NeighborFix& fx : pipeline_->measure(body_fixed ? in.own.own().R_HB : geometry::Mat3::Identity())) {
        // The fix is in the cameras' frame B at the frame time: body-fixed, R_WB = Rz(yaw) R_HB of our
        // own estimate then; on a level mount Rz(yaw).
        const OwnState& o = in.own.own_at(fx.t_s);
        const geometry::Mat3 R = body_fixed ? geometry::Mat3(geometry::yaw_matrix(o.yaw_rad) * o.R_HB)
                                            : geometry::yaw_matrix(o.yaw_rad);
        const Vec3 bearing_W = fx.fix.markers == 1 ? Vec3(R * fx.fix.p_B) : Vec3::Zero();
        const Vec3 z_W = bound_by_ground(o.p_W, o.p_W + R * fx.fix.p_B);
        filter_.update(fx.id, z_W, R * fx.fix.cov_B * R.transpose(), fx.t_s, fx.fix.markers >= 3, bearing_W);
        if (fx.fix.markers == 1) remember_ground_bearing(fx.id, o.p_W, bearing_W);
        else forget_if_flying(fx.id, z_W.z());
      }
      const double period = 1.0 / params_.uvdar_rate_hz;
      next_uvdar_t_s_ = next_uvdar_t_s_ < 0.0 ? frame.t_s + period : next_uvdar_t_s_ + period;
      if (next_uvdar_t_s_ <= frame.t_s) next_uvdar_t_s_ = frame.t_s + period;
    }
    filter_.prune(frame.t_s);
  }
  if (frame.neighbors_updated) {
    for (const NeighborDetection& det : frame.neighbors) tracker_.update(det, in.own.own_at(det.t_s));
  }
  tracker_.prune(frame.t_s);
}

template <class F>
void NeighborPerception::for_each_track(double tracker_coast_s, F&& f) const {
  if (pipeline_) {
    for (const uvdar::NeighborTrack& t : filter_.tracks())
      if (filter_.is_confirmed(t)) f(t.id, t.p_W, t.v_W, t.t_s, params_.uvdar_coast_s);
  } else {
    for (const Track& t : tracker_.tracks()) f(t.id, t.p_W, t.v_W, t.t_s, tracker_coast_s);
  }
}

const NeighborList& NeighborPerception::list(const NeighborListInput& in) {
  const OwnState& own = in.own;
  const bool landing = in.landing;
  list_.neighbors.clear();
  list_.ids.clear();
  auto add_neighbor = [&](int id, const Vec3& p_W, const Vec3& v_track_W, double t_s, double coast_s) {
    const Vec3 p_now_W = p_W + v_track_W * std::min(in.t_s - t_s, coast_s);
    const Vec3 v_W = printed_velocity_ ? Vec3(v_track_W - 2.0 * own.v_W)  // printed eq. (2): v_j - 2 v_i
                                       : v_track_W;
    // In flight, a neighbor low once the take-off is over (landed, or held at the floor) is no one to
    // flock with, only one to keep apart from. (During the take-off window it flocks: about to climb.)
    const bool low = in.full_flight && !landing && in.t_s - swarm_start_t_s_ > kTakeoffWindow_s &&
                     p_now_W.z() < kGroundedBelow_m && own.p_W.z() > kGroundedBelow_m;
    Vec3 x_H = unrotate_yaw(own.yaw_rad, p_now_W - own.p_W);
    if (landing) x_H.z() = 0.0;
    list_.neighbors.push_back({x_H, unrotate_yaw(own.yaw_rad, v_W), !low});
    list_.ids.push_back(id);
  };
  for_each_track(std::numeric_limits<double>::infinity(), add_neighbor);
  if (in.full_flight) remember_grounded(own, landing);
  return list_;
}

void NeighborPerception::shift(const Vec3& shift_W) {
  filter_.shift(shift_W);
  tracker_.shift(shift_W);
  for (Grounded& g : grounded_) g.p_W += shift_W;
}

std::vector<NeighborPerception::Grounded>::iterator NeighborPerception::grounded(int id) {
  return std::find_if(grounded_.begin(), grounded_.end(), [&](const Grounded& g) { return g.id == id; });
}

void NeighborPerception::remember(int id, const Vec3& p_W) {
  auto it = grounded(id);
  if (it == grounded_.end()) grounded_.push_back({id, p_W});
  else it->p_W = p_W;
}

void NeighborPerception::forget_if_flying(int id, double z_W) {
  auto it = grounded(id);
  if (it != grounded_.end() && z_W > std::max(kAirborneAbove_m, it->p_W.z() + kClimbedBy_m)) grounded_.erase(it);
}

void NeighborPerception::remember_ground_bearing(int id, const Vec3& origin_W, const Vec3& bearing_W) {
  // One marker has no range, but the ground bounds it: a ray below the horizon ends where it meets the
  // ground (z = 0 of W), and a UAV on the ground seen from above shows one marker (its LEDs face
  // sideways). Remembered there as possibly landed; a false one only widens the landing's spacing.
  const double n = bearing_W.norm();
  if (!(n > 0.0) || bearing_W.z() >= 0.0 || origin_W.z() <= 0.0) return;
  const Vec3 u = bearing_W / n;
  const double r_m = origin_W.z() / -u.z();
  if (r_m > params_.uvdar->ranging.max_range_m) return;
  Vec3 p_W = origin_W + r_m * u;
  p_W.z() = 0.0;
  remember(id, p_W);
}

void NeighborPerception::remember_grounded(const OwnState& own, bool landing) {
  // Neighbors last seen low (landing, landed, or not yet taken off) or descending below us (landing: it
  // leaves our cameras' view downward long before it is low when it lands below us) are remembered
  // where they were seen. One seen flying (high, and higher than remembered: a landing UAV does not
  // climb) is forgotten: with UVDAR, by a fix with a range (update(); a track may be held high on
  // bearings alone), else by its track.
  auto consider = [&](int id, const Vec3& p_W, const Vec3& v_W) {
    const bool descending = v_W.z() < -kDescending_mps && p_W.z() < own.p_W.z() - kBelowUs_m;
    if (p_W.z() < kGroundedBelow_m || descending) remember(id, p_W);
    else if (!pipeline_) forget_if_flying(id, p_W.z());
  };
  for_each_track(0.0, [&](int id, const Vec3& p_W, const Vec3& v_W, double, double) { consider(id, p_W, v_W); });
  if (!landing) return;
  // While landing they count as neighbors (at our own height, like the others), unless tracked now
  // where they are remembered (within kSameNeighbor_m: the same UAV).
  const std::size_t tracked = list_.ids.size();
  for (const Grounded& g : grounded_) {
    Vec3 x_H = unrotate_yaw(own.yaw_rad, g.p_W - own.p_W);
    x_H.z() = 0.0;
    if (x_H.norm() > neighbor_radius_m_) continue;
    bool same = false;
    for (std::size_t k = 0; k < tracked && !same; ++k)
      same = list_.ids[k] == g.id && (list_.neighbors[k].x_m - x_H).norm() < kSameNeighbor_m;
    if (same) continue;
    list_.neighbors.push_back({x_H, Vec3::Zero()});
    list_.ids.push_back(g.id);
  }
}

void NeighborPerception::predict_H(double t_s, const OwnState& own, std::vector<Vec3>& out) const {
  out.clear();
  for_each_track(kScanTrackerCoast_s, [&](int, const Vec3& p_W, const Vec3& v_W, double track_t_s, double coast_s) {
    const Vec3 p_now_W = p_W + v_W * std::clamp(t_s - track_t_s, 0.0, coast_s);
    out.push_back(unrotate_yaw(own.yaw_rad, p_now_W - own.p_W));
  });
}

}  // namespace uvswarm::agent
