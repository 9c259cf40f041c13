#include "uvswarm/lidar/extraction.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace uvswarm::lidar {

namespace {

// A total-least-squares line: through `mean`, along `u`; `rms` of the points' distances.
struct Line {
  Vec2 mean = Vec2::Zero();
  Vec2 u = Vec2::UnitX();
  double rms = 0.0;
  double distance(const Vec2& p) const { return std::abs((p - mean).dot(Vec2(-u.y(), u.x()))); }
  Vec2 project(const Vec2& p) const { return mean + u * (p - mean).dot(u); }
};

Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }

}  // namespace

void Extractor::Moments::add(const Vec2& p) {
  n += 1;
  sx += p.x();
  sy += p.y();
  sxx += p.x() * p.x();
  sxy += p.x() * p.y();
  syy += p.y() * p.y();
}

void Extractor::Moments::add(const Moments& m) {
  n += m.n;
  sx += m.sx;
  sy += m.sy;
  sxx += m.sxx;
  sxy += m.sxy;
  syy += m.syy;
}

namespace {

template <class M>
Line line_of(const M& m) {
  Line l;
  if (m.n <= 0) return l;
  l.mean = {m.sx / m.n, m.sy / m.n};
  const double cxx = m.sxx / m.n - l.mean.x() * l.mean.x();
  const double cxy = m.sxy / m.n - l.mean.x() * l.mean.y();
  const double cyy = m.syy / m.n - l.mean.y() * l.mean.y();
  const double theta = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
  l.u = {std::cos(theta), std::sin(theta)};
  const double half = 0.5 * (cxx + cyy), dev = std::hypot(0.5 * (cxx - cyy), cxy);
  l.rms = std::sqrt(std::max(0.0, half - dev));
  return l;
}

}  // namespace

Extractor::Extractor(const ExtractorParams& params) : params_(params) {
  const auto n = static_cast<std::size_t>(std::max(16, params.reserve_beams));
  raw_.reserve(n);
  points_.reserve(n);
  labels_.reserve(n);
  links_.reserve(n);
  stack_.reserve(n);
  parts_.reserve(n / 2);
  circles_.reserve(n / 4);
  segments_.reserve(n / 4);
  circle_merged_.reserve(n / 4);
}

double Extractor::join_distance(double range_m, int gap_beams) const {
  return params_.group_distance_m + range_m * join_per_m_ * gap_beams;
}

