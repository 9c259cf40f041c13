#include "uvswarm/sim/lidar_eval.hpp"

#include <algorithm>
#include <ctime>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "uvswarm/lidar/extraction.hpp"
#include "uvswarm/lidar/scanner.hpp"
#include "uvswarm/world/random.hpp"
#include "uvswarm/world/world.hpp"

namespace uvswarm::sim {

namespace {

using Clock = std::chrono::steady_clock;
using geometry::Vec2;
using geometry::Vec3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// CPU time of this thread, s: on a shared machine the wall clock also counts other processes' turns.
double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Segment-to-segment distance, by sampling (layout generation only).
double segment_distance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 20; ++i) {
    const Vec2 p = a + (b - a) * (i / 20.0), q = c + (d - c) * (i / 20.0);
    best = std::min({best, (p - geometry::closest_point_on_segment(c, d, p)).norm(),
                     (q - geometry::closest_point_on_segment(a, b, q)).norm()});
  }
  return best;
}

world::World make_layout(world::Rng& rng, bool forest, std::uint64_t forest_seed) {
  world::World w;
  const int walls = forest ? 2 : 4 + static_cast<int>(rng.uniform() * 3.0);
  for (int attempt = 0; attempt < 200 && static_cast<int>(w.walls.size()) < walls; ++attempt) {
    const Vec2 c(-14.0 + 28.0 * rng.uniform(), -14.0 + 28.0 * rng.uniform());
    const double angle = M_PI * rng.uniform(), len = 4.0 + 8.0 * rng.uniform();
    const Vec2 u(std::cos(angle), std::sin(angle));
    const geometry::Wall wall{c - 0.5 * len * u, c + 0.5 * len * u, 0.2 + 0.3 * rng.uniform(), 20.0};
    bool ok = true;
    for (const auto& o : w.walls)
      if (segment_distance(wall.a_W, wall.b_W, o.a_W, o.b_W) < 2.0) ok = false;
    if (ok) w.walls.push_back(wall);
  }
  if (forest) {
    world::ForestSpec spec;
    spec.min_W = {-16, -16};
    spec.max_W = {16, 16};
    spec.density_per_m2 = 0.05;
    spec.min_spacing_m = 3.0;
    spec.radius_min_m = 0.1;
    spec.radius_max_m = 0.35;
    spec.height_m = 20.0;
    for (const auto& t : world::generate_forest(spec, forest_seed).trunks) {
      bool ok = true;
      for (const auto& wall : w.walls)
        if (geometry::surface_distance(wall, t.center_W) - t.radius_m < 1.0) ok = false;
      if (ok) w.cylinders.push_back(t);
    }
  }
  return w;
}

// The part of segment a-b inside the disk |x| <= r (nullopt: none).
std::optional<std::pair<Vec2, Vec2>> clip_to_disk(const Vec2& a, const Vec2& b, double r) {
  const Vec2 d = b - a;
  const double A = d.squaredNorm(), B = 2.0 * a.dot(d), C = a.squaredNorm() - r * r;
  if (A < 1e-18) return C <= 0.0 ? std::optional(std::pair(a, b)) : std::nullopt;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return std::nullopt;
  const double s = std::sqrt(disc);
  const double t0 = std::max(0.0, (-B - s) / (2.0 * A)), t1 = std::min(1.0, (-B + s) / (2.0 * A));
  if (t0 >= t1) return std::nullopt;
  return std::pair(Vec2(a + t0 * d), Vec2(a + t1 * d));
}

struct TruthCircle { Vec2 c_H; double r; bool counted; };  // counted: a trunk (recall); else a wall's rounded end.
struct TruthSpan { Vec2 a_H, b_H; };

