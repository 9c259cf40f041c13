#include "uvswarm/sim/uvdar_eval.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "uvswarm/sim/perception.hpp"
#include "uvswarm/sim/uv_sensor.hpp"
#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/uvdar/pipeline.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::sim {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSpeeds[] = {0.3, 1.5, 3.0, 6.0};
constexpr const char* kSpeedKeys[] = {"0.3", "1.5", "3", "6"};
constexpr double kMatchDetection_px = 2.0;
constexpr double kMatchTrack_px = 3.0;

double wrap(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

// Accumulated statistics of one bin.
struct Stats {
  std::vector<double> d, az, el, pos;   // d and pos: range-carrying fixes (>= 2 markers); az, el: all fixes
  std::vector<double> d_all, pos_all;   // every fix, bearing-only ones included
  long detectable = 0, detected = 0, points = 0, true_points = 0, near_tracks = 0, decoded = 0, decoded_right = 0;

  static double rmse(const std::vector<double>& v) {
    if (v.empty()) return std::nan("");
    double s = 0.0;
    for (double x : v) s += x * x;
    return std::sqrt(s / static_cast<double>(v.size()));
  }
  static double ratio(long a, long b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : std::nan(""); }
  static nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

  nlohmann::json json() const {
    std::vector<double> sorted = pos;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.empty() ? std::nan("") : sorted[sorted.size() / 2];
    return {{"rmse_distance_m", number(rmse(d))},
            {"rmse_azimuth_rad", number(rmse(az))},
            {"rmse_elevation_rad", number(rmse(el))},
            {"rmse_position_m", number(rmse(pos))},
            {"median_position_error_m", number(median)},
            {"detection_recall", number(ratio(detected, detectable))},
            {"detection_precision", number(ratio(true_points, points))},
            {"id_accuracy", number(ratio(decoded_right, decoded))},
            {"id_decode_rate", number(ratio(decoded, near_tracks))},
            {"rmse_distance_all_fixes_m", number(rmse(d_all))},
            {"rmse_position_all_fixes_m", number(rmse(pos_all))},
            {"fixes", static_cast<long>(az.size())},
            {"range_fixes", static_cast<long>(d.size())}};
  }
};

int bin_of(double distance_m) { return distance_m < 5.0 ? 1 : distance_m < 10.0 ? 2 : 3; }  // 0 = overall

// One plain pass over n bytes: their largest value, in 256-byte blocks (vectorised; the detector's
// coarse pass, so that the detection/plain-read ratio is what the detector adds to reading a frame).
std::uint8_t plain_read(const std::uint8_t* p, std::size_t n) {
  std::uint8_t largest = 0;
  std::size_t i = 0;
  for (; i + 256 <= n; i += 256) {
    std::uint8_t m = 0;
    for (int k = 0; k < 256; ++k) m = p[i + k] > m ? p[i + k] : m;
    largest = m > largest ? m : largest;
  }
  for (; i < n; ++i) largest = p[i] > largest ? p[i] : largest;
  return largest;
}

// A target circling the observer at constant distance and angular rate (so that its image speed
// stays what the episode asks for): p(t) = Rot(axis, omega t) p0.
struct Target {
  Vec3 p0;
  Vec3 axis = Vec3::UnitZ();  // Unit, perpendicular to p0.
  double omega_rad_s = 0.0;
  double yaw = 0.0;
  Vec3 at(double t) const {
    const double a = omega_rad_s * t;
    return std::cos(a) * p0 + std::sin(a) * axis.cross(p0);  // Rodrigues with axis . p0 = 0.
  }
  Vec3 velocity(double t) const { return omega_rad_s * axis.cross(at(t)); }
};

struct CrlbSample {
  Eigen::Matrix4d info_unit_sigma;  // Fisher information at a pixel sigma of 1 px.
  double yaw_prior_var;
  Vec3 p_B;
};

}  // namespace

