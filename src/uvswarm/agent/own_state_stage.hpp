// Stage 1 of Onboard::step (the paper's figure 5, top): the own state. This tick's own state (the
// self-localization sample, or at the full flight level the onboard estimator's output) and a ring of
// the recent ones: a detection measured before this tick (latency, a camera frame's exposure) is
// placed with where the UAV was when it was measured, not where it is now.
#pragma once

#include <cstddef>
#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"

namespace uvswarm::agent {

struct OwnStateParams {
  double history_s = 1.0;       ///< Own states kept to place delayed detections, s (>= 0): the longest delay.
  double base_rate_hz = 100.0;  ///< Rate at which states are pushed (that of Onboard::step), Hz (> 0).
};

class OwnStateStage {
 public:
  explicit OwnStateStage(const OwnStateParams& params);

  /// Input: the own state at t_s (non-decreasing over calls). Output: that state, kept as own().
  const OwnState& push(double t_s, const OwnState& own);
  /// The odometry frame moved by shift_W (FlightStack::frame_shift_W): the states kept move with it.
  void shift(const Vec3& shift_W);
  /// This tick's own state.
  const OwnState& own() const { return own_; }
  /// The newest kept state not after t_s; the oldest kept if all are after it. Precondition: a push.
  const OwnState& own_at(double t_s) const;

 private:
  std::vector<double> t_s_;        // Ring buffer of own-state times,
  std::vector<OwnState> states_;   // and of the states.
  std::size_t next_ = 0, size_ = 0;
  OwnState own_;
};

}  // namespace uvswarm::agent
