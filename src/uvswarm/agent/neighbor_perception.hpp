// Stage 2 of Onboard::step (figure 5): neighbor perception. This UAV's detections of its neighbors
// become tracks in its odometry frame W (which absorbs its own motion), and at each model step the
// tracks become the model's neighbor list, in H, with the IDs they were perceived under.
//
// The source is one of:
//  - direct localization (the ideal and noisy levels: SensorFrame::neighbors): each detection is
//    placed with the own state at its measurement time and folded into a NeighborTracker;
//  - UVDAR (params.uvdar set: the uvdar and uvdar-points levels): every fresh camera frame goes into
//    a uvdar::Pipeline; its fixes, at uvdar_rate_hz, placed in W with the own state at the frames'
//    time, into a uvdar::NeighborFilter (a one-marker fix counts as bearing-only: its ray in W); the
//    filter's confirmed tracks are the neighbors (SensorFrame::neighbors and the tracker go unused).
// A track not refreshed is predicted along its velocity: a UVDAR track for at most uvdar_coast_s,
// then held where it was last believed to be, as a neighbor hidden by a trunk stays where it was.
//
// At the full flight level (input full_flight) two rules about UAVs on the ground, whose LEDs and
// position the cameras lose once they are below them:
//  - while flying, a neighbor on the ground after the take-off window (it has landed) only separates
//    (Neighbor::flock false): its cohesion would hold us over it, far from our goal;
//  - neighbors last seen low or descending below us are remembered where they were seen (a landed UAV
//    stays put), and while landing they count, at our own height, so the swarm spreads apart before it
//    touches down. With UVDAR, one seen as a single marker on a ray below the horizon is remembered
//    where the ray meets the ground: a UAV on the ground seen from the cruise altitude shows one
//    marker (its LEDs face sideways), which the bearing's range prior would place metres up; one
//    seen flying by a fix with a range (high, and higher than remembered: landing never climbs) is
//    forgotten.
// While landing every neighbor is taken at our own height, for the same reason.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "uvswarm/agent/neighbor_tracker.hpp"
#include "uvswarm/agent/own_state_stage.hpp"
#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/swarm/model.hpp"
#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/uvdar/pipeline.hpp"

namespace uvswarm::agent {

struct NeighborPerceptionParams {
  TrackerParams tracker;  ///< Direct localization: the tracks' filter.
  /// UVDAR onboard: the frames in SensorFrame::uv go through this pipeline, its fixes through
  /// `uvdar_filter`. Null: direct localization. Shared and immutable: every agent of a swarm uses the
  /// same one, and a pointer keeps the per-agent state small (docs/ARCHITECTURE.md §3).
  std::shared_ptr<const uvdar::PipelineConfig> uvdar;
  uvdar::FilterParams uvdar_filter;
  double uvdar_rate_hz = 10.0;  ///< Rate of UVDAR fixes (lambda), Hz (> 0).
  /// A UVDAR track not refreshed is predicted along its velocity for at most this long, then held
  /// (until the filter's timeout drops it), s (>= 0): a hidden neighbor stays an obstacle without
  /// drifting away on a noisy velocity.
  double uvdar_coast_s = 0.5;
  /// The cameras are fixed to the body (true: their fixes are tilted with it and taken to H with the
  /// own AHRS tilt, OwnState::R_HB) or on a level, stabilized mount (false).
  bool uvdar_body_fixed = false;
};

/// Input of every tick.
struct NeighborInput {
  const SensorFrame& frame;          ///< Its neighbors (direct localization) or uv frames (UVDAR).
  const OwnStateStage& own;          ///< The own state now and at the detections' times.
  bool swarming = false;             ///< Full flight: the swarm model drives the UAV (take-off over).
};

/// Input of a model step.
struct NeighborListInput {
  double t_s = 0.0;                  ///< Now, s.
  const OwnState& own;               ///< The own state now.
  bool full_flight = false;          ///< The ground rules above apply.
  bool landing = false;              ///< Full flight: we are landing.
};

/// Output of a model step: the model's neighbors.
struct NeighborList {
  std::vector<swarm::Neighbor> neighbors;  ///< In H (x_ij, and v_ij as ModelParams::neighbor_velocity reads it).
  std::vector<int> ids;                    ///< The ID each was perceived under (parallel to neighbors).
};

/// The ground bounds every ray below the horizon: a fix z_W seen from origin_W (both in W, the ground
/// at z = 0) that lies beneath it is taken back along its ray to the ground (a one-marker fix sits at
/// the ranging's 8 m prior, a two-marker range of a UAV seen from above can be twice too far); any
/// other fix is returned as it is.
Vec3 bound_by_ground(const Vec3& origin_W, const Vec3& z_W);

class NeighborPerception {
 public:
  /// `model`: the swarm model's observation radius R_n and its reading of neighbor velocities.
  NeighborPerception(const NeighborPerceptionParams& params, const swarm::ModelParams& model);

  /// Folds this tick's detections (or camera frames) into the tracks; drops stale tracks.
  void update(const NeighborInput& in);
  /// The odometry frame moved by shift_W: the tracks and the remembered landed neighbors move with it.
  void shift(const Vec3& shift_W);
  /// The model's neighbor list now (kept as last_list()).
  const NeighborList& list(const NeighborListInput& in);
  /// The tracked neighbors' positions predicted to t_s (coasting as above; direct-localization tracks
  /// for at most 1 s), relative to `own`, in H: the laser's returns from them are not obstacles.
  void predict_H(double t_s, const OwnState& own, std::vector<Vec3>& out) const;

  const NeighborList& last_list() const { return list_; }
  /// The UVDAR pipeline and its neighbor filter (null / empty without UVDAR).
  const uvdar::Pipeline* uvdar_pipeline() const { return pipeline_.get(); }
  const uvdar::NeighborFilter& uvdar_filter() const { return filter_; }

 private:
  // Calls f(id, p_W, v_W, t_s, coast_s) for each track the agent trusts: the UVDAR filter's confirmed
  // tracks (coasting uvdar_coast_s), else the direct-localization tracker's (tracker_coast_s).
  template <class F>
  void for_each_track(double tracker_coast_s, F&& f) const;
  void remember_grounded(const OwnState& own, bool landing);
  void remember_ground_bearing(int id, const Vec3& origin_W, const Vec3& bearing_W);
  void remember(int id, const Vec3& p_W);
  void forget_if_flying(int id, double z_W);  // Seen at height z_W: forgotten if that is flying.

  NeighborPerceptionParams params_;
  bool printed_velocity_;      // ModelParams::neighbor_velocity == kPrinted.
  double neighbor_radius_m_;   // R_n.
  NeighborTracker tracker_;
  std::unique_ptr<uvdar::Pipeline> pipeline_;
  uvdar::NeighborFilter filter_;
  double next_uvdar_t_s_ = -1.0;
  double swarm_start_t_s_ = -1.0;  // When we started swarming (full flight; -1: not yet), s.
  struct Grounded {
    int id;
    Vec3 p_W;
  };
  std::vector<Grounded> grounded_;  // Neighbors seen low or descending (full flight).
  std::vector<Grounded>::iterator grounded(int id);  // Its entry in grounded_, or end().
  NeighborList list_;
};

}  // namespace uvswarm::agent
