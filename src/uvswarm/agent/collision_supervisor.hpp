// The optional decentralized collision-avoidance supervisor of REFERENCE §3 (the MRS system's): every
// UAV broadcasts its MPC's 40 predicted positions at 2 Hz; a UAV whose prediction comes within
// `horizontal_m` horizontally and `vertical_m` vertically of a higher-priority UAV's prediction at
// the same time yields: it climbs to that UAV's predicted altitude + `climb_m` and slows down.
//
// It communicates, so it breaks uvswarm's invariant on purpose and only when a scenario says so
// (`flight.collision_avoidance: true`; the summary reports `"communication": true`). find_conflict is
// the pure rule; Supervisor keeps the received messages, broadcasts and holds the manoeuvre, which
// command shaping applies to the model's velocity (command_shaping.hpp, step 1).
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "uvswarm/agent/command_shaping.hpp"
#include "uvswarm/agent/flight_stack.hpp"
#include "uvswarm/agent/sensor_frame.hpp"

namespace uvswarm::agent {

struct SupervisorParams {
  double horizontal_m = 5.0;   ///< Conflict: predicted horizontal distance below this, m (REFERENCE §3).
  double vertical_m = 2.9;     ///< ... and vertical distance below this, m.
  double climb_m = 3.0;        ///< The yielding UAV climbs to the other's altitude + this, m.
  double slow_factor = 0.5;    ///< ... with its horizontal velocity scaled by this (ours: REFERENCE says "slows down").
  double hold_s = 2.0;         ///< A manoeuvre lasts this long after the last conflict found, s (ours).
  double message_timeout_s = 1.5;  ///< Messages older than this are ignored, s (three broadcast periods).
  double broadcast_period_s = 0.5;  ///< 2 Hz.
};

struct Conflict {
  bool found = false;
  double other_z_m = 0.0;  ///< The other UAV's predicted altitude at the first conflicting time, m.
  double t_s = 0.0;        ///< That time, s.
};

/// The first time at which `own`'s prediction conflicts with `other`'s (both in W; points matched by
/// their predicted times, the nearer of the other's points). Only a sender with the smaller number
/// has priority: returns no conflict when other.sender > own.sender or they are the same UAV.
Conflict find_conflict(const PredictionMessage& own, const PredictionMessage& other, const SupervisorParams& p);

/// Input of every tick.
struct SupervisorInput {
  double t_s = 0.0;                           ///< Now, s.
  std::span<const PredictionMessage> radio;   ///< Messages received this tick (SensorFrame::radio).
  const FlightStack* flight = nullptr;        ///< Our MPC's prediction and flight phase (null: no flight stack).
};

/// The supervisor of one UAV: the latest message heard from each other UAV, its own broadcast (while
/// swarming, every broadcast_period_s), and the manoeuvre in force: once a higher-priority UAV's
/// prediction conflicts with ours (not while landing), yield for hold_s after the last conflict.
class Supervisor {
 public:
  Supervisor(const SupervisorParams& params, int radio_id);

  void update(const SupervisorInput& in);
  /// Output: the manoeuvre in force at t_s (none while landing).
  std::optional<Yield> yield(double t_s, bool landing) const;

  /// The message broadcast at the last update (null when none was due).
  const PredictionMessage* broadcast() const { return broadcast_fresh_ ? &broadcast_ : nullptr; }
  /// Avoidance manoeuvres started (conflicts after a quiet spell), and whether one is on.
  long manoeuvres() const { return manoeuvres_; }
  bool avoiding(double t_s) const { return t_s < avoid_until_s_; }

 private:
  SupervisorParams params_;
  int radio_id_;
  std::vector<PredictionMessage> heard_;
  PredictionMessage broadcast_;
  bool broadcast_fresh_ = false;
  double next_broadcast_t_s_ = -1.0;
  double avoid_until_s_ = -1.0;
  double avoid_z_m_ = 0.0;
  long manoeuvres_ = 0;
};

}  // namespace uvswarm::agent
