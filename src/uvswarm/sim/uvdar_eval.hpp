// The standard UVDAR accuracy benchmark (`uvswarm uvdar-eval`): one static observer with the
// default camera pair, episodes of 10 targets with the default layout at random relative positions
// 2-15 m away (random relative yaw, elevation uniform in a band, by default +-20 deg), each circling the observer at constant
// distance so that its markers' image speed is one of 0.3, 1.5, 3, 6 px/frame; full rendering with noise
// (uv_sensor.hpp, renderer.hpp), the onboard pipeline (pipeline.hpp) and one NeighborFilter.
//
// Per target-frame (after the decoder's warm-up of `warmup_frames`):
//   detection: a *detectable* marker is a rendered blob whose peak reaches the detector threshold
//     outside the own-body mask; recall = detectable markers with a detected point within 2 px;
//     precision = detected points within 2 px of some rendered blob.
//   decoding: tracks seen this frame near (3 px) a true marker; id_accuracy = those decoded with the
//     right ID / those decoded; id_decode_rate = decoded / all of them.
//   ranging (fixes at `fix_every` frames, i.e. 20 Hz): errors of the fix of each target's ID against
//     the truth: distance, azimuth, elevation (in the observer's body frame), 3D position.
//   CRLB: for each fix, the Fisher information of the target's (p, yaw) from its detected markers
//     in each camera, with the pixel noise measured in this run (centroid error std of matched
//     detections), plus the prior information on yaw that the visible marker set carries (the
//     width w of the yaw interval giving that set; variance w^2 / 12): the Bayesian (van Trees)
//     bound of an estimator that marginalises yaw, as ranging.hpp does. crlb_ratio_distance =
//     RMSE(distance, 2-10 m) / sqrt(mean bound).
//   times: microseconds per camera frame of detection, decoding, ranging + tracking, and of one
//     plain pass summing the frame's bytes, all measured in this run.
#pragma once

#include <cstdint>

#include <nlohmann/json.hpp>

#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/uvdar/ranging.hpp"

namespace uvswarm::sim {

struct UvdarEvalOptions {
  std::uint64_t seed = 1;
  int episodes_per_speed = 6;  ///< Episodes for each of the four speeds.
  int targets = 10;            ///< Targets per episode.
  int frames = 72;             ///< Frames per episode.
  int warmup_frames = 24;      ///< Frames before scoring starts (decoder window).
  int fix_every = 3;           ///< Ranging every this many frames (60 fps / 3 = 20 Hz).
  double elevation_min_rad = -0.35;  ///< Targets' elevation band (uniform), rad: below -0.35 a neighbor
  double elevation_max_rad = 0.35;   ///< seen from above, e.g. one on the ground seen by a UAV landing.
  uvdar::RangingParams ranging;  ///< The onboard ranging (uvdar-eval --scenario: a scenario's).
  uvdar::FilterParams filter;    ///< The onboard neighbor filter (likewise).
};

/// Runs the benchmark; returns the uvdar_eval.json document (fields in the UVDAR issue, plus
/// "tracked" (the same metrics after the filter), "pixel_sigma_px", "target_frames", "speeds_px_per_frame").
nlohmann::json run_uvdar_eval(const UvdarEvalOptions& options);

}  // namespace uvswarm::sim