const ScanStats& Extractor::extract(const LaserScan& scan, double roll_rad, double pitch_rad, double height_m,
                                    std::span<const Vec3> neighbors_H) {
  stats_ = ScanStats{};
  raw_.clear();
  points_.clear();
  labels_.clear();
  parts_.clear();
  circles_.clear();
  segments_.clear();
  neighbors_H_ = neighbors_H;
  const int n = static_cast<int>(scan.ranges_m.size());
  stats_.beams = n;
  dtheta_ = scan.angle_increment_rad;
  {
    const double lambda = (90.0 - params_.group_max_incidence_deg) * M_PI / 180.0;
    join_per_m_ = lambda > dtheta_ ? std::sin(dtheta_) / std::sin(lambda - dtheta_) : 1.0;
  }
  // A header we cannot use: no points at all.
  if (n == 0 || !(dtheta_ > 0.0) || !std::isfinite(dtheta_) || !std::isfinite(scan.angle_min_rad) ||
      !(scan.range_max_m > scan.range_min_m) || !std::isfinite(scan.range_max_m) || !std::isfinite(roll_rad) ||
      !std::isfinite(pitch_rad)) {
    stats_.garbage = true;
    return stats_;
  }

  // 0. Valid hits, rotated into H; the ground dropped.
  const bool level = roll_rad == 0.0 && pitch_rad == 0.0;
  const geometry::Mat3 R_HL = attitude_HL(roll_rad, pitch_rad);
  const Vec3 ex = R_HL.col(0), ey = R_HL.col(1);
  const double c_step = std::cos(dtheta_), s_step = std::sin(dtheta_);
  double c = std::cos(scan.angle_min_rad), s = std::sin(scan.angle_min_rad);
  for (int k = 0; k < n; ++k) {
    if (k > 0 && k % 64 == 0) {  // Re-anchor the incremental rotation against drift.
      c = std::cos(scan.angle_min_rad + k * dtheta_);
      s = std::sin(scan.angle_min_rad + k * dtheta_);
    }
    const float r = scan.ranges_m[static_cast<std::size_t>(k)];
    const double cc = c, ss = s;
    const double c_next = c * c_step - s * s_step;
    s = s * c_step + c * s_step;
    c = c_next;
    if (std::isnan(r)) { ++stats_.nan; continue; }
    if (r == std::numeric_limits<float>::infinity()) { ++stats_.no_return; continue; }
    if (r < scan.range_min_m) { ++stats_.too_close; continue; }  // Also -inf.
    if (r >= scan.range_max_m) { ++stats_.out_of_range; continue; }
    Vec2 p;
    if (level) {
      p = {r * cc, r * ss};
    } else {
      const Vec3 p3 = static_cast<double>(r) * (cc * ex + ss * ey);
      if (p3.z() < 0.0 && height_m + p3.z() < params_.ground_clearance_m) { ++stats_.ground; continue; }
      p = p3.head<2>();
    }
    raw_.push_back({p, static_cast<double>(r), k});
  }
  if (stats_.nan + stats_.too_close + stats_.out_of_range > params_.garbage_fraction * n) {
    stats_.garbage = true;
    raw_.clear();
    return stats_;
  }
  const int m = static_cast<int>(raw_.size());
  stats_.points = m;
  if (m == 0) return stats_;

  // 1. Groups. Start at a break between groups so that none wraps round the array's end.
  auto joined = [&](const ScanPoint& a, const ScanPoint& b) {
    const int gap = ((b.beam - a.beam) % n + n) % n;
    if (gap == 0 || gap > params_.max_gap_beams + 1) return false;
    return (b.p_H - a.p_H).norm() <= join_distance(std::max(a.range_m, b.range_m), gap);
  };
  int start = 0;
  for (int i = 0; i < m; ++i)
    if (!joined(raw_[(i + m - 1) % m], raw_[i])) { start = i; break; }
  for (int i = 0; i < m; ++i) points_.push_back(raw_[(start + i) % m]);
  labels_.assign(static_cast<std::size_t>(m), PointLabel{});
  // Links between consecutive points: the distance rule, then (both ways) a point that continues the
  // line of the three linked points before it (or after it) joins across a longer step: a wall seen
  // at grazing incidence, where its points are far apart.
  links_.assign(static_cast<std::size_t>(m), 0);  // links_[i]: point i joins point i - 1.
  for (int i = 1; i < m; ++i) links_[i] = joined(points_[i - 1], points_[i]) ? 1 : 0;
  auto continues = [&](int from, int base, int to) {
    // Does point `to` continue the line base -> from (three linked points; `from` is next to `to`)?
    const int gap = std::abs(points_[to].beam - points_[from].beam);
    if (gap == 0 || (gap > params_.max_gap_beams + 1 && gap < n - params_.max_gap_beams - 1)) return false;
    const Vec2 dir = points_[from].p_H - points_[base].p_H;
    const double len = dir.norm();
    if (len < 1e-6) return false;
    const Vec2 u = dir / len;
    const Vec2 step = points_[to].p_H - points_[from].p_H;
    const double along = step.dot(u), across = std::abs(step.x() * u.y() - step.y() * u.x());
    return along > 0.0 && along <= params_.grazing_max_step_m &&
           across <= params_.grazing_tolerance_m * (1.0 + along);
  };
  for (int i = 3; i < m; ++i)
    if (!links_[i] && links_[i - 1] && links_[i - 2] && continues(i - 1, i - 3, i)) links_[i] = 1;
  for (int i = m - 3; i >= 1; --i)
    if (!links_[i] && links_[i + 1] && links_[i + 2] && continues(i, i + 2, i - 1)) links_[i] = 1;
  int first = 0;
  for (int i = 1; i <= m; ++i) {
    if (i == m || !links_[i]) {
      classify_group(first, i - 1);
      first = i;
    }
  }

  // 5.-6. Merging.
  merge_segments();
  merge_circles();
  return stats_;
}

