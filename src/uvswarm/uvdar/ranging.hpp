// Ranging: the markers of one UAV seen by one camera -> that UAV's position relative to the observer,
// with a covariance.
//
// Model. Both UAVs are level (their z axes parallel; true at the kinematic flight level, within a few
// degrees at the full level). The target's centre is at p_B in the observer's body frame B and its
// yaw relative to the observer is psi; its marker points m_j (led_layout.hpp) are at
// q_j = p_B + Rz(psi) m_j. A marker seen at pixel z_k of camera c gives the unit ray r_k in B (from
// cam2world and the mount) from the lens t_BC. Residual of marker k matched to point j: the
// difference between r_k and the direction of q_j - t_BC, in the plane perpendicular to r_k,
// divided by the marker's angular noise sigma_px / (local pixels per radian of the lens at z_k).
//
// Estimation. The relative yaw is a nuisance the images pin down poorly (with 2 markers it trades
// off against distance). So psi is marginalised on a grid: for each of `yaw_hypotheses` values,
// (a) the marker points visible from the camera under that yaw (an LED's cone must contain the
// camera; the target's own body is not modelled: the cones already exclude the far side) are matched to the observed markers in their left-
// to-right order, (b) p_B is the Gauss-Newton least-squares solution (3 unknowns, analytic
// Jacobian) started from the mean ray at the distance the angular spread implies, (c) the
// hypothesis weighs exp(-chi^2 / 2), and a visible count other than the observed one weighs
// `count_mismatch_weight` times less. The estimate is the weighted mean of the hypotheses' p_B and
// its covariance the mixture covariance: sum w (P_h + (p_h - p)(p_h - p)^T), P_h = (J^T J)^-1 —
// the Laplace approximation of each hypothesis (first-order propagation of the pixel noise; the
// "or equivalent" of an unscented transform, exact for the linearised model) plus the spread due
// to the unknown yaw. uvdar-eval checks the covariance's consistency (NEES).
//
// The grid covers one period of the layout's yaw symmetry (the others repeat it exactly), and the
// mixture is accumulated as running moments. Options, off by default (RangingParams; docs/uvdar.md
// "Ranging options"): image bounds in the visible sets, sets missing an unexplained point, leaving
// out an outlier marker, and a misfit turned into a bearing.
//
// One marker: a bearing. p_B lies on the ray at `single_marker_range_m`, with std
// `single_marker_range_sigma_m` along the ray and the angular noise across it.
#pragma once

#include <utility>
#include <vector>

#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"
#include "uvswarm/uvdar/led_layout.hpp"

namespace uvswarm::uvdar {

struct RangingParams {
  double pixel_sigma_px = 0.10;           ///< Std of a marker centroid, px (uvdar-eval measures 0.096-0.106 px, seeds 1-3).
  int yaw_hypotheses = 24;                ///< Yaw grid per full turn (15 deg apart; >= 1); one period of the layout's symmetry is searched.
  int iterations = 5;                     ///< Gauss-Newton iterations per hypothesis.
  double count_mismatch_weight = 1.0;    ///< Weight factor of a hypothesis that explains a different marker count.
  double single_marker_range_m = 8.0;     ///< Prior range of a lone marker, m.
  double single_marker_range_sigma_m = 5.0;  ///< Its std along the ray, m.
  double min_range_m = 0.5;               ///< Solutions nearer than this are rejected, m.
  double max_range_m = 40.0;              ///< Solutions further than this are rejected, m.
  // The options below are off by default (the defaults are the ranging of 2026-12-15); each was
  // measured, alone and together, in docs/uvdar.md "Ranging options".
  double border_margin_px = 0.0;          ///< > 0: the image bounds enter the visible sets; a point this close to the border (either side) may be missing, px.
  double unexplained_missing_weight = 0.0;  ///< > 0: prior of a set missing a visible, bright, in-image point (its track lost its ID); 0: no such set.
  double outlier_px = 0.0;                ///< > 0: with >= 3 markers and no fit within this noise, each marker in turn is left out, px.
  bool misfit_to_bearing = false;         ///< A fit beyond its chi^2 0.999 gate becomes a bearing (the markers' mean ray).
  bool refine_yaw = true;                 ///< Each hypothesis's yaw is refined with its position, within its grid cell.
  /// Std of the target's roll and pitch, rad: LEDs fixed to a body that tilts in flight move its
  /// markers by (tilt x arm), added to each marker's angular noise (0: upright targets).
  double target_tilt_sigma_rad = 0.0;
};

/// A marker in one camera's image.
struct MarkerPixel {
  double x_px = 0.0;  ///< Column, px.
  double y_px = 0.0;  ///< Row, px.
};

/// A relative position fix of one neighbor.
struct RelativeFix {
  Vec3 p_B = Vec3::Zero();        ///< Target centre in the observer's body frame, m.
  Mat3 cov_B = Mat3::Identity();  ///< Its covariance, m^2.
  int markers = 0;                ///< Markers used.
  double yaw_rad = 0.0;           ///< Most likely relative yaw (meaningful with >= 2 markers), rad.
};

/// Precomputed per camera: the model and the mount.
class Ranger {
 public:
  Ranger(OcamModel model, CameraMount mount, LedLayout layout, RangingParams params = {});

