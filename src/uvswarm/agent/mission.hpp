// Stage 4 of Onboard::step (figure 5): the mission. The goal sequence (the current goal, when to move
// on to the next) and, at the full flight level, its part in the flight's phases: the take-off
// altitude, and landing once the final goal was reached and dwelt at. Updated at the model's steps.
//
// Rules (each with its reason; measurements in docs/flight.md, "Why the onboard rules are what they are"):
//  - A goal is entered once the own estimate is goal_margin_m inside goal_radius_m (but at least half
//    the radius): the goal counts from the truth, and the estimate is off by the navigation error.
//  - Moving on from an intermediate goal takes goal_dwell_s from entering it, spent within the full
//    radius (a UAV at the edge of the crowd there stays counted while it jostles; leaving the radius
//    restarts it), so the UAVs behind get there too before the first one leaves. The dwell lasts on
//    while we still get closer (by kDwellCloser_m within the last third of it; at most kDwellMaxFactor
//    times as long): a UAV still on its way in goes on in, deeper than its estimate's error.
//  - The last goal is reached on entering; the landing follows the plain dwell, held within the margin
//    (landing at the edge would leave the truth outside more often; prolonging it there would keep the
//    crowd hovering, pressed together).
//  - While landing the goal is the UAV's own landing pad (landing_pad_offset), a spot of its own: it
//    flies there at its height and descends once within half the pads' spacing of it (over_pad,
//    then descending()); without a pad there is no goal, it descends at once, and the model only
//    keeps the UAVs apart. Why pads: a UAV on the ground is seen from the cruise altitude only 6-12 m
//    away (its LEDs face sideways; the cameras see down to about 50 deg below the horizon), so one
//    arriving late cannot find the free spots among the landed ones by looking. The pad is the UAV's
//    own mission (its index, like its LED code), not communication; it lies in the UAV's own GNSS
//    frame, so the spacing must cover two independent biases (docs/flight.md).
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"

namespace uvswarm::agent {

struct MissionParams {
  std::vector<Vec3> goals_W;        ///< Goal sequence in the odometry frame (may be empty), m.
  double goal_radius_m = 3.0;       ///< A goal counts as reached within this distance, m (> 0).
  double goal_margin_m = 0.0;       ///< A goal is entered only this much inside goal_radius_m, m (>= 0).
  double goal_dwell_s = 3.0;        ///< Time from entering a goal before moving on (or landing), s (>= 0).
  double takeoff_altitude_m = 5.0;  ///< Full flight: the height to climb to before swarming (the start altitude), m.
  /// Full flight: the landing heads for this UAV's own pad, the final goal + this (horizontal) offset, m
  /// (none: it lands where the dwell ended).
  std::optional<Vec3> landing_pad_offset_W;
  /// The landing descends once the UAV is this close to its pad (horizontally, by its estimate), m:
  /// half the pads' spacing, nearer to its own pad than to any other.
  double landing_pad_radius_m = 2.0;
};

/// Input of a model step.
struct MissionInput {
  double t_s = 0.0;       ///< Now, s.
  const OwnState& own;    ///< The own state now.
  bool landing = false;   ///< Full flight: we are landing (no goal).
};

/// Output of a model step: the goal to head for.
struct MissionOutput {
  bool has_goal = false;         ///< False without goals and while landing.
  Vec3 goal_W = Vec3::Zero();    ///< The current goal, in W, m (valid when has_goal).
  Vec3 goal_H = Vec3::Zero();    ///< The same relative to us, in H, m (zero without a goal).
};

/// The offset of pad `index` (>= 0) from the final goal: the points of a hexagonal lattice of spacing
/// `spacing_m`, ring by ring (0: the goal itself; 1-6: the first ring; ...), so any two pads are at
/// least spacing_m apart, m.
Vec3 landing_pad_offset(int index, double spacing_m);

class Mission {
 public:
  explicit Mission(MissionParams params) : params_(std::move(params)) {}

  /// Advances the goal sequence; returns the goal to head for.
  MissionOutput update(const MissionInput& in);
  /// The final goal was reached and dwelt at: time to land (checked every tick).
  bool landing_due(double t_s) const {
    return final_reached_ && entered_t_s_ >= 0.0 && t_s - entered_t_s_ >= params_.goal_dwell_s;
  }

  /// The failsafe: no pad (the landing descends at once, where the UAV is).
  void land_here() { params_.landing_pad_offset_W.reset(); }
  /// Within landing_pad_radius_m of the pad (always without one).
  bool over_pad(const OwnState& own) const;
  /// The landing descends: it has been over its pad at a model step since it started (latched, so
  /// that the neighbors it then keeps apart from cannot push it back into waiting).
  bool descending() const { return descending_; }

  const MissionParams& params() const { return params_; }
  /// Index of the goal the agent is heading to (== goals.size() - 1 once the last is reached).
  int goal_index() const { return goal_index_; }
  /// True once the last goal was reached (never without goals).
  bool final_goal_reached() const { return final_reached_; }

  /// The dwell at an intermediate goal lasts on while we get this much closer within a third of it, m,
  static constexpr double kDwellCloser_m = 0.1;
  /// and at most this many times as long.
  static constexpr double kDwellMaxFactor = 3.0;

 private:
  bool dwelt(double t_s) const;  // The dwell at the current (intermediate) goal is over.
  Vec3 pad_W() const;            // The landing pad, at the final goal's altitude (needs a pad and goals).

  MissionParams params_;
  int goal_index_ = 0;
  double entered_t_s_ = -1.0;  // When we entered the current goal (-1: outside), s.
  double closest_m_ = 0.0;     // Our closest estimated distance to it since then, m,
  double closer_t_s_ = -1.0;   // and when it last improved by kDwellCloser_m, s.
  bool final_reached_ = false;
  bool descending_ = false;
};

}  // namespace uvswarm::agent
