#include "uvswarm/lidar/scanner.hpp"

#include <algorithm>
#include <array>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::lidar {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// An interval of the ray parameter t (empty when lo > hi).
struct Interval {
  double lo = kInf, hi = -kInf;
  bool empty() const { return lo > hi; }
};

// Where the 2D line o + t d is inside the disk (c, r).
Interval disk_interval(const Vec2& o, const Vec2& d, const Vec2& c, double r) {
  const Vec2 oc = o - c;
  const double a = d.squaredNorm(), b = 2.0 * d.dot(oc), cc = oc.squaredNorm() - r * r;
  if (a < 1e-18) return cc <= 0.0 ? Interval{-kInf, kInf} : Interval{};
  const double disc = b * b - 4.0 * a * cc;
  if (disc < 0.0) return {};
  const double s = std::sqrt(disc);
  return {(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)};
}

// Where o + t d is inside the slab lo <= u <= hi of one coordinate (o, d: that coordinate).
Interval slab_interval(double o, double d, double lo, double hi) {
  if (std::abs(d) < 1e-18) return (o >= lo && o <= hi) ? Interval{-kInf, kInf} : Interval{};
  double t0 = (lo - o) / d, t1 = (hi - o) / d;
  if (t0 > t1) std::swap(t0, t1);
  return {t0, t1};
}

Interval intersect(const Interval& a, const Interval& b) { return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)}; }

// Where o + t d is inside the stadium around segment a-b with radius h: a convex set, so the union
// of its two end disks and its rectangle is one interval.
Interval stadium_interval(const Vec2& o, const Vec2& d, const Vec2& a, const Vec2& b, double h) {
  Interval out;
  auto join = [&](const Interval& i) {
    if (i.empty()) return;
    out.lo = std::min(out.lo, i.lo);
    out.hi = std::max(out.hi, i.hi);
  };
  join(disk_interval(o, d, a, h));
  join(disk_interval(o, d, b, h));
  const Vec2 ab = b - a;
  const double len = ab.norm();
  if (len > 0.0) {
    const Vec2 u = ab / len, v(-u.y(), u.x());
    const Vec2 oa = o - a;
    join(intersect(slab_interval(oa.dot(u), d.dot(u), 0.0, len), slab_interval(oa.dot(v), d.dot(v), -h, h)));
  }
  return out;
}

// First t >= 0 inside both intervals (0 when the origin is inside), else +inf.
double first_hit(const Interval& footprint, const Interval& slab) {
  const Interval both = intersect(footprint, slab);
  if (both.empty() || both.hi < 0.0) return kInf;
  return std::max(0.0, both.lo);
}

}  // namespace

Scanner::Scanner(const ScannerParams& p) : params_(p) {
  UVSWARM_CHECK(p.beams >= 8, "at least 8 beams");
  UVSWARM_CHECK(p.range_min_m >= 0.0 && p.range_max_m > p.range_min_m, "valid range limits");
  UVSWARM_CHECK(p.sigma_m >= 0.0 && p.dropout >= 0.0 && p.dropout <= 1.0, "valid noise");
  cos_.resize(static_cast<std::size_t>(p.beams));
  sin_.resize(static_cast<std::size_t>(p.beams));
  const double inc = 2.0 * M_PI / p.beams;
  for (int k = 0; k < p.beams; ++k) {
    const double a = -M_PI + k * inc;
    cos_[k] = std::cos(a);
    sin_[k] = std::sin(a);
  }
}

void Scanner::init_scan(LaserScan& scan) const {
  scan.angle_min_rad = -M_PI;
  scan.angle_increment_rad = 2.0 * M_PI / params_.beams;
  scan.range_min_m = params_.range_min_m;
  scan.range_max_m = params_.range_max_m;
  scan.ranges_m.assign(static_cast<std::size_t>(params_.beams), std::numeric_limits<float>::infinity());
}

Scanner::Cast::Cast(const Scanner& scanner, const ScanPose& pose, std::span<float> ranges_m)
    : scanner_(scanner), o_W_(pose.p_W), ranges_(ranges_m) {
  UVSWARM_CHECK(static_cast<int>(ranges_m.size()) == scanner.beams(), "one range per beam");
  R_WL_ = geometry::yaw_matrix(pose.yaw_rad) * attitude_HL(pose.roll_rad, pose.pitch_rad);
  ex_W_ = R_WL_.col(0);
  ey_W_ = R_WL_.col(1);
  std::fill(ranges_.begin(), ranges_.end(), std::numeric_limits<float>::infinity());
}