  /// Estimates the target's position from its markers in this camera (>= 1). False when no
  /// hypothesis gives a finite solution within [min_range, max_range].
  bool estimate(const std::vector<MarkerPixel>& markers, RelativeFix& out) const {
    return estimate(markers, Mat3::Identity(), out);
  }
  /// The same for an observer tilted by R_HB (its attitude in its heading frame H, from its own
  /// AHRS): the target is taken upright in H rather than in B. The fix is still in B.
  bool estimate(const std::vector<MarkerPixel>& markers, const Mat3& R_HB, RelativeFix& out) const;

  /// The marker's unit ray in B and its angular std (rad), for evaluation and fusion.
  void ray_B(const MarkerPixel& m, Vec3& ray, double& sigma_rad) const;

  /// Fisher information of (p_B, psi) for the markers of a target at (p_B, psi) whose marker points
  /// `visible` are seen (indices into layout marker points), with the pixel noise of the params.
  /// Used for the Cramer-Rao bound in uvdar-eval.
  Eigen::Matrix4d fisher_information(const Vec3& p_B, double psi_rad, const std::vector<int>& visible) const;

  /// The layout's marker points visible from this camera when the target is at (p_B, psi).
  void visible_points(const Vec3& p_B, double psi_rad, std::vector<int>& out) const {
    visible_points(p_B, psi_rad, mount_.t_BC_m, out);
  }
  /// The same with the lens at `t_lens` (in the frame p is in).
  void visible_points(const Vec3& p, double psi_rad, const Vec3& t_lens, std::vector<int>& out) const;

  const CameraMount& mount() const { return mount_; }
  const OcamModel& model() const { return model_; }
  const LedLayout& layout() const { return layout_; }
  const RangingParams& params() const { return params_; }

 private:
  OcamModel model_;
  CameraMount mount_;
  LedLayout layout_;
  RangingParams params_;
  std::vector<Vec3> points_B_;             // Marker points of the layout.
  std::vector<std::vector<int>> leds_at_;  // LEDs of each marker point.
  int yaw_symmetry_ = 1;                   // LedLayout::yaw_symmetry_order().
  double yaw_prior_info_ = 0.0;            // 1 / variance of a hypothesis's yaw about its cell's centre, 1/rad^2.
  struct Observation;  // A marker's ray (ranging.cpp).
  // The weighted mixture of the hypotheses' Gaussians, accumulated without storing them.
  struct Mixture {
    double chi2_min = 0.0;  // Smallest chi^2 so far (weights are relative to it).
    bool empty = true;
    double wsum = 0.0, wbest = -1.0, psi_best = 0.0;
    Vec3 ref = Vec3::Zero();       // The first hypothesis' position: moments are taken about it.
    Vec3 m1 = Vec3::Zero();        // sum w (p - ref)
    Mat3 m2 = Mat3::Zero();        // sum w (P + (p - ref)(p - ref)^T)
    void add(const Vec3& p, const Mat3& P, double chi2, double prior, double psi);
  };
  // A bearing along `ray` (in L) from the lens, with the single-marker range prior.
  void bearing_fix(const Vec3& t_lens, const Vec3& ray, double sigma_rad, const Mat3& R_HB, RelativeFix& out) const;
  // Adds the hypotheses (yaw grid x candidate point sets) for the observations obs[use[0..n)].
  void search(const Observation* obs, const int* use, int n, const Vec3& t_lens, const Mat3& R_HB, Mixture& mix) const;
  // Scratch of search(), kept so that a warm ranger does not allocate (one ranger per camera and
  // agent: not shared between threads).
  mutable std::vector<int> visible_, subset_;
  mutable std::vector<std::pair<double, int>> faced_;
};

/// Information-weighted fusion of independent fixes of one neighbor (e.g. from two cameras).
RelativeFix fuse(const std::vector<RelativeFix>& fixes);

}  // namespace uvswarm::uvdar
