#include "uvswarm/agent/own_state_stage.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::agent {

OwnStateStage::OwnStateStage(const OwnStateParams& p) {
  UVSWARM_CHECK(p.base_rate_hz > 0.0 && p.history_s >= 0.0, "positive base rate, non-negative history");
  const auto n = static_cast<std::size_t>(std::ceil(p.history_s * p.base_rate_hz)) + 2;
  t_s_.assign(n, -1e300);
  states_.assign(n, OwnState{});
}

const OwnState& OwnStateStage::push(double t_s, const OwnState& own) {
  own_ = own;
  t_s_[next_] = t_s;
  states_[next_] = own;
  next_ = (next_ + 1) % states_.size();
  size_ = std::min(size_ + 1, states_.size());
  return own_;
}

const OwnState& OwnStateStage::own_at(double t_s) const {
  const std::size_t n = states_.size();
  std::size_t best = (next_ + n - 1) % n;
  for (std::size_t k = 0; k < size_; ++k) {
    const std::size_t i = (next_ + n - 1 - k) % n;
    best = i;
    if (t_s_[i] <= t_s + 1e-9) break;
  }
  return states_[best];
}

void OwnStateStage::shift(const Vec3& shift_W) {
  for (OwnState& s : states_) s.p_W += shift_W;
}

}  // namespace uvswarm::agent