struct Score {
  long truths = 0, outputs = 0, matched_truths = 0, matched_outputs = 0;
  double center_error_sum = 0.0, radius_error_sum = 0.0, endpoint_error_sum = 0.0, angle_error_sum_deg = 0.0;
  nlohmann::json circle_json() const {
    return {{"precision", outputs ? static_cast<double>(matched_outputs) / outputs : kNaN},
            {"recall", truths ? static_cast<double>(matched_truths) / truths : kNaN},
            {"true", truths}, {"extracted", outputs}, {"matched", matched_truths},
            {"mean_center_error_m", matched_truths ? center_error_sum / matched_truths : kNaN},
            {"mean_radius_error_m", matched_truths ? radius_error_sum / matched_truths : kNaN}};
  }
  nlohmann::json line_json() const {
    return {{"precision", outputs ? static_cast<double>(matched_outputs) / outputs : kNaN},
            {"recall", truths ? static_cast<double>(matched_truths) / truths : kNaN},
            {"true", truths}, {"extracted", outputs}, {"matched", matched_truths},
            {"mean_endpoint_error_m", matched_truths ? endpoint_error_sum / matched_truths : kNaN},
            {"mean_angle_error_deg", matched_truths ? angle_error_sum_deg / matched_truths : kNaN}};
  }
};

// How many of each output's points lie within range_m (outputs count for precision with as many
// points as a truth needs beams to count for recall).
void points_in_range(const lidar::Extractor& ex, lidar::PointLabel::Kind kind, std::size_t outputs, double range_m,
                     std::vector<int>& counts) {
  counts.assign(outputs, 0);
  const auto& pts = ex.points();
  const auto& labels = ex.labels();
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (labels[i].kind == kind && pts[i].range_m <= range_m) ++counts[static_cast<std::size_t>(labels[i].index)];
}

void score_circles(const std::vector<TruthCircle>& truth, const std::vector<lidar::ExtractedCircle>& out,
                   const std::vector<int>& in_range, int min_points, Score& s) {
  std::vector<char> used(out.size(), 0);
  for (const auto& t : truth) {
    if (t.counted) ++s.truths;
    int best = -1;
    double best_e = 0.2;
    for (std::size_t k = 0; k < out.size(); ++k) {
      const double e = (out[k].c_H.head<2>() - t.c_H).norm();
      if (!used[k] && e <= best_e && std::abs(out[k].radius_m - t.r) <= 0.1) { best = static_cast<int>(k); best_e = e; }
    }
    if (best < 0) continue;
    used[static_cast<std::size_t>(best)] = 1;
    if (!t.counted) continue;
    ++s.matched_truths;
    s.center_error_sum += best_e;
    s.radius_error_sum += std::abs(out[static_cast<std::size_t>(best)].radius_m - t.r);
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (in_range[k] < min_points) continue;
    ++s.outputs;
    if (used[k]) ++s.matched_outputs;
  }
}

void score_lines(const std::vector<TruthSpan>& truth, const std::vector<lidar::ExtractedSegment>& out, double range_m,
                 const std::vector<int>& in_range, int min_points, Score& s) {
  std::vector<std::optional<std::pair<Vec2, Vec2>>> clipped;
  for (const auto& o : out) clipped.push_back(clip_to_disk(o.a_H.head<2>(), o.b_H.head<2>(), range_m));
  std::vector<char> used(out.size(), 0);
  for (const auto& t : truth) {
    ++s.truths;
    const Vec2 dt = (t.b_H - t.a_H).normalized();
    int best = -1;
    double best_e = 0.3, best_angle = 0.0;
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (used[k] || !clipped[k]) continue;
      const auto& [a, b] = *clipped[k];
      const double e = std::min(std::max((a - t.a_H).norm(), (b - t.b_H).norm()),
                                std::max((a - t.b_H).norm(), (b - t.a_H).norm()));
      const double angle_deg = std::acos(std::min(1.0, std::abs((b - a).normalized().dot(dt)))) * 180.0 / M_PI;
      if (e <= best_e && angle_deg <= 5.0) { best = static_cast<int>(k); best_e = e; best_angle = angle_deg; }
    }
    if (best < 0) continue;
    used[static_cast<std::size_t>(best)] = 1;
    ++s.matched_truths;
    s.endpoint_error_sum += best_e;
    s.angle_error_sum_deg += best_angle;
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (!clipped[k] || in_range[k] < min_points) continue;
    ++s.outputs;
    if (used[k]) ++s.matched_outputs;
  }
}

}  // namespace

