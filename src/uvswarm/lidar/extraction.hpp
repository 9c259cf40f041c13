// Obstacle extraction from one 2D laser scan (REFERENCE §4, after Przybyła's obstacle_detector;
// docs/lidar.md gives the method and where every default comes from). Used by the agent: it needs
// the scan, the UAV's height above the ground and its own neighbor estimates, nothing of the world.
//
// Pipeline, all in the heading frame H (points are the beams' hits rotated by R_HL and projected on
// H's xy plane, so a tilted scan still yields the footprints of vertical obstacles):
//   0. validate: NaN, +-inf, finite values outside [range_min, range_max) are not points (counted);
//      hits of descending beams lower than ground_clearance_m above the ground are the ground
//      (dropped, counted); more invalid beams than garbage_fraction, or a bad header: garbage;
//   1. group angle-ordered points: a point joins the previous one's group if it is within
//      d_group + gap * r sin(dtheta) / sin(lambda - dtheta) (gap = beam steps between them, at most
//      max_gap_beams + 1; lambda = 90 deg - group_max_incidence: the spacing of points on a surface
//      seen at that incidence, the adaptive breakpoint rule of Borges & Aldon 2004), or if it
//      continues the line of the three linked points before (or after) it within
//      grazing_tolerance_m, up to grazing_max_step_m away (a wall at grazing incidence);
//   2. neighbors: a small group (extent <= neighbor_max_extent_m) with a point within neighbor_gate_m
//      of a tracked neighbor estimate (and |dz| <= neighbor_max_dz_m) is that neighbor: dropped;
//   3. circles: a group no wider than 2 r_max that is not flat (line rms > flat_rms_m) gets an
//      algebraic least-squares circle (Kasa) refined by Gauss-Newton on the geometric distance;
//      accepted when r_min <= r <= r_max, rms <= circle_max_rms_m, rms <= circle_line_rms_ratio x
//      the line fit's rms, and its centre lies behind the points. With CircleMethod::kChord an
//      accepted group becomes the L/sqrt(3) circle instead. A group too short for a fit
//      (< min_points points) becomes the L/sqrt(3) circle;
//   4. split (iterative end-point chord split at the farthest point beyond d_split + r * dtheta,
//      each part keeping >= min_points) and total-least-squares segments; a part no longer than
//      2 r_max that is not flat gets the circle test of step 3 (a wall's rounded end, a trunk
//      touching a wall in the scan);
//   5. merge consecutive segments whose ends are within merge_gap_m and whose four end points lie
//      within merge_spread_m of the merged fit;
//   6. merge overlapping circles (centre distance < r1 + r2) into their enclosing circle.
// Each output carries the points it came from (labels(): per point, which output owns it).
//
// No allocation once warm: every buffer is reserved at construction for `reserve_beams` beams and
// keeps its capacity. Never throws; faults are counted in ScanStats.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "uvswarm/geometry/types.hpp"
#include "uvswarm/lidar/scan.hpp"

namespace uvswarm::lidar {

using geometry::Vec2;
using geometry::Vec3;

enum class CircleMethod {
  kFit,    ///< Algebraic least squares (Kasa) + geometric Gauss-Newton refinement.
  kChord,  ///< obstacle_detector's rule: radius L/sqrt(3), centre r/2 behind the chord's midpoint.
};

struct ExtractorParams {
  int min_points = 5;                  ///< N_min: fewest points of a segment or a fitted circle.
  double group_distance_m = 0.1;       ///< d_group, m.
  double group_max_incidence_deg = 80.0;  ///< Surfaces seen up to this incidence stay one group, deg (< 90).
  int max_gap_beams = 3;               ///< Invalid beams tolerated inside a group.
  double split_distance_m = 0.2;       ///< d_split, m.
  double merge_gap_m = 0.2;            ///< Segments merge when their facing end points are this close, m.
  double merge_spread_m = 0.2;         ///< ... and their end points lie this close to the merged line, m.
  double circle_max_radius_m = 0.6;    ///< r_max, m (trunks up to 0.35 m in the paper's forests).
  double circle_min_radius_m = 0.02;   ///< Smallest fitted radius accepted, m.
  double circle_max_rms_m = 0.03;      ///< Largest rms distance of the points from a fitted circle, m (3 sigma).
  double flat_rms_m = 0.007;           ///< A group whose line fit is within this rms is flat (a wall): no circle, m (0.7 sigma).
  double circle_line_rms_ratio = 0.8;  ///< A circle must fit with at most this fraction of the line fit's rms, -.
  double grazing_max_step_m = 3.0;     ///< A point continuing a group's line joins up to this far away, m.
  double grazing_tolerance_m = 0.03;   ///< ... when within this (per metre of step: 1 + step) of that line, m.
  int circle_refine_iterations = 4;    ///< Gauss-Newton steps after the algebraic fit (0: algebraic only).
  CircleMethod circle_method = CircleMethod::kFit;
  double chord_circle_enlarge_m = 0.0; ///< Added to L/sqrt(3) circles (obstacle_detector: 0.25), m.
  double ground_clearance_m = 0.3;     ///< Hits lower than this above the ground are the ground, m.
  double neighbor_gate_m = 0.8;        ///< Group point to neighbor estimate distance (horizontal), m.
  double neighbor_max_extent_m = 1.0;  ///< Only groups at most this wide can be a neighbor, m.
  double neighbor_max_dz_m = 1.0;      ///< Neighbor estimates further above/below are ignored, m.
  double garbage_fraction = 0.5;       ///< A scan with more invalid beams than this fraction is garbage, [0, 1].
  int reserve_beams = 2048;            ///< Buffers reserved at construction (beams per scan).
};

/// A circle obstacle found in the scan.
struct ExtractedCircle {
  Vec3 c_H = Vec3::Zero();  ///< Centre relative to the UAV, in H (z = 0), m.
  double radius_m = 0.0;    ///< Radius, m.
  bool fitted = false;      ///< True: least-squares fit; false: the L/sqrt(3) rule.
  double rms_m = 0.0;       ///< Rms distance of its points from the circle, m.
  int points = 0;           ///< How many points it came from.
  int first_point = 0;      ///< Its first and last point in Extractor::points() (labels() is exact).
  int last_point = 0;
};

/// A line segment found in the scan.
struct ExtractedSegment {
  Vec3 a_H = Vec3::Zero();          ///< End point of the first beam, in H (z = 0), m.
  Vec3 b_H = Vec3::Zero();          ///< End point of the last beam, in H (z = 0), m.
  Vec3 n_H = Vec3::UnitX();         ///< Unit normal in H, from the line toward the UAV.
  Vec3 p_nearest_H = Vec3::Zero();  ///< Point of the segment nearest to the UAV, in H, m.
  double rms_m = 0.0;               ///< Rms distance of its points from the line, m.
  int points = 0;                   ///< How many points it came from.
  int first_point = 0;              ///< First and last point in Extractor::points() (may wrap; labels() is exact).
  int last_point = 0;
};

/// One valid hit of the scan, in H.
struct ScanPoint {
  Vec2 p_H = Vec2::Zero();  ///< Position in H's xy plane, m.
  double range_m = 0.0;     ///< Measured range, m.
  int beam = 0;             ///< Beam index in the scan.
};

/// Who a point went to (labels()): an output's index (>= 0, see kind) or none.
struct PointLabel {
  enum Kind : std::int8_t { kNone, kCircle, kSegment, kNeighbor } kind = kNone;
  int index = -1;  ///< Index into circles() or segments() (kCircle, kSegment).
};

/// What one extraction saw (every count per scan).
struct ScanStats {
  int beams = 0;           ///< Beams in the scan.
  int points = 0;          ///< Valid hits used.
  int nan = 0;             ///< NaN ranges.
  int too_close = 0;       ///< -inf, or finite below range_min.
  int no_return = 0;       ///< +inf.
  int out_of_range = 0;    ///< Finite at or beyond range_max (a saturated or broken driver value).
  int ground = 0;          ///< Hits on the ground (dropped).
  int neighbor_groups = 0; ///< Groups dropped as tracked neighbors.
  bool garbage = false;    ///< The scan was unusable: bad header, or nan + too_close + out_of_range > garbage_fraction * beams.
};

class Extractor {
 public:
  explicit Extractor(const ExtractorParams& params = {});

