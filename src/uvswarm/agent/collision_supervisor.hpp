// The optional decentralized collision-avoidance supervisor of REFERENCE §3 (the MRS system's): every
// UAV broadcasts its MPC's 40 predicted positions at 2 Hz; a UAV whose prediction comes within
// `horizontal_m` horizontally and `vertical_m` vertically of a higher-priority UAV's prediction at
// the same time yields: it climbs to that UAV's predicted altitude + `climb_m` and slows down.
//
// It communicates, so it breaks uvswarm's invariant on purpose and only when a scenario says so
// (`flight.collision_avoidance: true`; the summary reports `"communication": true`). Pure functions
// here; Onboard keeps the received messages and applies the manoeuvre to its command.
#pragma once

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

}  // namespace uvswarm::agent