nlohmann::json run_lidar_eval(const LidarEvalOptions& opt) {
  const lidar::ScannerParams sp;
  const lidar::Scanner scanner(sp);
  const lidar::ExtractorParams ep = opt.extraction;
  lidar::ExtractorParams chord_p = ep;
  chord_p.circle_method = lidar::CircleMethod::kChord;
  lidar::Extractor extractor(ep), chord(chord_p);
  const int n = scanner.beams();
  lidar::LaserScan scan;
  scanner.init_scan(scan);
  std::vector<float> exact(static_cast<std::size_t>(n)), alone(static_cast<std::size_t>(n));
  std::vector<int> owner(static_cast<std::size_t>(n));
  Score circles, lines, chord_circles;
  double extract_s = 0.0, extract_cpu_s = 0.0, chord_s = 0.0, scanner_s = 0.0;
  long scans = 0, points = 0;
  world::Rng rng(opt.seed, 0, world::kStreamObstacleNoise);
  const std::vector<Vec3> no_neighbors;
  std::vector<TruthCircle> truth_circles;
  std::vector<TruthSpan> truth_spans;
  std::vector<int> in_range;

  for (int layout = 0; layout < opt.layouts; ++layout) {
    const bool forest = layout % 2 == 0;
    const world::World w = make_layout(rng, forest, world::mix64(opt.seed * 1000003ULL + static_cast<std::uint64_t>(layout)));
    const int solids = static_cast<int>(w.cylinders.size() + w.walls.size());
    for (int pose_i = 0; pose_i < opt.poses; ++pose_i) {
      // A free pose: at least 1 m from every obstacle.
      lidar::ScanPose pose;
      do {
        pose.p_W = {-10.0 + 20.0 * rng.uniform(), -10.0 + 20.0 * rng.uniform(), 1.5 + 4.5 * rng.uniform()};
      } while (world::nearest_obstacle_distance(w, pose.p_W) < 1.0);
      pose.yaw_rad = -M_PI + 2.0 * M_PI * rng.uniform();
      pose.roll_rad = opt.max_tilt_rad * (2.0 * rng.uniform() - 1.0);
      pose.pitch_rad = opt.max_tilt_rad * (2.0 * rng.uniform() - 1.0);

      // The measured scan (timed: the scanner model), then the exact one and who each beam hit.
      const auto t0 = Clock::now();
      {
        auto cast = scanner.begin(pose, scan.ranges_m);
        for (const auto& c : w.cylinders) cast.add(c);
        for (const auto& wall : w.walls) cast.add(wall);
        cast.add_ground();
        lidar::measure(sp, rng, scan.ranges_m);
      }
      scanner_s += std::chrono::duration<double>(Clock::now() - t0).count();
      scan.roll_rad = pose.roll_rad;
      scan.pitch_rad = pose.pitch_rad;
      scan.fresh = true;
      {
        auto cast = scanner.begin(pose, exact);
        for (const auto& c : w.cylinders) cast.add(c);
        for (const auto& wall : w.walls) cast.add(wall);
        cast.add_ground();
      }
      std::fill(owner.begin(), owner.end(), -1);
      for (int o = 0; o < solids; ++o) {
        auto cast = scanner.begin(pose, alone);
        if (o < static_cast<int>(w.cylinders.size())) cast.add(w.cylinders[o]);
        else cast.add(w.walls[o - w.cylinders.size()]);
        for (int k = 0; k < n; ++k)
          if (owner[k] < 0 && std::isfinite(alone[k]) && alone[k] == exact[k]) owner[k] = o;
      }
      const geometry::Mat3 R_HL = lidar::attitude_HL(pose.roll_rad, pose.pitch_rad);
      auto hit_H = [&](int k) {
        const double a = scan.angle_min_rad + k * scan.angle_increment_rad;
        const Vec3 p = static_cast<double>(exact[k]) * (std::cos(a) * R_HL.col(0) + std::sin(a) * R_HL.col(1));
        return Vec2(p.head<2>());
      };
      auto to_H = [&](const Vec2& p_W) {
        return Vec2(geometry::unrotate_yaw(pose.yaw_rad, Vec3(p_W.x() - pose.p_W.x(), p_W.y() - pose.p_W.y(), 0.0)).head<2>());
      };

      // Truth: trunks with enough beams within range.
      truth_circles.clear();
      for (std::size_t c = 0; c < w.cylinders.size(); ++c) {
        int beams = 0;
        for (int k = 0; k < n; ++k)
          if (owner[k] == static_cast<int>(c) && exact[k] <= opt.eval_range_m) ++beams;
        if (beams >= opt.min_truth_beams) truth_circles.push_back({to_H(w.cylinders[c].center_W), w.cylinders[c].radius_m, true});
      }
      // Truth: visible spans of the walls' long faces.
      truth_spans.clear();
      for (std::size_t wi = 0; wi < w.walls.size(); ++wi) {
        const geometry::Wall& wall = w.walls[wi];
        const int id = static_cast<int>(w.cylinders.size() + wi);
        const Vec2 ab = wall.b_W - wall.a_W;
        const Vec2 nrm = Vec2(-ab.y(), ab.x()).normalized();
        auto param_of = [&](int k) {  // Where beam k's hit lies along a-b (0..1: a long face).
          const double a = scan.angle_min_rad + k * scan.angle_increment_rad;
          const Vec3 d_W = geometry::yaw_matrix(pose.yaw_rad) * R_HL * Vec3(std::cos(a), std::sin(a), 0.0);
          const Vec2 q = pose.p_W.head<2>() + static_cast<double>(exact[k]) * d_W.head<2>();
          return std::pair((q - wall.a_W).dot(ab) / ab.squaredNorm(), (q - wall.a_W).dot(nrm));
        };
        auto face_of = [&](int k) {  // +1 / -1: on that long face; 0: not on a face.
          if (owner[k] != id) return 0;
          const auto [t, side] = param_of(k);
          if (t <= 0.0 || t >= 1.0) return 0;
          return side > 0.0 ? 1 : -1;
        };
        // The rounded ends (the footprint is a stadium) are circles of the truth.
        int cap_beams[2] = {0, 0};
        for (int k = 0; k < n; ++k) {
          if (owner[k] != id || exact[k] > opt.eval_range_m) continue;
          const double t = param_of(k).first;
          if (t <= 0.0) ++cap_beams[0];
          if (t >= 1.0) ++cap_beams[1];
        }
        if (cap_beams[0] > 0) truth_circles.push_back({to_H(wall.a_W), 0.5 * wall.thickness_m, false});
        if (cap_beams[1] > 0) truth_circles.push_back({to_H(wall.b_W), 0.5 * wall.thickness_m, false});
        // Start after a beam not on the wall, so no run wraps round the array's end.
        int start = 0;
        while (start < n && face_of(start) != 0) ++start;
        if (start == n) continue;
        int run_first = -1, run_last = -1, run_face = 0, run_in_range = 0, gap = 0;
        auto close_run = [&]() {
          if (run_first >= 0 && run_in_range >= opt.min_truth_beams) {
            const auto c = clip_to_disk(hit_H(run_first), hit_H(run_last), opt.eval_range_m);
            if (c) truth_spans.push_back({c->first, c->second});
          }
          run_first = -1;
          run_in_range = 0;
        };
        for (int j = 1; j <= n; ++j) {
          const int k = (start + j) % n;
          const int f = face_of(k);
          if (f == 0) {
            if (run_first >= 0 && ++gap > ep.max_gap_beams) close_run();
            continue;
          }
          if (run_first >= 0 && f != run_face) close_run();
          if (run_first < 0) { run_first = k; run_face = f; }
          run_last = k;
          gap = 0;
          if (exact[k] <= opt.eval_range_m) ++run_in_range;
        }
        close_run();
      }

      // Extraction (timed), and the L/sqrt(3) rule on the same scan for comparison.
      const auto t1 = Clock::now();
      const double c1 = thread_cpu_s();
      extractor.extract(scan, pose.p_W.z(), no_neighbors);
      extract_cpu_s += thread_cpu_s() - c1;
      extract_s += std::chrono::duration<double>(Clock::now() - t1).count();
      const auto t2 = Clock::now();
      chord.extract(scan, pose.p_W.z(), no_neighbors);
      chord_s += std::chrono::duration<double>(Clock::now() - t2).count();
      ++scans;
      points += extractor.stats().points;
      points_in_range(extractor, lidar::PointLabel::kCircle, extractor.circles().size(), opt.eval_range_m, in_range);
      score_circles(truth_circles, extractor.circles(), in_range, opt.min_truth_beams, circles);
      points_in_range(extractor, lidar::PointLabel::kSegment, extractor.segments().size(), opt.eval_range_m, in_range);
      score_lines(truth_spans, extractor.segments(), opt.eval_range_m, in_range, opt.min_truth_beams, lines);
      points_in_range(chord, lidar::PointLabel::kCircle, chord.circles().size(), opt.eval_range_m, in_range);
      score_circles(truth_circles, chord.circles(), in_range, opt.min_truth_beams, chord_circles);
    }
  }

  // Garbage scans: all NaN, all at the maximum range, all too close (a UAV inside a trunk), a bad header.
  int garbage_flagged = 0, garbage_outputs = 0;
  const float garbage_values[] = {std::numeric_limits<float>::quiet_NaN(), static_cast<float>(sp.range_max_m),
                                  -std::numeric_limits<float>::infinity()};
  for (float v : garbage_values) {
    std::fill(scan.ranges_m.begin(), scan.ranges_m.end(), v);
    const auto& st = extractor.extract(scan, 3.0, no_neighbors);
    garbage_flagged += st.garbage ? 1 : 0;
    garbage_outputs += static_cast<int>(extractor.circles().size() + extractor.segments().size());
  }
  {
    lidar::LaserScan bad = scan;
    bad.angle_increment_rad = std::numeric_limits<double>::quiet_NaN();
    const auto& st = extractor.extract(bad, 3.0, no_neighbors);
    garbage_flagged += st.garbage ? 1 : 0;
    garbage_outputs += static_cast<int>(extractor.circles().size() + extractor.segments().size());
  }

  nlohmann::json j;
  const auto c = circles.circle_json(), l = lines.line_json();
  j["seed"] = opt.seed;
  j["layouts"] = opt.layouts;
  j["scans"] = scans;
  j["beams"] = n;
  j["eval_range_m"] = opt.eval_range_m;
  j["circle_precision"] = c["precision"];
  j["circle_recall"] = c["recall"];
  j["line_precision"] = l["precision"];
  j["line_recall"] = l["recall"];
  j["mean_center_error_m"] = c["mean_center_error_m"];
  j["us_per_scan"] = {{"extraction", scans ? 1e6 * extract_s / scans : kNaN},
                      {"extraction_cpu", scans ? 1e6 * extract_cpu_s / scans : kNaN},
                      {"extraction_chord_rule", scans ? 1e6 * chord_s / scans : kNaN},
                      {"scanner", scans ? 1e6 * scanner_s / scans : kNaN}};
  j["circles"] = c;
  j["lines"] = l;
  j["chord_rule_circles"] = chord_circles.circle_json();
  j["points_per_scan"] = scans ? static_cast<double>(points) / scans : 0.0;
  j["garbage"] = {{"scans", 4}, {"flagged", garbage_flagged}, {"outputs", garbage_outputs}};
  j["scanner"] = {{"range_min_m", sp.range_min_m}, {"range_max_m", sp.range_max_m}, {"sigma_m", sp.sigma_m},
                  {"dropout", sp.dropout}, {"max_tilt_rad", opt.max_tilt_rad}};
  return j;
}

}  // namespace uvswarm::sim
