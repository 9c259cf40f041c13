// The scanner model: a simulated 2D laser scan (RPLiDAR A3, REFERENCE §3) cast from a UAV's pose
// into plain geometry: vertical cylinders (trunks), walls, the ground plane z = 0 and other UAVs'
// bodies (short vertical cylinders). Used by the simulator only (it needs the truth): target
// uvswarm_lidar_sim, which the agent does not link; here, beside the extraction, because it needs
// nothing but geometry (docs/lidar.md).
//
// A beam is a ray from the laser's origin o_W = p_W along d_W = R_WL (cos a, sin a, 0),
// R_WL = Rz(yaw) Ry(pitch) Rx(roll). Every solid is a vertical prism: a 2D footprint (a disk or a
// stadium) extruded over [z_bottom, z_top]; the hit is the first t >= 0 where the ray is inside
// both the footprint and the slab (so a tilted beam hits a trunk's side or top, a wall's side,
// a body's side, top or bottom). A beam starting inside a solid reads 0 (REP 117: -inf, too close).
//
// Cost: each solid is cast only against the beams within the azimuth interval its bounding box
// subtends in L (a conservative interval from the box's 8 corners), so a scan costs
// O(beams + sum of the beams each solid covers).
#pragma once

#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "uvswarm/geometry/shapes.hpp"
#include "uvswarm/geometry/types.hpp"
#include "uvswarm/lidar/scan.hpp"

namespace uvswarm::lidar {

using geometry::Mat3;
using geometry::Vec2;
using geometry::Vec3;

/// The laser (defaults: RPLiDAR A3, REFERENCE §3; dropout: no published figure, docs/lidar.md).
struct ScannerParams {
  int beams = 1600;           ///< Samples per revolution (>= 8).
  double range_min_m = 0.15;  ///< Nearest valid return, m (>= 0).
  double range_max_m = 14.0;  ///< Farthest valid return, m (> range_min_m).
  double sigma_m = 0.01;      ///< Std of the Gaussian range noise, m (>= 0).
  double dropout = 0.01;      ///< Probability that a return is invalid (NaN), [0, 1].
};

/// Where the laser is: the UAV's pose (L = B; see scan.hpp).
struct ScanPose {
  Vec3 p_W = Vec3::Zero();  ///< Laser origin in W, m.
  double yaw_rad = 0.0;     ///< Heading (H about W's z), rad.
  double roll_rad = 0.0;    ///< Roll of B relative to H, rad.
  double pitch_rad = 0.0;   ///< Pitch of B relative to H, rad.
};

/// Immutable scanner: parameters and the beams' cos/sin table. Shared by every agent and thread.
class Scanner {
 public:
  /// Precondition: params valid as documented (checked: aborts otherwise).
  explicit Scanner(const ScannerParams& params);

  const ScannerParams& params() const { return params_; }
  int beams() const { return params_.beams; }

  /// Sets the scan's header (angles, limits) and sizes `ranges_m` to the beam count (allocates:
  /// call once per LaserScan, not per tick).
  void init_scan(LaserScan& scan) const;

  /// One scan being cast, into caller-owned ranges (no allocation). Every beam starts at +inf.
  class Cast {
   public:
    Cast(const Scanner& scanner, const ScanPose& pose, std::span<float> ranges_m);
    void add(const geometry::Cylinder& c);   ///< A trunk standing on the ground.
    void add(const geometry::Wall& w);       ///< A wall standing on the ground.
    /// Another UAV's body: a vertical cylinder of `radius_m`, `height_m` tall, centred on center_W.
    void add_body(const Vec3& center_W, double radius_m, double height_m);
    void add_ground();                       ///< The ground plane z = 0 (hit only when tilted or below).

   private:
    // Casts the beams within the azimuth interval of the box [lo_W, hi_W] against `hit(d_W)`,
    // which returns the hit distance (or +inf).
    template <class Hit>
    void cast_box(const Vec3& lo_W, const Vec3& hi_W, const Hit& hit);
    Vec3 beam_W(int k) const { return ex_W_ * scanner_.cos_[k] + ey_W_ * scanner_.sin_[k]; }

    const Scanner& scanner_;
    Vec3 o_W_;
    Mat3 R_WL_;
    Vec3 ex_W_, ey_W_;  // x_L and y_L in W.
    std::span<float> ranges_;
  };

  Cast begin(const ScanPose& pose, std::span<float> ranges_m) const { return Cast(*this, pose, ranges_m); }

 private:
  ScannerParams params_;
  std::vector<double> cos_, sin_;  // Per beam: cos a_k, sin a_k.
};

/// Turns exact hit distances into measurements: Gaussian noise, dropouts (NaN), and REP 117
/// specials (+inf beyond range_max, -inf below range_min). Each beam with a hit draws one uniform
/// and one normal from `rng` (any type with uniform() in [0, 1) and normal()); beams without a
/// hit draw nothing. Deterministic for a given rng state.
template <class Rng>
void measure(const ScannerParams& p, Rng& rng, std::span<float> ranges_m) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (float& r : ranges_m) {
    if (!(r < kInf)) continue;  // No return (or already invalid): nothing to draw.
    const double u = rng.uniform();
    const double n = rng.normal();
    const double m = static_cast<double>(r) + p.sigma_m * n;
    if (u < p.dropout) r = std::numeric_limits<float>::quiet_NaN();
    else if (m > p.range_max_m) r = kInf;
    else if (m < p.range_min_m) r = -kInf;
    else r = static_cast<float>(m);
  }
}

}  // namespace uvswarm::lidar
