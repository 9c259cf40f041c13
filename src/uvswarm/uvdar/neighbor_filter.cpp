#include "uvswarm/uvdar/neighbor_filter.hpp"

#include <Eigen/Dense>
#include <algorithm>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::uvdar {

namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

void start(NeighborTrack& t, const Vec3& z, const Mat3& R, double t_s, double speed_sigma) {
  t.p_W = z;
  t.v_W.setZero();
  t.P.setZero();
  t.P.topLeftCorner<3, 3>() = R;
  t.P.bottomRightCorner<3, 3>() = Mat3::Identity() * speed_sigma * speed_sigma;
  t.t_s = t_s;
  t.hits = 1;
  t.rejections = 0;
}
}  // namespace

NeighborFilter::NeighborFilter(FilterParams params) : params_(params) {
  UVSWARM_CHECK(params_.accel_sigma_mps2 > 0.0 && params_.timeout_s > 0.0 && params_.confirm_hits >= 1 &&
                    params_.gate_chi2 > 0.0 && params_.max_speed_mps > 0.0,
                "filter params");
}

void NeighborFilter::update(int id, const Vec3& z_W, const Mat3& R_W_fix, double t_s, bool decisive, const Vec3& bearing_W) {
  if (!z_W.allFinite() || !R_W_fix.allFinite() || !bearing_W.allFinite()) return;
  // A bearing-only fix updates an existing track only across its ray: its range is the ranging's
  // prior, the same for every such fix, not a measurement (repeated, it would drag the track out to
  // the prior range). Along the ray its variance is taken as kNoRange_m^2.
  Mat3 R_W = R_W_fix;
  const double bearing_norm = bearing_W.norm();
  auto it = std::find_if(tracks_.begin(), tracks_.end(), [&](const NeighborTrack& t) { return t.id == id; });
  if (it == tracks_.end()) {
    NeighborTrack t;
    t.id = id;
    start(t, z_W, R_W, t_s, params_.initial_speed_sigma_mps);
    tracks_.push_back(t);
    return;
  }
  NeighborTrack& t = *it;
  if (bearing_norm > 0.0) {
    constexpr double kNoRange_m = 1000.0;
    const Vec3 u = bearing_W / bearing_norm;
    const Mat3 across = Mat3::Identity() - u * u.transpose();
    R_W = across * R_W_fix * across + kNoRange_m * kNoRange_m * u * u.transpose();
  }
  // Predict to t_s.
  const double dt = std::max(0.0, t_s - t.t_s);
  Vec3 p = t.p_W + t.v_W * dt;
  Mat6 F = Mat6::Identity();
  F.topRightCorner<3, 3>() = Mat3::Identity() * dt;
  const double q = params_.accel_sigma_mps2 * params_.accel_sigma_mps2;
  Mat6 Q = Mat6::Zero();
  Q.topLeftCorner<3, 3>() = Mat3::Identity() * (q * dt * dt * dt / 3.0);
  Q.topRightCorner<3, 3>() = Mat3::Identity() * (q * dt * dt / 2.0);
  Q.bottomLeftCorner<3, 3>() = Mat3::Identity() * (q * dt * dt / 2.0);
  Q.bottomRightCorner<3, 3>() = Mat3::Identity() * (q * dt);
  Mat6 P = F * t.P * F.transpose() + Q;
  // Update with the position fix.
  const Vec3 r = z_W - p;
  const Mat3 S = P.topLeftCorner<3, 3>() + R_W;
  const Eigen::LDLT<Mat3> S_ldlt(S);
  const double d2 = r.dot(S_ldlt.solve(r));
  if (!(d2 <= params_.gate_chi2)) {
    // A bearing-only fix neither restarts a track nor counts toward a restart: restarted there, the
    // track would take the ranging's prior range. Without fixes that pass, the track grows uncertain
    // across the ray until they do, or times out.
    if (bearing_norm > 0.0) return;
    // A restarted track keeps its confirmation: the ID was right, the old track was not, and the
    // neighbor must not vanish from the model while the new track builds up (a UAV closing in).
    const int hits = t.hits;
    if (decisive && params_.decisive_reset) {
      start(t, z_W, R_W_fix, t_s, params_.initial_speed_sigma_mps);
      t.hits = std::max(hits, params_.confirm_hits);
    } else if (++t.rejections >= params_.reset_after_rejections) {
      start(t, z_W, R_W_fix, t_s, params_.initial_speed_sigma_mps);
      t.hits = hits;
    }
    return;
  }
  const Mat36 PHt = P.topRows<3>();  // (P H^T)^T with H = [I 0]
  const Eigen::Matrix<double, 6, 3> K = S_ldlt.solve(PHt).transpose();
  Eigen::Matrix<double, 6, 1> x;
  x << p, t.v_W + Vec3::Zero();
  x += K * r;
  P = P - K * PHt;
  P = 0.5 * (P + P.transpose());
  t.p_W = x.head<3>();
  t.v_W = x.tail<3>();
  const double speed = t.v_W.norm();
  if (speed > params_.max_speed_mps) t.v_W *= params_.max_speed_mps / speed;
  t.P = P;
  t.t_s = t_s;
  ++t.hits;
  t.rejections = 0;
}

void NeighborFilter::prune(double now_s) {
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const NeighborTrack& t) { return now_s - t.t_s > params_.timeout_s; }),
                tracks_.end());
}

}  // namespace uvswarm::uvdar