template <class Hit>
void Scanner::Cast::cast_box(const Vec3& lo_W, const Vec3& hi_W, const Hit& hit) {
  const ScannerParams& p = scanner_.params_;
  // Hits up to a few sigma beyond the maximum range may still be measured inside it.
  const double t_max = p.range_max_m + 6.0 * p.sigma_m;
  // Cull: the box's nearest point farther than the range.
  const Vec3 nearest = o_W_.cwiseMax(lo_W).cwiseMin(hi_W);
  if ((nearest - o_W_).norm() > t_max) return;
  // Azimuth interval of the box's corners, projected on L's xy plane, around their mean direction.
  std::array<Vec2, 8> q;
  Vec2 mean = Vec2::Zero();
  bool all = false;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? hi_W.x() : lo_W.x(), (c & 2) ? hi_W.y() : lo_W.y(), (c & 4) ? hi_W.z() : lo_W.z());
    const Vec3 q_L = R_WL_.transpose() * (corner - o_W_);
    q[c] = q_L.head<2>();
    mean += q[c];
    if (q[c].squaredNorm() < 1e-12) all = true;
  }
  const int n = scanner_.beams();
  int k_begin = 0, k_count = n;
  if (!all && mean.squaredNorm() > 1e-18) {
    const double ref = std::atan2(mean.y(), mean.x());
    double dmin = kInf, dmax = -kInf;
    for (const Vec2& v : q) {
      const double d = geometry::wrap_angle(std::atan2(v.y(), v.x()) - ref);
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
    if (dmax - dmin < M_PI) {
      const double inc = 2.0 * M_PI / n;
      const double kmin = std::ceil((ref + dmin + M_PI) / inc), kmax = std::floor((ref + dmax + M_PI) / inc);
      k_begin = static_cast<int>(kmin);
      k_count = std::min(n, static_cast<int>(kmax - kmin) + 1);
    }
  }
  for (int j = 0; j < k_count; ++j) {
    const int k = ((k_begin + j) % n + n) % n;
    const double t = hit(beam_W(k));
    if (t <= t_max && t < ranges_[k]) ranges_[k] = static_cast<float>(t);
  }
}

void Scanner::Cast::add(const geometry::Cylinder& c) {
  const Vec3 lo(c.center_W.x() - c.radius_m, c.center_W.y() - c.radius_m, 0.0);
  const Vec3 hi(c.center_W.x() + c.radius_m, c.center_W.y() + c.radius_m, c.height_m);
  const Vec2 o = o_W_.head<2>();
  cast_box(lo, hi, [&](const Vec3& d) {
    return first_hit(disk_interval(o, d.head<2>(), c.center_W, c.radius_m), slab_interval(o_W_.z(), d.z(), 0.0, c.height_m));
  });
}

void Scanner::Cast::add(const geometry::Wall& w) {
  const double h = 0.5 * w.thickness_m;
  const Vec3 lo(std::min(w.a_W.x(), w.b_W.x()) - h, std::min(w.a_W.y(), w.b_W.y()) - h, 0.0);
  const Vec3 hi(std::max(w.a_W.x(), w.b_W.x()) + h, std::max(w.a_W.y(), w.b_W.y()) + h, w.height_m);
  const Vec2 o = o_W_.head<2>();
  cast_box(lo, hi, [&](const Vec3& d) {
    return first_hit(stadium_interval(o, d.head<2>(), w.a_W, w.b_W, h), slab_interval(o_W_.z(), d.z(), 0.0, w.height_m));
  });
}

void Scanner::Cast::add_body(const Vec3& center_W, double radius_m, double height_m) {
  const double z0 = center_W.z() - 0.5 * height_m, z1 = center_W.z() + 0.5 * height_m;
  const Vec3 lo(center_W.x() - radius_m, center_W.y() - radius_m, z0);
  const Vec3 hi(center_W.x() + radius_m, center_W.y() + radius_m, z1);
  const Vec2 o = o_W_.head<2>(), c = center_W.head<2>();
  cast_box(lo, hi, [&](const Vec3& d) {
    return first_hit(disk_interval(o, d.head<2>(), c, radius_m), slab_interval(o_W_.z(), d.z(), z0, z1));
  });
}

void Scanner::Cast::add_ground() {
  const double t_max = scanner_.params_.range_max_m + 6.0 * scanner_.params_.sigma_m;
  // Level scans above the ground never reach it: skip the loop.
  if (o_W_.z() >= 0.0 && std::hypot(ex_W_.z(), ey_W_.z()) * t_max < o_W_.z()) return;
  for (int k = 0; k < scanner_.beams(); ++k) {
    const double dz = beam_W(k).z();
    const double t = o_W_.z() < 0.0 ? 0.0 : (dz < 0.0 ? -o_W_.z() / dz : kInf);  // At z = 0 a level beam grazes.
    if (t <= t_max && t < ranges_[k]) ranges_[k] = static_cast<float>(t);
  }
}

}  // namespace uvswarm::lidar