  /// Extracts circles and segments from `scan`. `height_m`: the laser's height above the ground
  /// (for the ground filter; +inf to keep every hit). `neighbors_H`: tracked neighbor positions
  /// relative to the UAV, in H. Outputs stay valid until the next call. A garbage scan yields no
  /// output (stats().garbage).
  const ScanStats& extract(const LaserScan& scan, double height_m, std::span<const Vec3> neighbors_H) {
    return extract(scan, scan.roll_rad, scan.pitch_rad, height_m, neighbors_H);
  }
  /// The same with the laser's tilt given (roll, pitch of L in H, rad) in place of the scan's fields:
  /// onboard, the attitude comes from the UAV's own AHRS.
  const ScanStats& extract(const LaserScan& scan, double roll_rad, double pitch_rad, double height_m,
                           std::span<const Vec3> neighbors_H);

  const std::vector<ExtractedCircle>& circles() const { return circles_; }
  const std::vector<ExtractedSegment>& segments() const { return segments_; }
  const std::vector<ScanPoint>& points() const { return points_; }
  const std::vector<PointLabel>& labels() const { return labels_; }
  const ScanStats& stats() const { return stats_; }
  const ExtractorParams& params() const { return params_; }

 private:
  // Running sums of points for least-squares lines (about a reference point, for conditioning).
  struct Moments {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    void add(const Vec2& p);
    void add(const Moments& m);
  };
  struct Part {       // A segment before merging: points [first, last] of points_.
    int first, last;
    Moments m;
    int merged_into;  // Index into segments_.
  };
  void classify_group(int first, int last);
  bool try_circle(int first, int last, const Moments& m);  // Circle test; pushes the circle when it passes.
  void push_circle(int first, int last, ExtractedCircle& circle);
  bool fit_circle(int first, int last, ExtractedCircle& out) const;
  void chord_circle(int first, int last, ExtractedCircle& out) const;
  void split(int first, int last);
  void merge_segments();
  void merge_circles();
  double join_distance(double range_m, int gap_beams) const;

  ExtractorParams params_;
  double dtheta_ = 0.0;                 // Angular step of the current scan, rad.
  double join_per_m_ = 0.0;             // Join distance per metre of range per beam step.
  Vec2 ref_ = Vec2::Zero();             // Reference point of Moments (the UAV: H's origin).
  std::span<const Vec3> neighbors_H_;
  std::vector<ScanPoint> raw_, points_; // Valid hits in beam order; then rotated to start at a group gap.
  std::vector<PointLabel> labels_;
  std::vector<char> links_;                 // Per point: joins the previous one.
  std::vector<std::pair<int, int>> stack_;  // Split work list.
  std::vector<Part> parts_;
  std::vector<ExtractedCircle> circles_;
  std::vector<ExtractedSegment> segments_;
  std::vector<int> circle_merged_;          // Scratch for circle merging: 1 = merged into another.
  ScanStats stats_;
};

}  // namespace uvswarm::lidar