void Extractor::classify_group(int first, int last) {
  const int count = last - first + 1;
  if (count < 3) return;
  const Vec2& pa = points_[first].p_H;
  const Vec2& pb = points_[last].p_H;
  const double chord = (pb - pa).norm();

  // 2. A tracked neighbor's body.
  if (chord <= params_.neighbor_max_extent_m) {
    for (const Vec3& nb : neighbors_H_) {
      if (std::abs(nb.z()) > params_.neighbor_max_dz_m) continue;
      const Vec2 q = nb.head<2>();
      for (int i = first; i <= last; ++i) {
        if ((points_[i].p_H - q).norm() <= params_.neighbor_gate_m) {
          for (int j = first; j <= last; ++j) labels_[j] = {PointLabel::kNeighbor, -1};
          ++stats_.neighbor_groups;
          return;
        }
      }
    }
  }

  // 3. Circles.
  const double r_max = params_.circle_max_radius_m;
  if (chord <= 2.0 * r_max) {
    ExtractedCircle circle;
    bool ok = false;
    if (count < params_.min_points) {
      chord_circle(first, last, circle);
      ok = true;
    } else {
      Moments mo;
      for (int i = first; i <= last; ++i) mo.add(points_[i].p_H);
      if (try_circle(first, last, mo)) return;
    }
    if (ok) {
      push_circle(first, last, circle);
      return;
    }
  }
  if (count < params_.min_points) return;

  // 4. Segments.
  split(first, last);
}

bool Extractor::try_circle(int first, int last, const Moments& m) {
  ExtractedCircle circle;
  const double line_rms = line_of(m).rms;
  if (line_rms <= params_.flat_rms_m || !fit_circle(first, last, circle)) return false;
  if (circle.rms_m > params_.circle_line_rms_ratio * line_rms) return false;  // Not clearly better than a line.
  if (params_.circle_method == CircleMethod::kChord) chord_circle(first, last, circle);
  push_circle(first, last, circle);
  return true;
}

void Extractor::push_circle(int first, int last, ExtractedCircle& circle) {
  circle.points = last - first + 1;
  circle.first_point = first;
  circle.last_point = last;
  const int id = static_cast<int>(circles_.size());
  circles_.push_back(circle);
  for (int j = first; j <= last; ++j) labels_[j] = {PointLabel::kCircle, id};
}

bool Extractor::fit_circle(int first, int last, ExtractedCircle& out) const {
  const int count = last - first + 1;
  if (count < 3) return false;
  // Algebraic fit (Kasa) about the centroid: minimise sum (u^2 + v^2 + D u + E v + F)^2.
  Vec2 mean = Vec2::Zero();
  for (int i = first; i <= last; ++i) mean += points_[i].p_H;
  mean /= count;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i = first; i <= last; ++i) {
    const Vec2 q = points_[i].p_H - mean;
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    A += row * row.transpose();
    b -= row * q.squaredNorm();
  }
  const Eigen::Vector3d x = A.ldlt().solve(b);
  if (!x.allFinite()) return false;
  Vec2 center(-0.5 * x(0), -0.5 * x(1));
  double r2 = center.squaredNorm() - x(2);
  if (!(r2 > 0.0) || !std::isfinite(r2)) return false;
  double radius = std::sqrt(r2);
  if (radius > 10.0 * params_.circle_max_radius_m) return false;  // Nearly straight: not worth refining.
  // Geometric refinement (Gauss-Newton on e_i = |p_i - c| - r; J_i = -[(p_i - c)/|p_i - c|, 1]).
  // Each pass also sums the squared residuals at the current estimate (the last pass's is the rms).
  double sse = 0.0;
  for (int it = 0;; ++it) {
    double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, b0 = 0, b1 = 0, b2 = 0;
    sse = 0.0;
    for (int i = first; i <= last; ++i) {
      const double dx = points_[i].p_H.x() - mean.x() - center.x(), dy = points_[i].p_H.y() - mean.y() - center.y();
      const double rho = std::sqrt(dx * dx + dy * dy);
      const double e = rho - radius;
      sse += e * e;
      if (rho < 1e-12) continue;
      const double jx = -dx / rho, jy = -dy / rho;  // and -1 for r
      a00 += jx * jx; a01 += jx * jy; a02 -= jx; a11 += jy * jy; a12 -= jy;
      b0 -= jx * e; b1 -= jy * e; b2 += e;
    }
    if (it >= params_.circle_refine_iterations) break;
    Eigen::Matrix3d JtJ;
    JtJ << a00, a01, a02, a01, a11, a12, a02, a12, static_cast<double>(count);
    const Eigen::Vector3d step = JtJ.ldlt().solve(Eigen::Vector3d(b0, b1, b2));
    if (!step.allFinite()) break;
    center += step.head<2>();
    radius += step(2);
    if (step.norm() < 1e-4) {  // 0.1 mm, a hundredth of the range noise: converged.
      sse = 0.0;
      for (int i = first; i <= last; ++i) {
        const double e = (points_[i].p_H - mean - center).norm() - radius;
        sse += e * e;
      }
      break;
    }
  }
  const double rms = std::sqrt(sse / count);
  center += mean;
  if (!(radius >= params_.circle_min_radius_m && radius <= params_.circle_max_radius_m)) return false;
  if (!(rms <= params_.circle_max_rms_m)) return false;
  if (center.norm() <= mean.norm()) return false;  // The arc must bulge toward the UAV.
  out.c_H = {center.x(), center.y(), 0.0};
  out.radius_m = radius;
  out.fitted = true;
  out.rms_m = rms;
  return true;
}

