#include "uvswarm/agent/collision_supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace uvswarm::agent {

Conflict find_conflict(const PredictionMessage& own, const PredictionMessage& other, const SupervisorParams& p) {
  Conflict c;
  if (other.sender < 0 || other.sender >= own.sender) return c;
  constexpr int n = PredictionMessage::kPoints;
  constexpr double step = PredictionMessage::kStep_s;
  for (int k = 0; k < n; ++k) {
    const double t = own.t_s + (k + 1) * step;
    const long j = std::lround((t - other.t_s) / step) - 1;
    if (j < 0 || j >= n) continue;
    const Vec3& a = own.p_W[static_cast<std::size_t>(k)];
    const Vec3& b = other.p_W[static_cast<std::size_t>(j)];
    if ((a - b).head<2>().norm() < p.horizontal_m && std::abs(a.z() - b.z()) < p.vertical_m) {
      c.found = true;
      c.other_z_m = b.z();
      c.t_s = t;
      return c;
    }
  }
  return c;
}

Supervisor::Supervisor(const SupervisorParams& params, int radio_id) : params_(params), radio_id_(radio_id) {
  heard_.reserve(64);
}

void Supervisor::update(const SupervisorInput& in) {
  const SupervisorParams& p = params_;
  for (const PredictionMessage& m : in.radio) {
    if (m.sender == radio_id_) continue;
    auto it = std::find_if(heard_.begin(), heard_.end(), [&](const PredictionMessage& h) { return h.sender == m.sender; });
    if (it == heard_.end()) heard_.push_back(m);
    else if (m.t_s >= it->t_s) *it = m;
  }
  broadcast_fresh_ = false;
  const FlightStack* flight = in.flight;
  if (!flight || !flight->swarming() || in.t_s + 1e-9 < next_broadcast_t_s_) return;
  broadcast_.sender = radio_id_;
  broadcast_.t_s = in.t_s;
  flight->predict_positions(PredictionMessage::kStep_s, broadcast_.p_W);
  broadcast_fresh_ = true;
  next_broadcast_t_s_ = in.t_s + p.broadcast_period_s;
  if (flight->landing()) return;
  for (const PredictionMessage& m : heard_) {
    if (in.t_s - m.t_s > p.message_timeout_s) continue;
    const Conflict c = find_conflict(broadcast_, m, p);
    if (!c.found) continue;
    if (!avoiding(in.t_s)) {
      ++manoeuvres_;
      avoid_z_m_ = c.other_z_m + p.climb_m;
    } else {
      avoid_z_m_ = std::max(avoid_z_m_, c.other_z_m + p.climb_m);
    }
    avoid_until_s_ = in.t_s + p.hold_s;
  }
}

std::optional<Yield> Supervisor::yield(double t_s, bool landing) const {
  if (!avoiding(t_s) || landing) return std::nullopt;
  return Yield{params_.slow_factor, avoid_z_m_};
}

}  // namespace uvswarm::agent