nlohmann::json run_uvdar_eval(const UvdarEvalOptions& opt) {
  const int n_targets = opt.targets;
  Stats bins[5];      // overall, 2-5, 5-10, 10-15, and 2-10 (the acceptance range)
  Stats tracked[4];
  Stats by_speed[4];
  Stats by_markers[4];  // fixes from 1, 2, 3, >= 4 markers
  std::vector<CrlbSample> crlb;
  std::vector<double> crlb_d_err;
  double centroid_sq = 0.0, track_sq = 0.0;
  long track_n = 0;
  long centroid_n = 0, scored_camera_frames = 0, single_marker_fixes = 0, ghost_fixes = 0, target_frames = 0, camera_frames = 0;
  double plain_read_us = 0.0, filter_us = 0.0, visible_targets_sum = 0.0;
  uvdar::PipelineTimings timing_sum;
  double speed_measured_sum[4] = {0, 0, 0, 0};
  long speed_measured_n[4] = {0, 0, 0, 0};
  volatile std::uint64_t sink = 0;

  for (int si = 0; si < 4; ++si) {
    for (int ep = 0; ep < opt.episodes_per_speed; ++ep) {
      const std::uint64_t key = static_cast<std::uint64_t>(si * 1000 + ep);
      Scenario sc;
      sc.name = "uvdar-eval";
      sc.seed = world::mix64(opt.seed ^ (key * 0x9e3779b97f4a7c15ULL));
      sc.swarm.count = 1 + n_targets;
      sc.neighbors.model = NeighborModel::kUvdar;
      sc.neighbors.uvdar.cameras = "paper";  // The benchmark's observer has the paper's camera pair.
      const ObstacleIndex no_obstacles(sc.world, sc.neighbors.uvdar.max_range_m + 1.0);
      UvSensorSim uv(sc, no_obstacles);
      uvdar::PipelineConfig pc;
      pc.codebook = uv.codebook();
      pc.layout = uv.layout();
      pc.ranging = opt.ranging;
      uvdar::Pipeline pipe(pc);
      pipe.enable_timing(true);
      uvdar::NeighborFilter filter(opt.filter);
      world::Rng rng(opt.seed, key, 0xe7a1);
      const double fps = sc.neighbors.uvdar.fps;

      // Targets: position, yaw, and a velocity across the line of sight for the episode's image speed.
      std::vector<Target> targets(static_cast<std::size_t>(n_targets));
      for (auto& tg : targets) {
        const double d = 2.0 + 13.0 * rng.uniform(), az = 2 * std::numbers::pi * rng.uniform();
        const double el = opt.elevation_min_rad + (opt.elevation_max_rad - opt.elevation_min_rad) * rng.uniform();
        const Vec3 u(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        tg.p0 = d * u;
        tg.yaw = 2 * std::numbers::pi * rng.uniform();
        const Vec3 e1 = Vec3::UnitZ().cross(u).normalized(), e2 = u.cross(e1);
        const double phi = 2 * std::numbers::pi * rng.uniform();
        const Vec3 dir = std::cos(phi) * e1 + std::sin(phi) * e2;
        // The lens' pixels per radian at the target, from the camera that faces it most.
        const auto& mounts = uv.mounts();
        const uvdar::CameraMount& m = mounts[0].R_BC.col(2).dot(u) >= mounts[1].R_BC.col(2).dot(u) ? mounts[0] : mounts[1];
        const double delta = 1e-3;
        const uvdar::Pixel a = uvdar::project_C(uvdar::default_camera(), m.R_BC.transpose() * (tg.p0 - m.t_BC_m));
        const uvdar::Pixel b = uvdar::project_C(uvdar::default_camera(), m.R_BC.transpose() * (tg.p0 + delta * d * dir - m.t_BC_m));
        const double px_per_rad = std::hypot(a.row_px - b.row_px, a.col_px - b.col_px) / delta;
        tg.axis = tg.p0.normalized().cross(dir).normalized();
        tg.omega_rad_s = kSpeeds[si] * fps / std::max(px_per_rad, 1.0);
      }
      std::vector<Vec3> p(static_cast<std::size_t>(1 + n_targets)), v(p.size(), Vec3::Zero());
      std::vector<double> yaw(p.size(), 0.0);
      p[0] = Vec3::Zero();
      for (int k = 0; k < n_targets; ++k) yaw[static_cast<std::size_t>(k) + 1] = targets[static_cast<std::size_t>(k)].yaw;
      UniformGrid grid;
      agent::SensorFrame frame;
      std::vector<std::vector<std::vector<int>>> detected(2, std::vector<std::vector<int>>(p.size()));
      std::vector<Vec3> last_px(p.size(), Vec3::Constant(std::nan("")));

      for (int f = 0; f < opt.frames; ++f) {
        const double t = (f + 1) / fps;
        for (std::size_t k = 1; k < p.size(); ++k) {
          p[k] = targets[k - 1].at(t);
          v[k] = targets[k - 1].velocity(t);
        }
        grid.build(p, sc.neighbors.uvdar.max_range_m);
        uv.sense(0, UvTruth{t, &p, &v, &yaw}, grid, frame);
        const bool scored = f >= opt.warmup_frames;
        for (int c = 0; c < uv.cameras(); ++c) {
          const agent::UvFrame& uf = frame.uv[static_cast<std::size_t>(c)];
          if (!uf.fresh || uf.image.data == nullptr) continue;
          // A plain read of the frame (the memory-bandwidth floor): the largest byte, 256 bytes at a
          // time, which the compiler vectorises as it does the detector's own scan. Read twice and
          // timed the second time, so that it and the detector after it both find the frame in cache
          // (the renderer just wrote it; whichever reads first would pay for bringing it in).
          const std::size_t bytes = static_cast<std::size_t>(uf.image.stride_bytes) * static_cast<std::size_t>(uf.image.height_px);
          Clock::time_point t0;
          for (int pass = 0; pass < 2; ++pass) {
            t0 = Clock::now();
            sink = sink + plain_read(uf.image.data, bytes);
          }
          plain_read_us += std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
          pipe.push_image(c, uf.t_s, uf.image);
          ++camera_frames;
          if (!scored) continue;
          ++scored_camera_frames;

          const auto& pts = pipe.last_points(c);
          const auto& blobs = uv.last_blobs(0, c);
          const auto& src = uv.last_blob_sources(0, c);
          const auto& mask = uv.mask(c);
          const auto& rp = uv.render_params();
          const int threshold = pc.detector.threshold;
          for (auto& dm : detected[static_cast<std::size_t>(c)]) dm.clear();
          std::vector<char> visible_target(p.size(), 0);
          // Detection recall, centroid errors.
          for (std::size_t b = 0; b < blobs.size(); ++b) {
            const int j = src[b].first;
            if (j == 0) continue;
            const auto& bl = blobs[b];
            const int col = static_cast<int>(std::lround(bl.x_px)), row = static_cast<int>(std::lround(bl.y_px));
            if (mask[static_cast<std::size_t>(row) * uf.image.width_px + col] == 0) continue;
            if (rp.background_dn + uvdar::blob_peak_dn(rp, bl.energy_dn) < threshold) continue;
            visible_target[static_cast<std::size_t>(j)] = 1;
            const double dist = p[static_cast<std::size_t>(j)].norm();
            double best = kMatchDetection_px;
            const uvdar::Point* hit = nullptr;
            for (const auto& pt : pts) {
              const double e = std::hypot(pt.x_px - bl.x_px, pt.y_px - bl.y_px);
              if (e < best) { best = e; hit = &pt; }
            }
            for (int bi : {0, bin_of(dist)}) {
              ++bins[bi].detectable;
              if (hit) ++bins[bi].detected;
            }
            if (hit) {
              centroid_sq += (hit->x_px - bl.x_px) * (hit->x_px - bl.x_px) + (hit->y_px - bl.y_px) * (hit->y_px - bl.y_px);
              centroid_n += 2;
              detected[static_cast<std::size_t>(c)][static_cast<std::size_t>(j)].push_back(src[b].second);
            }
          }
          for (std::size_t k = 1; k < p.size(); ++k) visible_targets_sum += visible_target[k];
          // Detection precision.
          for (const auto& pt : pts) {
            double best = kMatchDetection_px;
            int j = -1;
            for (std::size_t b = 0; b < blobs.size(); ++b) {
              const double e = std::hypot(pt.x_px - blobs[b].x_px, pt.y_px - blobs[b].y_px);
              if (e < best) { best = e; j = src[b].first; }
            }
            const int bi = j > 0 ? bin_of(p[static_cast<std::size_t>(j)].norm()) : -1;
            ++bins[0].points;
            if (j >= 0) ++bins[0].true_points;
            if (bi > 0) { ++bins[bi].points; ++bins[bi].true_points; }
          }
          // Decoding.
          for (const auto& tr : pipe.decoder(c).tracks()) {
            if (!tr.seen) continue;
            double best = kMatchTrack_px;
            int j = -1;
            for (std::size_t b = 0; b < blobs.size(); ++b) {
              const double e = std::hypot(tr.x_px - blobs[b].x_px, tr.y_px - blobs[b].y_px);
              if (e < best && src[b].first != 0) { best = e; j = src[b].first; }
            }
            if (j < 0) continue;
            track_sq += best * best;
            track_n += 2;
            const int bi = bin_of(p[static_cast<std::size_t>(j)].norm());
            for (Stats* s : {&bins[0], &bins[bi], &by_speed[si]}) {
              ++s->near_tracks;
              if (tr.id >= 0) {
                ++s->decoded;
                if (tr.id == uv.id_of(j)) ++s->decoded_right;
              }
            }
          }
        }
        if (!scored) continue;
        target_frames += n_targets;
        // The measured image speed of each target's centre (camera 0 or 1, whichever sees it).
        for (std::size_t k = 1; k < p.size(); ++k) {
          const auto& mounts = uv.mounts();
          const uvdar::CameraMount& m = mounts[0].R_BC.col(2).dot(p[k]) >= mounts[1].R_BC.col(2).dot(p[k]) ? mounts[0] : mounts[1];
          const uvdar::Pixel px = uvdar::project_C(uvdar::default_camera(), m.R_BC.transpose() * (p[k] - m.t_BC_m));
          const Vec3 now(px.col_px, px.row_px, &m == &mounts[0] ? 0.0 : 1.0);
          if (std::isfinite(last_px[k].x()) && last_px[k].z() == now.z()) {
            speed_measured_sum[si] += std::hypot(now.x() - last_px[k].x(), now.y() - last_px[k].y());
            ++speed_measured_n[si];
          }
          last_px[k] = now;
        }
        if ((f - opt.warmup_frames) % opt.fix_every != 0) continue;
        const auto& fixes = pipe.measure();
        const auto tf0 = Clock::now();
        for (const auto& fx : fixes)
          filter.update(fx.id, fx.fix.p_B, fx.fix.cov_B, fx.t_s, fx.fix.markers >= 3,
                        fx.fix.markers == 1 ? fx.fix.p_B : Vec3::Zero());
        filter.prune(t);
        filter_us += std::chrono::duration<double, std::micro>(Clock::now() - tf0).count();
        for (const auto& fx : fixes) {
          int j = -1;
          for (std::size_t k = 1; k < p.size(); ++k)
            if (uv.id_of(static_cast<int>(k)) == fx.id) j = static_cast<int>(k);
          if (j < 0) { ++ghost_fixes; continue; }
          const auto& tg = targets[static_cast<std::size_t>(j) - 1];
          const Vec3 truth = tg.at(fx.t_s);
          const geometry::Spherical st = geometry::to_spherical(truth), se = geometry::to_spherical(fx.fix.p_B);
          const int bi = bin_of(st.range_m);
          const bool in_2_10 = st.range_m >= 2.0 && st.range_m < 10.0;
          for (int b : {0, bi, 4}) {
            if (b == 4 && !in_2_10) continue;
            if (fx.fix.markers >= 2) {
              bins[b].d.push_back(se.range_m - st.range_m);
              bins[b].pos.push_back((fx.fix.p_B - truth).norm());
            }
            bins[b].d_all.push_back(se.range_m - st.range_m);
            bins[b].pos_all.push_back((fx.fix.p_B - truth).norm());
            bins[b].az.push_back(wrap(se.azimuth_rad - st.azimuth_rad));
            bins[b].el.push_back(se.elevation_rad - st.elevation_rad);
          }
          if (fx.fix.markers == 1) ++single_marker_fixes;
          {
            Stats& bm = by_markers[std::min(fx.fix.markers, 4) - 1];
            bm.d.push_back(se.range_m - st.range_m);
            bm.az.push_back(wrap(se.azimuth_rad - st.azimuth_rad));
            bm.el.push_back(se.elevation_rad - st.elevation_rad);
            bm.pos.push_back((fx.fix.p_B - truth).norm());
          }
          // Tracked estimate of the same neighbor.
          for (const auto& tr : filter.tracks()) {
            if (tr.id != fx.id || !filter.is_confirmed(tr)) continue;
            const geometry::Spherical sf = geometry::to_spherical(tr.p_W);
            for (int b : {0, bi}) {
              tracked[b].d_all.push_back(sf.range_m - st.range_m);
              tracked[b].pos_all.push_back((tr.p_W - truth).norm());
              tracked[b].d.push_back(sf.range_m - st.range_m);
              tracked[b].az.push_back(wrap(sf.azimuth_rad - st.azimuth_rad));
              tracked[b].el.push_back(sf.elevation_rad - st.elevation_rad);
              tracked[b].pos.push_back((tr.p_W - truth).norm());
            }
          }
          // Cramer-Rao: the detected markers of this target in each camera.
          if (st.range_m >= 2.0 && st.range_m <= 10.0 && fx.fix.markers >= 2) {
            Eigen::Matrix4d info = Eigen::Matrix4d::Zero();
            double prior_var = std::numeric_limits<double>::infinity();
            std::size_t most = 0;
            for (int c = 0; c < uv.cameras(); ++c) {
              const auto& mk = detected[static_cast<std::size_t>(c)][static_cast<std::size_t>(j)];
              if (mk.empty()) continue;
              const uvdar::Ranger& rg = pipe.ranger(c);
              const double s = rg.params().pixel_sigma_px;
              info += rg.fisher_information(truth, tg.yaw, mk) * (s * s);
              if (mk.size() > most) {
                most = mk.size();
                // Width of the yaw interval (1 deg steps) over which this camera's visible set stays the same.
                std::vector<int> ref, cur;
                rg.visible_points(truth, tg.yaw, ref);
                int steps = 1;
                for (int dir : {-1, 1})
                  for (int k = 1; k < 180; ++k) {
                    rg.visible_points(truth, tg.yaw + dir * k * std::numbers::pi / 180.0, cur);
                    if (cur != ref) break;
                    ++steps;
                  }
                const double w = steps * std::numbers::pi / 180.0;
                prior_var = w * w / 12.0;
              }
            }
            if (most >= 2) {
              crlb.push_back({info, prior_var, truth});
              crlb_d_err.push_back(se.range_m - st.range_m);
            }
          }
        }
      }
      const auto& tm = pipe.timings();
      timing_sum.detection_us += tm.detection_us;
      timing_sum.decoding_us += tm.decoding_us;
      timing_sum.ranging_us += tm.ranging_us;
    }
  }
  const double sigma_px = centroid_n > 0 ? std::sqrt(centroid_sq / static_cast<double>(centroid_n)) : std::nan("");
  double bound_sum = 0.0;
  long bound_n = 0;
  for (const auto& s : crlb) {
    Eigen::Matrix4d J = s.info_unit_sigma / (sigma_px * sigma_px);
    if (std::isfinite(s.yaw_prior_var)) J(3, 3) += 1.0 / s.yaw_prior_var;
    Eigen::Vector4d g;
    g << s.p_B.normalized(), 0.0;
    const Eigen::FullPivLU<Eigen::Matrix4d> lu(J);
    if (!lu.isInvertible()) continue;
    const double var = g.dot(lu.solve(g));
    if (std::isfinite(var) && var > 0.0) { bound_sum += var; ++bound_n; }
  }
  const double crlb_rmse = bound_n > 0 ? std::sqrt(bound_sum / bound_n) : std::nan("");
  const double ratio = Stats::rmse(crlb_d_err) / crlb_rmse;

  nlohmann::json out;
  out["overall"] = bins[0].json();
  out["bins"] = {{"2-5", bins[1].json()}, {"5-10", bins[2].json()}, {"10-15", bins[3].json()}};
  out["ranging_2_10"] = bins[4].json();  // The acceptance range of the UVDAR issue (fixes only).
  nlohmann::json by = nlohmann::json::object(), measured = nlohmann::json::object();
  for (int si = 0; si < 4; ++si) {
    by[kSpeedKeys[si]] = Stats::number(Stats::ratio(by_speed[si].decoded_right, by_speed[si].decoded));
    measured[kSpeedKeys[si]] = Stats::number(speed_measured_n[si] ? speed_measured_sum[si] / speed_measured_n[si] : std::nan(""));
  }
  out["id_accuracy_by_speed"] = by;
  out["measured_image_speed_px_per_frame"] = measured;
  out["crlb_ratio_distance"] = Stats::number(ratio);
  out["crlb_rmse_distance_m"] = Stats::number(crlb_rmse);
  out["crlb_fixes"] = bound_n;
  const double frames = static_cast<double>(std::max(1L, camera_frames));
  out["us_per_frame"] = {{"detection", timing_sum.detection_us / frames},
                         {"decoding", timing_sum.decoding_us / frames},
                         {"ranging_tracking", (timing_sum.ranging_us + filter_us) / frames},
                         {"plain_read", plain_read_us / frames}};
  out["tracked"] = {{"overall", tracked[0].json()},
                    {"bins", {{"2-5", tracked[1].json()}, {"5-10", tracked[2].json()}, {"10-15", tracked[3].json()}}}};
  out["pixel_sigma_px"] = Stats::number(sigma_px);
  out["track_pixel_sigma_px"] = Stats::number(track_n > 0 ? std::sqrt(track_sq / static_cast<double>(track_n)) : std::nan(""));
  out["target_frames"] = target_frames;
  out["camera_frames"] = camera_frames;
  out["targets_per_camera_frame"] = visible_targets_sum / static_cast<double>(std::max(1L, scored_camera_frames));
  out["single_marker_fixes"] = single_marker_fixes;
  out["by_markers"] = {{"1", by_markers[0].json()}, {"2", by_markers[1].json()}, {"3", by_markers[2].json()},
                       {"4+", by_markers[3].json()}};
  out["ghost_fixes"] = ghost_fixes;
  out["seed"] = opt.seed;
  out["options"] = {{"episodes_per_speed", opt.episodes_per_speed}, {"targets", opt.targets}, {"frames", opt.frames},
                    {"warmup_frames", opt.warmup_frames}, {"fix_every", opt.fix_every},
                    {"elevation_min_rad", opt.elevation_min_rad}, {"elevation_max_rad", opt.elevation_max_rad}};
  (void)sink;
  return out;
}

}  // namespace uvswarm::sim
