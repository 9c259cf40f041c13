// The standard lidar extraction benchmark (`uvswarm lidar-eval`, docs/lidar.md): random layouts
// (odd episodes: walls only; even: a forest of trunks with a few walls), scans from random level or
// slightly tilted poses with the default scanner (lidar::ScannerParams: 1600 beams, sigma 0.01 m,
// 1 % dropouts), the onboard extraction, and the comparison with the truth within `eval_range_m`.
//
// Truth, from the same pose cast without noise, beam by beam (which solid each beam hit):
//   a trunk counts when at least `min_truth_beams` beams hit it within eval_range_m;
//   a wall's *visible spans* are the runs of beams hitting its long faces (gaps of at most
//   max_gap_beams), clipped to the disk of radius eval_range_m; a span counts with >= min_truth_beams.
// Matches (the lidar issue): a circle whose centre is within 0.2 m and radius within 0.1 m of a trunk;
// a segment, clipped to the same disk, whose end points are within 0.3 m of a span's and whose
// direction is within 5 deg. Precision: matched outputs / outputs within eval_range_m (a circle: its
// surface; a segment: any part). Recall: counted truths matched / counted truths.
// Times: microseconds per scan of the extraction (and of the scanner model), measured in this run.
#pragma once

#include <cstdint>

#include <nlohmann/json.hpp>

#include "uvswarm/lidar/extraction.hpp"

namespace uvswarm::sim {

struct LidarEvalOptions {
  std::uint64_t seed = 1;
  int layouts = 60;             ///< Random layouts (half walls only, half forests with walls).
  int poses = 20;               ///< Scans per layout, each from a random pose.
  double eval_range_m = 10.0;   ///< Only what lies within this distance is scored, m.
  int min_truth_beams = 5;      ///< Fewest beams on a trunk or a span for it to count in recall.
  double max_tilt_rad = 0.05;   ///< Roll and pitch uniform in +-this, rad.
  lidar::ExtractorParams extraction;  ///< The extraction evaluated (default: the onboard one).
};

/// Runs the benchmark; returns the lidar_eval.json document (fields: docs/lidar.md).
nlohmann::json run_lidar_eval(const LidarEvalOptions& options);

}  // namespace uvswarm::sim