void Extractor::chord_circle(int first, int last, ExtractedCircle& out) const {
  const Vec2& a = points_[first].p_H;
  const Vec2& b = points_[last].p_H;
  const double len = (b - a).norm();
  const Vec2 mid = 0.5 * (a + b);
  Vec2 away = len > 1e-9 ? perp((b - a) / len) : Vec2(mid.normalized());
  if (away.dot(mid) < 0.0) away = -away;
  const double r = len / std::sqrt(3.0);
  const Vec2 center = mid + 0.5 * r * away;
  out.c_H = {center.x(), center.y(), 0.0};
  out.radius_m = r + params_.chord_circle_enlarge_m;
  out.fitted = false;
  double sse = 0.0;
  for (int i = first; i <= last; ++i) {
    const double e = (points_[i].p_H - center).norm() - r;
    sse += e * e;
  }
  out.rms_m = std::sqrt(sse / (last - first + 1));
}

void Extractor::split(int first, int last) {
  // Iterative split: each range either splits at its farthest point from the end-point chord or
  // becomes a part. Right halves are pushed first so parts come out in beam order.
  stack_.clear();
  stack_.emplace_back(first, last);
  while (!stack_.empty()) {
    const auto [b, e] = stack_.back();
    stack_.pop_back();
    const Vec2& pa = points_[b].p_H;
    const Vec2& pb = points_[e].p_H;
    const Vec2 ab = pb - pa;
    const double len = ab.norm();
    int k_far = -1;
    double excess = 0.0;
    for (int i = b + 1; i < e; ++i) {
      const Vec2 ap = points_[i].p_H - pa;
      const double d = len > 1e-12 ? std::abs(ab.x() * ap.y() - ab.y() * ap.x()) / len : ap.norm();
      const double over = d - (params_.split_distance_m + points_[i].range_m * dtheta_);
      if (over > excess) {
        excess = over;
        k_far = i;
      }
    }
    if (k_far >= 0 && k_far - b + 1 >= params_.min_points && e - k_far >= params_.min_points) {
      stack_.emplace_back(k_far + 1, e);
      stack_.emplace_back(b, k_far);
      continue;
    }
    Part part{b, e, {}, -1};
    for (int i = b; i <= e; ++i) part.m.add(points_[i].p_H);
    if (len <= 2.0 * params_.circle_max_radius_m && try_circle(b, e, part.m)) continue;
    parts_.push_back(part);
  }
}

