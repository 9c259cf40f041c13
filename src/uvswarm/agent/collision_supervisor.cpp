#include "uvswarm/agent/collision_supervisor.hpp"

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

}  // namespace uvswarm::agent
