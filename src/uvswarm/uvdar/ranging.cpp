#include "uvswarm/uvdar/ranging.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::uvdar {

namespace {

using Mat23 = Eigen::Matrix<double, 2, 3>;

Vec3 rot_z(double psi, const Vec3& v) {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// Two unit vectors spanning the plane perpendicular to the unit vector r (rows of the result).
Mat23 tangent_basis(const Vec3& r) {
  const Vec3 helper = std::abs(r.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 e1 = r.cross(helper).normalized();
  const Vec3 e2 = r.cross(e1);
  Mat23 b;
  b.row(0) = e1.transpose();
  b.row(1) = e2.transpose();
  return b;
}

// Horizontal direction across the line of sight u, for ordering markers left to right.
Vec3 across(const Vec3& u) {
  Vec3 h = Vec3::UnitZ().cross(u);
  if (h.norm() < 1e-6) h = Vec3::UnitY();
  return h.normalized();
}

struct Observation {
  Vec3 ray;         // Unit ray in B.
  Mat23 basis;      // Tangent basis of the ray.
  double inv_sigma;  // 1 / angular std, 1/rad.
  double order;     // Position across the line of sight.
};

constexpr int kMaxMarkers = 16;

}  // namespace

Ranger::Ranger(OcamModel model, CameraMount mount, LedLayout layout, RangingParams params)
    : model_(std::move(model)), mount_(std::move(mount)), layout_(std::move(layout)), params_(params) {
  UVSWARM_CHECK(params_.pixel_sigma_px > 0.0 && params_.yaw_hypotheses >= 1 && params_.iterations >= 1, "ranging params");
  points_B_ = layout_.marker_points_B();
  leds_at_ = layout_.leds_at_markers();
}

void Ranger::ray_B(const MarkerPixel& m, Vec3& ray, double& sigma_rad) const {
  const Vec3 rc = ray_C(model_, m.y_px, m.x_px);
  ray = (mount_.R_BC * rc).normalized();
  // Local scale of the lens (pixels per radian), the geometric mean of two perpendicular directions.
  constexpr double kDelta = 1e-3;
  const Mat23 b = tangent_basis(rc);
  double scale2 = 1.0;
  for (int i = 0; i < 2; ++i) {
    const Vec3 rp = rc + kDelta * b.row(i).transpose();
    const Pixel q = project_C(model_, rp);
    const double dr = q.row_px - m.y_px, dc = q.col_px - m.x_px;
    scale2 *= std::sqrt(dr * dr + dc * dc) / kDelta;
  }
  const double scale = std::sqrt(scale2);
  sigma_rad = params_.pixel_sigma_px / std::max(scale, 1.0);
}

void Ranger::visible_points(const Vec3& p, double psi_rad, const Vec3& t_lens, std::vector<int>& out) const {
  out.clear();
  for (std::size_t j = 0; j < points_B_.size(); ++j) {
    const Vec3 q = p + rot_z(psi_rad, points_B_[j]);
    const Vec3 to_cam = (t_lens - q).normalized();
    for (int l : leds_at_[j]) {
      const Vec3 axis = rot_z(psi_rad, layout_.leds[static_cast<std::size_t>(l)].axis_B);
      if (layout_.relative_intensity(axis.dot(to_cam)) > 0.0) {
        out.push_back(static_cast<int>(j));
        break;
      }
    }
  }
}

Eigen::Matrix4d Ranger::fisher_information(const Vec3& p_B, double psi_rad, const std::vector<int>& visible) const {
  Eigen::Matrix4d info = Eigen::Matrix4d::Zero();
  for (int j : visible) {
    const Vec3 arm = rot_z(psi_rad, points_B_[static_cast<std::size_t>(j)]);
    const Vec3 q = p_B + arm - mount_.t_BC_m;
    const double rho = q.norm();
    const Vec3 d = q / rho;
    // Angular std at the marker's true pixel.
    const Vec3 d_C = mount_.R_BC.transpose() * d;
    const Pixel px = project_C(model_, d_C);
    Vec3 ray;
    double sigma = 0.0;
    ray_B({px.col_px, px.row_px}, ray, sigma);
    const Mat23 b = tangent_basis(d);
    const Mat3 proj = (Mat3::Identity() - d * d.transpose()) / rho;
    Eigen::Matrix<double, 2, 4> a;
    a.leftCols<3>() = b * proj;
    a.col(3) = b * proj * Vec3::UnitZ().cross(arm);
    info += a.transpose() * a / (sigma * sigma);
  }
  return info;
}

bool Ranger::estimate(const std::vector<MarkerPixel>& markers, const Mat3& R_HB, RelativeFix& out) const {
  // Everything below is in the level frame L = H shifted to the observer's origin: rays and the lens
  // rotated by R_HB; the fix goes back to B at the end.
  const Vec3 t_lens = R_HB * mount_.t_BC_m;
  const int n = std::min(static_cast<int>(markers.size()), kMaxMarkers);
  if (n == 0) return false;
  std::array<Observation, kMaxMarkers> obs;
  Vec3 mean = Vec3::Zero();
  for (int k = 0; k < n; ++k) {
    double sigma = 0.0;
    ray_B(markers[static_cast<std::size_t>(k)], obs[static_cast<std::size_t>(k)].ray, sigma);
    obs[static_cast<std::size_t>(k)].ray = R_HB * obs[static_cast<std::size_t>(k)].ray;
    obs[static_cast<std::size_t>(k)].basis = tangent_basis(obs[static_cast<std::size_t>(k)].ray);
    obs[static_cast<std::size_t>(k)].inv_sigma = 1.0 / sigma;
    mean += obs[static_cast<std::size_t>(k)].ray;
  }
  const Vec3 u = mean.normalized();

  if (n == 1) {
    const Observation& o = obs[0];
    const double r = params_.single_marker_range_m;
    out.p_B = R_HB.transpose() * (t_lens + o.ray * r);
    const double sigma_across = r / o.inv_sigma + 0.3;  // Angular noise plus the marker's offset from the centre.
    const double s_along = params_.single_marker_range_sigma_m;
    const Vec3 ray_B = R_HB.transpose() * o.ray;
    out.cov_B = s_along * s_along * ray_B * ray_B.transpose() +
                sigma_across * sigma_across * (Mat3::Identity() - ray_B * ray_B.transpose());
    out.markers = 1;
    out.yaw_rad = 0.0;
    return true;
  }

  const Vec3 h = across(u);
  for (int k = 0; k < n; ++k) obs[static_cast<std::size_t>(k)].order = obs[static_cast<std::size_t>(k)].ray.dot(h);
  std::array<int, kMaxMarkers> obs_order;
  for (int k = 0; k < n; ++k) obs_order[static_cast<std::size_t>(k)] = k;
  std::sort(obs_order.begin(), obs_order.begin() + n,
            [&](int a, int b) { return obs[static_cast<std::size_t>(a)].order < obs[static_cast<std::size_t>(b)].order; });
  double alpha_obs = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      alpha_obs = std::max(alpha_obs, std::acos(std::clamp(obs[static_cast<std::size_t>(a)].ray.dot(obs[static_cast<std::size_t>(b)].ray), -1.0, 1.0)));
  if (alpha_obs <= 0.0) return false;

  struct Hypothesis { Vec3 p; Mat3 cov; double chi2; double prior; double psi; };
  std::array<Hypothesis, 72> hyps;
  const int nh = std::min(params_.yaw_hypotheses, 72);
  int valid = 0;
  std::vector<int>& visible = visible_;
  visible.reserve(points_B_.size());
  constexpr double kProbeRange_m = 10.0;
  for (int hi = 0; hi < nh; ++hi) {
    const double psi = 2.0 * std::numbers::pi * hi / nh;
    // (a) Visible points at a probe distance along the mean ray, and the distance the spread implies.
    Vec3 p = t_lens + u * kProbeRange_m;
    visible_points(p, psi, t_lens, visible);
    double prior = 1.0;
    if (static_cast<int>(visible.size()) < n || visible.size() < 2) continue;
    if (static_cast<int>(visible.size()) > n) {
      prior = params_.count_mismatch_weight;
      // Keep the n points whose best LED faces the camera most.
      std::vector<std::pair<double, int>>& faced = faced_;
      faced.clear();
      for (int j : visible) {
        const Vec3 q = p + rot_z(psi, points_B_[static_cast<std::size_t>(j)]);
        const Vec3 to_cam = (t_lens - q).normalized();
        double best = 0.0;
        for (int l : leds_at_[static_cast<std::size_t>(j)])
          best = std::max(best, layout_.relative_intensity(rot_z(psi, layout_.leds[static_cast<std::size_t>(l)].axis_B).dot(to_cam)));
        faced.push_back({-best, j});
      }
      std::sort(faced.begin(), faced.end());
      visible.clear();
      for (int k = 0; k < n; ++k) visible.push_back(faced[static_cast<std::size_t>(k)].second);
    }
    double alpha_pred = 0.0;
    for (std::size_t a = 0; a < visible.size(); ++a)
      for (std::size_t b = a + 1; b < visible.size(); ++b) {
        const Vec3 qa = (p + rot_z(psi, points_B_[static_cast<std::size_t>(visible[a])]) - t_lens).normalized();
        const Vec3 qb = (p + rot_z(psi, points_B_[static_cast<std::size_t>(visible[b])]) - t_lens).normalized();
        alpha_pred = std::max(alpha_pred, std::acos(std::clamp(qa.dot(qb), -1.0, 1.0)));
      }
    if (alpha_pred <= 0.0) continue;
    p = t_lens + u * (kProbeRange_m * alpha_pred / alpha_obs);
    // Match in left-to-right order.
    std::sort(visible.begin(), visible.end(), [&](int a, int b) {
      return (p + rot_z(psi, points_B_[static_cast<std::size_t>(a)]) - t_lens).normalized().dot(h) <
             (p + rot_z(psi, points_B_[static_cast<std::size_t>(b)]) - t_lens).normalized().dot(h);
    });
    // (b) Gauss-Newton on p.
    Mat3 H = Mat3::Identity();
    double chi2 = 0.0;
    bool ok = true;
    for (int it = 0; it <= params_.iterations && ok; ++it) {
      H.setZero();
      Vec3 g = Vec3::Zero();
      chi2 = 0.0;
      for (int k = 0; k < n; ++k) {
        const Observation& o = obs[static_cast<std::size_t>(obs_order[static_cast<std::size_t>(k)])];
        const Vec3 q = p + rot_z(psi, points_B_[static_cast<std::size_t>(visible[static_cast<std::size_t>(k)])]) - t_lens;
        const double rho = q.norm();
        if (!(rho > 1e-6)) { ok = false; break; }
        const Vec3 d = q / rho;
        const Eigen::Vector2d e = o.basis * d * o.inv_sigma;
        const Mat23 J = o.basis * ((Mat3::Identity() - d * d.transpose()) / rho) * o.inv_sigma;
        H += J.transpose() * J;
        g += J.transpose() * e;
        chi2 += e.squaredNorm();
      }
      if (!ok || it == params_.iterations) break;
      const Vec3 step = H.ldlt().solve(-g);
      if (!step.allFinite()) { ok = false; break; }
      p += step;
    }
    if (!ok) continue;
    const double range = (p - t_lens).norm();
    if (!(range >= params_.min_range_m && range <= params_.max_range_m)) continue;
    const Mat3 cov = H.inverse();
    if (!cov.allFinite()) continue;
    hyps[static_cast<std::size_t>(valid++)] = {p, cov, chi2, prior, psi};
  }
  if (valid == 0) return false;
  double chi2_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < valid; ++i) chi2_min = std::min(chi2_min, hyps[static_cast<std::size_t>(i)].chi2);
  double wsum = 0.0, wbest = -1.0;
  Vec3 mean_p = Vec3::Zero();
  std::array<double, 72> w;
  for (int i = 0; i < valid; ++i) {
    const auto& hy = hyps[static_cast<std::size_t>(i)];
    w[static_cast<std::size_t>(i)] = hy.prior * std::exp(-0.5 * (hy.chi2 - chi2_min));
    wsum += w[static_cast<std::size_t>(i)];
    mean_p += w[static_cast<std::size_t>(i)] * hy.p;
    if (w[static_cast<std::size_t>(i)] > wbest) {
      wbest = w[static_cast<std::size_t>(i)];
      out.yaw_rad = hy.psi;
    }
  }
  if (!(wsum > 0.0)) return false;
  mean_p /= wsum;
  Mat3 cov = Mat3::Zero();
  for (int i = 0; i < valid; ++i) {
    const auto& hy = hyps[static_cast<std::size_t>(i)];
    const Vec3 dp = hy.p - mean_p;
    cov += w[static_cast<std::size_t>(i)] * (hy.cov + dp * dp.transpose());
  }
  out.p_B = R_HB.transpose() * mean_p;
  out.cov_B = R_HB.transpose() * (cov / wsum) * R_HB;
  out.markers = n;
  return true;
}

RelativeFix fuse(const std::vector<RelativeFix>& fixes) {
  UVSWARM_CHECK(!fixes.empty(), "fuse needs fixes");
  if (fixes.size() == 1) return fixes.front();
  Mat3 info = Mat3::Zero();
  Vec3 weighted = Vec3::Zero();
  RelativeFix best = fixes.front();
  int markers = 0;
  for (const auto& f : fixes) {
    const Mat3 inv = f.cov_B.inverse();
    info += inv;
    weighted += inv * f.p_B;
    markers += f.markers;
    if (f.markers > best.markers) best = f;
  }
  RelativeFix out;
  out.cov_B = info.inverse();
  out.p_B = out.cov_B * weighted;
  out.markers = markers;
  out.yaw_rad = best.yaw_rad;
  if (!out.p_B.allFinite() || !out.cov_B.allFinite()) return best;
  return out;
}

}  // namespace uvswarm::uvdar