void Extractor::merge_segments() {
  if (parts_.empty()) return;
  auto spread_ok = [&](const Line& l, std::initializer_list<int> ends) {
    for (int i : ends)
      if (l.distance(points_[i].p_H) > params_.merge_spread_m) return false;
    return true;
  };
  // Runs of consecutive parts that touch and stay collinear become one segment.
  struct Run { int first_part, last_part; Moments m; };
  auto emit = [&](const Run& run) {
    const Line l = line_of(run.m);
    ExtractedSegment s;
    const int pf = parts_[run.first_part].first, pl = parts_[run.last_part].last;
    const Vec2 a = l.project(points_[pf].p_H), b = l.project(points_[pl].p_H);
    Vec2 nrm = perp(l.u);
    if (nrm.dot(l.mean) > 0.0) nrm = -nrm;
    const Vec2 q = geometry::Vec2(a + (b - a) * std::clamp(-a.dot(b - a) / std::max(1e-18, (b - a).squaredNorm()), 0.0, 1.0));
    s.a_H = {a.x(), a.y(), 0.0};
    s.b_H = {b.x(), b.y(), 0.0};
    s.n_H = {nrm.x(), nrm.y(), 0.0};
    s.p_nearest_H = {q.x(), q.y(), 0.0};
    s.rms_m = l.rms;
    s.points = static_cast<int>(run.m.n);
    s.first_point = pf;
    s.last_point = pl;
    const int id = static_cast<int>(segments_.size());
    segments_.push_back(s);
    for (int k = run.first_part;; k = (k + 1) % static_cast<int>(parts_.size())) {
      parts_[k].merged_into = id;
      for (int j = parts_[k].first; j <= parts_[k].last; ++j) labels_[j] = {PointLabel::kSegment, id};
      if (k == run.last_part) break;
    }
  };
  auto can_merge = [&](const Run& run, int next) {
    const Part& p = parts_[next];
    const int run_first = parts_[run.first_part].first, run_last = parts_[run.last_part].last;
    if ((points_[p.first].p_H - points_[run_last].p_H).norm() > params_.merge_gap_m) return false;
    Moments m = run.m;
    m.add(p.m);
    return spread_ok(line_of(m), {run_first, run_last, p.first, p.last});
  };
  const int np = static_cast<int>(parts_.size());
  // Where to begin: after a break between runs, so that a run may wrap round the scan's end.
  int begin = 0;
  if (np > 1) {
    Run last{np - 1, np - 1, parts_[np - 1].m};
    if (can_merge(last, 0)) {
      begin = -1;
      for (int k = 1; k < np; ++k) {
        Run r{k - 1, k - 1, parts_[k - 1].m};
        if (!can_merge(r, k)) { begin = k; break; }
      }
      if (begin < 0) begin = 0;  // Everything merges: one closed run.
    }
  }
  Run run{begin, begin, parts_[begin].m};
  for (int j = 1; j < np; ++j) {
    const int k = (begin + j) % np;
    if (can_merge(run, k)) {
      run.last_part = k;
      run.m.add(parts_[k].m);
    } else {
      emit(run);
      run = Run{k, k, parts_[k].m};
    }
  }
  emit(run);
}

void Extractor::merge_circles() {
  const int nc = static_cast<int>(circles_.size());
  if (nc < 2) return;
  // Merge overlapping circles into their enclosing circle until none overlap.
  circle_merged_.assign(static_cast<std::size_t>(nc), 0);  // 1 = merged away.
  bool changed = true;
  while (changed) {
    changed = false;
    for (int i = 0; i < nc; ++i) {
      if (circle_merged_[i]) continue;
      for (int j = i + 1; j < nc; ++j) {
        if (circle_merged_[j]) continue;
        ExtractedCircle& a = circles_[i];
        const ExtractedCircle& b = circles_[j];
        const double d = (b.c_H - a.c_H).norm();
        if (d >= a.radius_m + b.radius_m) continue;
        if (d + b.radius_m > a.radius_m) {
          if (d + a.radius_m <= b.radius_m) {
            a.c_H = b.c_H;
            a.radius_m = b.radius_m;
          } else {
            const double r = 0.5 * (d + a.radius_m + b.radius_m);
            a.c_H += (b.c_H - a.c_H) / d * (r - a.radius_m);
            a.radius_m = r;
          }
        }
        a.fitted = a.fitted && b.fitted;
        a.rms_m = std::max(a.rms_m, b.rms_m);
        a.points += b.points;
        a.first_point = std::min(a.first_point, b.first_point);
        a.last_point = std::max(a.last_point, b.last_point);
        circle_merged_[j] = 1;
        for (auto& lab : labels_)
          if (lab.kind == PointLabel::kCircle && lab.index == j) lab.index = i;
        changed = true;
      }
    }
  }
  // Compact, renumbering the labels.
  int out = 0;
  for (int i = 0; i < nc; ++i) {
    if (circle_merged_[i]) continue;
    if (out != i) {
      circles_[out] = circles_[i];
      for (auto& lab : labels_)
        if (lab.kind == PointLabel::kCircle && lab.index == i) lab.index = out;
    }
    ++out;
  }
  circles_.resize(static_cast<std::size_t>(out));
}

}  // namespace uvswarm::lidar
