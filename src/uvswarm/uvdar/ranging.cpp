#include "uvswarm/uvdar/ranging.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::uvdar {

namespace {

using Mat23 = Eigen::Matrix<double, 2, 3>;
using Mat4 = Eigen::Matrix4d;
using Vec4 = Eigen::Vector4d;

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

constexpr int kMaxMarkers = 16;

}  // namespace

Ranger::Ranger(OcamModel model, CameraMount mount, LedLayout layout, RangingParams params)
    : model_(std::move(model)), mount_(std::move(mount)), layout_(std::move(layout)), params_(params) {
  UVSWARM_CHECK(params_.pixel_sigma_px > 0.0 && params_.yaw_hypotheses >= 1 && params_.iterations >= 1, "ranging params");
  points_B_ = layout_.marker_points_B();
  yaw_symmetry_ = layout_.yaw_symmetry_order();
  {
    const double cell_rad = 2.0 * std::numbers::pi / (yaw_symmetry_ * std::max(1, params_.yaw_hypotheses / yaw_symmetry_));
    yaw_prior_info_ = 12.0 / (cell_rad * cell_rad);
  }
  for (auto* v : {&visible_, &subset_}) v->reserve(points_B_.size());
  faced_.reserve(points_B_.size());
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

namespace {

// Upper 0.999 quantile of chi^2 with k degrees of freedom (Wilson-Hilferty).
double chi2_gate(int k) {
  const double z = 3.0902;  // Standard normal 0.999 quantile.
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

}  // namespace

struct Ranger::Observation {
  Vec3 ray;          // Unit ray in L.
  Mat23 basis;       // Tangent basis of the ray.
  double inv_sigma;  // 1 / angular std, 1/rad.
};

void Ranger::Mixture::add(const Vec3& p, const Mat3& P, double chi2, double prior, double psi) {
  if (empty) {
    empty = false;
    chi2_min = chi2;
    ref = p;
  } else if (chi2 < chi2_min) {
    const double scale = std::exp(-0.5 * (chi2_min - chi2));
    wsum *= scale;
    wbest *= scale;
    m1 *= scale;
    m2 *= scale;
    chi2_min = chi2;
  }
  const double w = prior * std::exp(-0.5 * (chi2 - chi2_min));
  const Vec3 d = p - ref;
  wsum += w;
  m1 += w * d;
  m2 += w * (P + d * d.transpose());
  if (w > wbest) {
    wbest = w;
    psi_best = psi;
  }
}

void Ranger::search(const Observation* obs_all, const int* use, int n, const Vec3& t_lens, const Mat3& R_HB,
                    Mixture& mix) const {
  // The observations used, sorted left to right across their mean line of sight.
  Vec3 mean = Vec3::Zero();
  for (int k = 0; k < n; ++k) mean += obs_all[use[k]].ray;
  const Vec3 u = mean.normalized();
  const Vec3 h = across(u);
  std::array<int, kMaxMarkers> order;
  for (int k = 0; k < n; ++k) order[static_cast<std::size_t>(k)] = use[k];
  std::sort(order.begin(), order.begin() + n,
            [&](int a, int b) { return obs_all[a].ray.dot(h) < obs_all[b].ray.dot(h); });
  double alpha_obs = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      alpha_obs = std::max(alpha_obs, std::acos(std::clamp(obs_all[use[a]].ray.dot(obs_all[use[b]].ray), -1.0, 1.0)));
  if (alpha_obs <= 0.0) return;

  const Mat3 R_CL = mount_.R_BC.transpose() * R_HB.transpose();
  const auto arm = [&](double psi, int j) { return rot_z(psi, points_B_[static_cast<std::size_t>(j)]); };
  // Signed distance of a point's projection inside the image border (negative outside), px.
  const auto inside_px = [&](const Vec3& q_L) {
    const Pixel px = project_C(model_, R_CL * q_L);
    return std::min({px.col_px, px.row_px, model_.width_px - 1.0 - px.col_px, model_.height_px - 1.0 - px.row_px});
  };
  // The largest angle between the points of `set` seen from the lens with the target at p.
  const auto spread = [&](const Vec3& p, double psi, const std::vector<int>& set) {
    double alpha = 0.0;
    for (std::size_t a = 0; a < set.size(); ++a)
      for (std::size_t b = a + 1; b < set.size(); ++b) {
        const Vec3 qa = (p + arm(psi, set[a]) - t_lens).normalized();
        const Vec3 qb = (p + arm(psi, set[b]) - t_lens).normalized();
        alpha = std::max(alpha, std::acos(std::clamp(qa.dot(qb), -1.0, 1.0)));
      }
    return alpha;
  };
  std::vector<int>& visible = visible_;
  std::vector<int>& set = subset_;
  constexpr double kProbeRange_m = 10.0;
  const bool bounds = params_.border_margin_px > 0.0;
  // The yaw grid covers one period of the layout's symmetry (the other periods repeat it exactly).
  const double period = 2.0 * std::numbers::pi / yaw_symmetry_;
  const int nh = std::max(1, params_.yaw_hypotheses / yaw_symmetry_);
  for (int hi = 0; hi < nh; ++hi) {
    const double psi = period * hi / nh;
    // (a) The points visible (LED cones) from a probe 10 m along the mean ray, and how much their
    // best LED faces the camera (relative intensity).
    const Vec3 probe = t_lens + u * kProbeRange_m;
    visible_points(probe, psi, t_lens, visible);
    if (static_cast<int>(visible.size()) < n || visible.size() < 2) continue;
    std::vector<std::pair<double, int>>& faced = faced_;
    faced.clear();
    for (int j : visible) {
      const Vec3 to_cam = (t_lens - probe - arm(psi, j)).normalized();
      double best = 0.0;
      for (int l : leds_at_[static_cast<std::size_t>(j)])
        best = std::max(best, layout_.relative_intensity(rot_z(psi, layout_.leds[static_cast<std::size_t>(l)].axis_B).dot(to_cam)));
      faced.push_back({best, j});
    }
    // A layout showing more than kMaxSetPoints at once: only the best-facing of them are candidates.
    constexpr std::size_t kMaxSetPoints = 8;
    if (faced.size() > kMaxSetPoints && static_cast<int>(kMaxSetPoints) >= n) {
      std::stable_sort(faced.begin(), faced.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      faced.resize(kMaxSetPoints);
    }
    const int m = static_cast<int>(faced.size());
    if (m > static_cast<int>(kMaxSetPoints)) continue;  // More markers seen than sets can hold.
    // (b) Candidate sets: every n of the m visible points whose missing ones are explained, each
    // either outside the image (or within border_margin_px of its border) at the distance the set's
    // spread implies, or facing the camera less than every point of the set (too faint: weighed
    // count_mismatch_weight); the set's own points must not lie beyond that margin outside.
    for (unsigned mask = 0; mask < (1u << m); ++mask) {
      if (std::popcount(mask) != n) continue;
      set.clear();
      double faced_min = std::numeric_limits<double>::infinity();
      for (int k = 0; k < m; ++k)
        if (mask & (1u << k)) {
          set.push_back(faced[static_cast<std::size_t>(k)].second);
          faced_min = std::min(faced_min, faced[static_cast<std::size_t>(k)].first);
        }
      const double alpha_pred = spread(probe, psi, set);
      if (!(alpha_pred > 0.0)) continue;
      Vec3 q0 = t_lens + u * (kProbeRange_m * alpha_pred / alpha_obs);
      bool plausible = true;
      bool faint = false;
      double prior = 1.0;
      for (int k = 0; k < m && plausible; ++k) {
        const double in = bounds ? inside_px(q0 + arm(psi, faced[static_cast<std::size_t>(k)].second) - t_lens)
                                 : std::numeric_limits<double>::infinity();
        if (mask & (1u << k)) {
          plausible = in > -params_.border_margin_px;
        } else if (in >= params_.border_margin_px) {
          if (faced[static_cast<std::size_t>(k)].first <= faced_min) faint = true;
          else if (params_.unexplained_missing_weight > 0.0) prior *= params_.unexplained_missing_weight;
          else plausible = false;
        }
      }
      if (faint) prior *= params_.count_mismatch_weight;
      if (!plausible) continue;
      // Match in left-to-right order.
      std::sort(set.begin(), set.end(), [&](int a, int b) {
        return (q0 + arm(psi, a) - t_lens).normalized().dot(h) < (q0 + arm(psi, b) - t_lens).normalized().dot(h);
      });
      // (c) Gauss-Newton on the position, and with refine_yaw on the yaw too within the hypothesis's
      // cell (a Gaussian prior of the cell's width / sqrt(12) about its centre: the cells' Gaussians
      // together are about flat over the turn).
      const bool yaw_free = params_.refine_yaw;
      const double tilt2 = params_.target_tilt_sigma_rad * params_.target_tilt_sigma_rad;
      Mat4 H = Mat4::Identity();
      double chi2 = 0.0, dpsi = 0.0, norm = 1.0;
      bool ok = true;
      for (int it = 0; it <= params_.iterations && ok; ++it) {
        H.setZero();
        Vec4 g = Vec4::Zero();
        chi2 = 0.0;
        norm = 1.0;
        for (int k = 0; k < n; ++k) {
          const Observation& o = obs_all[order[static_cast<std::size_t>(k)]];
          const Vec3 a = arm(psi + dpsi, set[static_cast<std::size_t>(k)]);
          const Vec3 q = q0 + a - t_lens;
          const double rho = q.norm();
          if (!(rho > 1e-6)) { ok = false; break; }
          const Vec3 d = q / rho;
          Eigen::Vector2d e = o.basis * d * o.inv_sigma;
          Eigen::Matrix<double, 2, 4> J;
          J.leftCols<3>() = o.basis * ((Mat3::Identity() - d * d.transpose()) / rho) * o.inv_sigma;
          J.col(3) = J.leftCols<3>() * Vec3::UnitZ().cross(a);
          if (tilt2 > 0.0) {
            // The marker moves by theta x a for a tilt theta = (roll, pitch, 0): whiten by the pixel
            // noise plus that motion's angular covariance (in pixel-noise units); the likelihood's
            // 1/sqrt(det) goes into the hypothesis's weight, so that ranges compare fairly.
            Mat3 C;
            C << a.z() * a.z(), 0.0, -a.z() * a.x(), 0.0, a.z() * a.z(), -a.z() * a.y(), -a.z() * a.x(), -a.z() * a.y(),
                a.x() * a.x() + a.y() * a.y();
            const double s = o.inv_sigma / rho;
            const Eigen::Matrix2d S = Eigen::Matrix2d::Identity() + tilt2 * s * s * (o.basis * C * o.basis.transpose());
            const Eigen::LLT<Eigen::Matrix2d> llt(S);
            const Eigen::Matrix2d L = llt.matrixL();
            e = L.triangularView<Eigen::Lower>().solve(e);
            J = L.triangularView<Eigen::Lower>().solve(J);
            norm /= L(0, 0) * L(1, 1);
          }
          H += J.transpose() * J;
          g += J.transpose() * e;
          chi2 += e.squaredNorm();
        }
        if (!ok) break;
        if (yaw_free) {
          H(3, 3) += yaw_prior_info_;
          g(3) += yaw_prior_info_ * dpsi;
          chi2 += yaw_prior_info_ * dpsi * dpsi;
        }
        if (it == params_.iterations) break;
        if (yaw_free) {
          const Vec4 step = H.ldlt().solve(-g);
          if (!step.allFinite()) { ok = false; break; }
          q0 += step.head<3>();
          dpsi += step(3);
        } else {
          const Vec3 step = H.topLeftCorner<3, 3>().ldlt().solve(-g.head<3>());
          if (!step.allFinite()) { ok = false; break; }
          q0 += step;
        }
      }
      if (!ok) continue;
      const double range = (q0 - t_lens).norm();
      if (!(range >= params_.min_range_m && range <= params_.max_range_m)) continue;
      // The position's covariance: with the yaw free, its marginal (the yaw's uncertainty included).
      const Mat3 cov = yaw_free ? Mat3(H.inverse().topLeftCorner<3, 3>()) : Mat3(H.topLeftCorner<3, 3>().inverse());
      if (!cov.allFinite()) continue;
      mix.add(q0, cov, chi2, prior * norm, psi + dpsi);
    }
  }
}

void Ranger::bearing_fix(const Vec3& t_lens, const Vec3& ray, double sigma_rad, const Mat3& R_HB, RelativeFix& out) const {
  const double r = params_.single_marker_range_m;
  out.p_B = R_HB.transpose() * (t_lens + ray * r);
  const double sigma_across = r * sigma_rad + 0.3;  // Angular noise plus the marker's offset from the centre.
  const double s_along = params_.single_marker_range_sigma_m;
  const Vec3 ray_B = R_HB.transpose() * ray;
  out.cov_B = s_along * s_along * ray_B * ray_B.transpose() +
              sigma_across * sigma_across * (Mat3::Identity() - ray_B * ray_B.transpose());
  out.markers = 1;
  out.yaw_rad = 0.0;
}

bool Ranger::estimate(const std::vector<MarkerPixel>& markers, const Mat3& R_HB, RelativeFix& out) const {
  // Everything below is in the level frame L = H shifted to the observer's origin: rays and the lens
  // rotated by R_HB; the fix goes back to B at the end.
  const Vec3 t_lens = R_HB * mount_.t_BC_m;
  const int n = std::min(static_cast<int>(markers.size()), kMaxMarkers);
  if (n == 0) return false;
  std::array<Observation, kMaxMarkers> obs;
  for (int k = 0; k < n; ++k) {
    Observation& o = obs[static_cast<std::size_t>(k)];
    double sigma = 0.0;
    ray_B(markers[static_cast<std::size_t>(k)], o.ray, sigma);
    o.ray = R_HB * o.ray;
    o.basis = tangent_basis(o.ray);
    o.inv_sigma = 1.0 / sigma;
  }

  if (n == 1) {
    bearing_fix(t_lens, obs[0].ray, 1.0 / obs[0].inv_sigma, R_HB, out);
    return true;
  }

  std::array<int, kMaxMarkers> use;
  for (int k = 0; k < n; ++k) use[static_cast<std::size_t>(k)] = k;
  Mixture mix;
  search(obs.data(), use.data(), n, t_lens, R_HB, mix);
  int used = n;
  // A gross misfit with >= 3 markers (no hypothesis within outlier_px of noise): one of them is
  // probably not this UAV's (a mis-decoded track, a reflection). Leave each out in turn; keep the
  // best fit if it is no longer gross.
  const double robust = params_.outlier_px > 0.0 ? std::pow(params_.pixel_sigma_px / params_.outlier_px, 2) : 0.0;
  if (params_.outlier_px > 0.0 && n >= 3 && (mix.empty || mix.chi2_min * robust > chi2_gate(2 * n - 3))) {
    double best = mix.empty ? std::numeric_limits<double>::infinity() : mix.chi2_min * robust / chi2_gate(2 * n - 3);
    for (int drop = 0; drop < n; ++drop) {
      std::array<int, kMaxMarkers> sub;
      int m = 0;
      for (int k = 0; k < n; ++k)
        if (k != drop) sub[static_cast<std::size_t>(m++)] = k;
      Mixture alt;
      search(obs.data(), sub.data(), m, t_lens, R_HB, alt);
      if (alt.empty) continue;
      const double misfit = alt.chi2_min * robust / chi2_gate(2 * m - 3);
      if (misfit <= 1.0 && misfit < best) {
        best = misfit;
        mix = alt;
        used = m;
      }
    }
  }
  // No hypothesis explains the markers (none at all, or chi^2 beyond its 0.999 gate): the range is not to be
  // trusted; with misfit_to_bearing the fix becomes the bearing of their mean ray.
  if (params_.misfit_to_bearing && (mix.empty || !(mix.wsum > 0.0) || mix.chi2_min > chi2_gate(2 * used - 3))) {
    Vec3 ray = Vec3::Zero();
    for (int k = 0; k < n; ++k) ray += obs[static_cast<std::size_t>(k)].ray;
    bearing_fix(t_lens, ray.normalized(), 1.0 / obs[0].inv_sigma, R_HB, out);
    return true;
  }
  if (mix.empty || !(mix.wsum > 0.0)) return false;
  const Vec3 d = mix.m1 / mix.wsum;
  const Vec3 mean_p = mix.ref + d;
  Mat3 cov = mix.m2 / mix.wsum - d * d.transpose();
  cov = 0.5 * (cov + cov.transpose());
  out.p_B = R_HB.transpose() * mean_p;
  out.cov_B = R_HB.transpose() * cov * R_HB;
  out.markers = used;
  // The yaw modulo the layout's symmetry, in [0, period) (a refined yaw may leave its cell).
  const double period = 2.0 * std::numbers::pi / yaw_symmetry_;
  out.yaw_rad = mix.psi_best - period * std::floor(mix.psi_best / period);
  if (out.yaw_rad >= period) out.yaw_rad = 0.0;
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
