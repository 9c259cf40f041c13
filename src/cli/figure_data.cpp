// `uvswarm figure-data` (figure_data.hpp): the data of figures 6, 13 and 2/4 of the paper.
#include "figure_data.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "output_dir.hpp"
#include "uvswarm/sim/recorder.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/sim/simulator.hpp"
#include "uvswarm/sim/uv_sensor.hpp"
#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/uvdar/neighbor_filter.hpp"
#include "uvswarm/uvdar/pipeline.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::cli {
namespace {

using geometry::Vec3;
using Json = nlohmann::ordered_json;

Json vec(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json num(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

std::uint64_t parse_seed(const std::string& text) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try { v = std::stoull(text, &used); } catch (const std::exception&) { used = 0; }
  if (text.empty() || used != text.size() || text[0] == '-')
    throw world::InputError("--seed " + text + ": expected one non-negative integer");
  return static_cast<std::uint64_t>(v);
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.close();
  if (!f) throw std::runtime_error(path + ": cannot write the file");
}

double wrap(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

long ticks_of(double s, double dt) { return std::max(1L, std::lround(s / dt)); }

// ---------------------------------------------------------------------------------------------
// fig6: agent 0's model internals every `every_s`.

int fig6(const FigureDataOptions& opt) {
  const sim::Scenario sc = sim::load_scenario(opt.scenario, opt.sets, parse_seed(opt.seed));
  if (!(opt.every_s > 0.0)) throw world::InputError("--every must be > 0");
  StagedDir dir(opt.out);
  sim::Simulator simulator(sc, 1);
  const long total = std::lround(sc.duration_s / sc.dt_s);
  const long snap_every = ticks_of(opt.every_s, sc.dt_s), traj_every = ticks_of(0.1, sc.dt_s);
  Json snaps = Json::array(), traj = Json::array();
  for (long k = 1; k <= total; ++k) {
    simulator.step();
    const sim::SimState& st = simulator.state();
    if (k % traj_every == 0)
      traj.push_back(Json::array({st.t_s, st.p_W[0].x(), st.p_W[0].y(), st.p_W[0].z(), st.yaw_rad[0]}));
    if (k % snap_every != 0) continue;
    const agent::Onboard& a = simulator.onboard(0);
    if (a.trace().t_s < 0.0) continue;
    Json s;
    s["t_s"] = st.t_s;
    s["model_t_s"] = a.trace().t_s;
    s["true"] = {{"p_W", vec(st.p_W[0])}, {"v_W", vec(st.v_W[0])}, {"yaw_rad", st.yaw_rad[0]}};
    s["estimate"] = {{"p_W", vec(a.own().p_W)}, {"v_W", vec(a.own().v_W)}, {"yaw_rad", a.own().yaw_rad}};
    const auto& o = a.trace().out;
    s["force_H"] = {{"f_b", vec(o.f_b)}, {"f_n", vec(o.f_n)}, {"f", vec(o.f)}, {"v_mps", vec(o.v_mps)}};
    Json parts = Json::array();
    for (const auto& p : a.model_particles()) parts.push_back({{"x_H", vec(p.x_m)}, {"v_H", vec(p.v_mps)}});
    s["particles"] = parts;
    s["neighbors"] = static_cast<int>(a.model_neighbors().size());
    Json circles = Json::array(), segments = Json::array(), points = Json::array();
    if (const lidar::Extractor* ex = a.lidar_extractor()) {
      for (const auto& c : ex->circles()) circles.push_back({{"c_H", vec(c.c_H)}, {"radius_m", c.radius_m}});
      for (const auto& l : ex->segments()) segments.push_back({{"a_H", vec(l.a_H)}, {"b_H", vec(l.b_H)}});
      const auto& pts = ex->points();
      for (std::size_t i = 0; i < pts.size(); i += 2) points.push_back(Json::array({pts[i].p_H.x(), pts[i].p_H.y()}));
      s["obstacles_from"] = "lidar";
    } else {
      for (const auto& c : simulator.sensor_frame(0).circles)
        circles.push_back({{"c_H", vec(c.c_H)}, {"radius_m", c.radius_m}});
      for (const auto& l : simulator.sensor_frame(0).lines)
        segments.push_back({{"a_H", vec(l.p_nearest_H)}, {"b_H", vec(l.p_nearest_H)}, {"n_H", vec(l.n_H)}});
      s["obstacles_from"] = "known";
    }
    s["circles"] = circles;
    s["segments"] = segments;
    s["scan_points_H"] = points;
    snaps.push_back(s);
  }
  Json j;
  j["scenario"] = sc.name;
  j["seed"] = sc.seed;
  j["perception"] = {{"neighbors", simulator.onboard(0).uvdar_pipeline() ? "uvdar" : "other"},
                     {"obstacles", simulator.onboard(0).lidar_extractor() ? "lidar" : "known"}};
  j["flight"] = simulator.onboard(0).flight_stack() ? "full" : "kinematic";
  j["obstacle_radius_m"] = simulator.onboard(0).config().model.obstacle_radius_m;
  j["obstacle_margin_m"] = simulator.onboard(0).config().obstacles.margin_m;
  j["rate_hz"] = simulator.onboard(0).config().model.rate_hz;
  j["world"] = sim::world_json(sc);
  j["trajectory"] = traj;  // [t, x, y, z, yaw] at 10 Hz (truth)
  j["snapshots"] = snaps;
  write_file(dir.path() + "/fig6.json", j.dump(1) + "\n");
  dir.commit();
  if (!opt.quiet) std::printf("fig6: %zu snapshots -> %s/fig6.json\n", snaps.size(), opt.out.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------------
// fig13: a static ground observer, one UAV flying in front of its right camera.

struct Path {
  // Lissajous path centred 7.5 m in front of the right camera (-y of the observer), 3 m above the
  // ground (2 m above the observer): 4-13 m away, like the paper's figure 13 (2.5-13 m).
  static constexpr double kTx = 97.0, kTy = 61.0, kTz = 43.0, kTyaw = 150.0;
  Vec3 at(double t) const {
    return {6.0 * std::sin(2 * std::numbers::pi * t / kTx), -7.5 - 3.5 * std::sin(2 * std::numbers::pi * t / kTy + 0.5),
            2.0 + 1.5 * std::sin(2 * std::numbers::pi * t / kTz)};
  }
  Vec3 velocity(double t) const {
    const double w1 = 2 * std::numbers::pi / kTx, w2 = 2 * std::numbers::pi / kTy, w3 = 2 * std::numbers::pi / kTz;
    return {6.0 * w1 * std::cos(w1 * t), -3.5 * w2 * std::cos(w2 * t + 0.5), 1.5 * w3 * std::cos(w3 * t)};
  }
  double yaw(double t) const { return wrap(2 * std::numbers::pi * t / kTyaw); }  // one turn per 150 s
};

int fig13(const FigureDataOptions& opt) {
  if (!(opt.duration_s > 0.0 && opt.duration_s <= 7200.0)) throw world::InputError("--duration must be in (0, 7200] s");
  StagedDir dir(opt.out);
  const std::uint64_t seed = parse_seed(opt.seed);
  sim::Scenario sc;
  sc.name = "fig13";
  sc.seed = seed;
  sc.swarm.count = 2;
  sc.neighbors.model = sim::NeighborModel::kUvdar;
  sc.neighbors.uvdar.cameras = "paper";
  const sim::ObstacleIndex no_obstacles(sc.world, sc.neighbors.uvdar.max_range_m + 1.0);
  sim::UvSensorSim uv(sc, no_obstacles);
  uvdar::PipelineConfig pc;
  pc.codebook = uv.codebook();
  pc.layout = uv.layout();
  pc.mounts = uv.mounts();
  pc.own_id = uv.id_of(0);
  // A camera on a tripod, not on a UAV: no propellers or body in view (the mask keeps only the
  // fisheye's out-of-field corners).
  pc.own_airframe.props = 0;
  pc.own_airframe.radius_m = 0.01;
  pc.own_airframe.half_height_m = 0.01;
  uvdar::Pipeline pipe(pc);
  uvdar::NeighborFilter filter;  // In the observer's body frame B (it does not move).
  const double fps = sc.neighbors.uvdar.fps;
  const int fix_every = std::max(1, static_cast<int>(std::lround(fps / 10.0)));  // 10 Hz fixes
  const Vec3 observer(0.0, 0.0, 1.0);
  const Path path;
  const int target_id = uv.id_of(1);

  std::vector<Vec3> p(2), v(2, Vec3::Zero());
  std::vector<double> yaw(2, 0.0);
  p[0] = observer;
  sim::UniformGrid grid;
  agent::SensorFrame frame;
  std::string csv =
      "t_s,true_range_m,true_azimuth_rad,true_elevation_rad,fix_range_m,fix_azimuth_rad,fix_elevation_rad,fix_markers,"
      "track_range_m,track_azimuth_rad,track_elevation_rad,fix_error_m,track_error_m\n";
  std::vector<double> track_err, fix_err, fix_err_range, d_err, az_err, el_err;
  long samples = 0, tracked = 0;
  const long frames = std::lround(opt.duration_s * fps);
  for (long f = 0; f < frames; ++f) {
    const double t = (f + 1) / fps;
    p[1] = observer + path.at(t);
    v[1] = path.velocity(t);
    yaw[1] = path.yaw(t);
    grid.build(p, sc.neighbors.uvdar.max_range_m);
    uv.sense(0, sim::UvTruth{t, &p, &v, &yaw}, grid, frame);
    for (int c = 0; c < uv.cameras(); ++c) {
      const agent::UvFrame& uf = frame.uv[static_cast<std::size_t>(c)];
      if (uf.fresh && uf.image.data != nullptr) pipe.push_image(c, uf.t_s, uf.image);
    }
    if ((f + 1) % fix_every != 0) continue;
    const auto& fixes = pipe.measure();
    // As onboard (agent::Onboard): a one-marker fix is a bearing, one of >= 3 markers decisive.
    for (const auto& fx : fixes)
      filter.update(fx.id, fx.fix.p_B, fx.fix.cov_B, fx.t_s, fx.fix.markers >= 3,
                    fx.fix.markers == 1 ? fx.fix.p_B : Vec3::Zero());
    filter.prune(t);
    ++samples;
    const Vec3 truth = path.at(t);
    const geometry::Spherical st = geometry::to_spherical(truth);
    char buf[512];
    std::snprintf(buf, sizeof buf, "%.3f,%.4f,%.5f,%.5f", t, st.range_m, st.azimuth_rad, st.elevation_rad);
    csv += buf;
    const uvdar::NeighborFix* fix = nullptr;
    for (const auto& fx : fixes)
      if (fx.id == target_id) fix = &fx;
    double fe = std::nan("");
    if (fix) {
      const Vec3 truth_fix = path.at(fix->t_s);
      const geometry::Spherical sf = geometry::to_spherical(fix->fix.p_B), stf = geometry::to_spherical(truth_fix);
      fe = (fix->fix.p_B - truth_fix).norm();
      fix_err.push_back(fe);
      if (fix->fix.markers >= 2) fix_err_range.push_back(fe);
      std::snprintf(buf, sizeof buf, ",%.4f,%.5f,%.5f,%d", sf.range_m, sf.azimuth_rad, sf.elevation_rad, fix->fix.markers);
      (void)stf;
    } else {
      std::snprintf(buf, sizeof buf, ",,,,0");
    }
    csv += buf;
    const uvdar::NeighborTrack* tr = nullptr;
    for (const auto& k : filter.tracks())
      if (k.id == target_id && filter.is_confirmed(k)) tr = &k;
    double te = std::nan("");
    if (tr) {
      // The track's estimate now (extrapolated from its last fix, as the onboard software uses it).
      const Vec3 est = tr->p_W + tr->v_W * std::min(t - tr->t_s, 0.5);
      const geometry::Spherical se = geometry::to_spherical(est);
      te = (est - truth).norm();
      track_err.push_back(te);
      d_err.push_back(se.range_m - st.range_m);
      az_err.push_back(wrap(se.azimuth_rad - st.azimuth_rad));
      el_err.push_back(se.elevation_rad - st.elevation_rad);
      ++tracked;
      std::snprintf(buf, sizeof buf, ",%.4f,%.5f,%.5f", se.range_m, se.azimuth_rad, se.elevation_rad);
    } else {
      std::snprintf(buf, sizeof buf, ",,,");
    }
    csv += buf;
    std::snprintf(buf, sizeof buf, ",%s,%s\n", std::isfinite(fe) ? std::to_string(fe).c_str() : "",
                  std::isfinite(te) ? std::to_string(te).c_str() : "");
    csv += buf;
    if (!opt.quiet && samples % 500 == 0)
      std::fprintf(stderr, "\rfig13: %.0f/%.0f s", t, opt.duration_s);
  }
  if (!opt.quiet) std::fprintf(stderr, "\n");
  const auto rmse = [](const std::vector<double>& e) {
    if (e.empty()) return std::nan("");
    double s = 0;
    for (double x : e) s += x * x;
    return std::sqrt(s / static_cast<double>(e.size()));
  };
  const auto quantile = [](std::vector<double> e, double q) {
    if (e.empty()) return std::nan("");
    std::sort(e.begin(), e.end());
    const double pos = q * static_cast<double>(e.size() - 1);
    const std::size_t i = static_cast<std::size_t>(pos);
    const double frac = pos - static_cast<double>(i);
    return i + 1 < e.size() ? e[i] * (1 - frac) + e[i + 1] * frac : e[i];
  };
  Json qs = Json::array();
  for (int k = 0; k <= 100; ++k) qs.push_back(num(quantile(track_err, k / 100.0)));
  Json j;
  j["seed"] = seed;
  j["duration_s"] = opt.duration_s;
  j["observer"] = {{"p_W", vec(observer)}, {"cameras", "paper"}, {"frame", "observer body B (yaw 0), origin 1 m above the ground"}};
  j["path"] = "a Lissajous path x = 6 sin(2 pi t/97), y = -7.5 - 3.5 sin(2 pi t/61 + 0.5), z = 2 + 1.5 sin(2 pi t/43) m relative to the observer (4-13 m away, in front of its right camera), yaw one turn per 150 s";
  j["samples"] = samples;
  j["tracked_fraction"] = samples ? static_cast<double>(tracked) / static_cast<double>(samples) : 0.0;
  j["track_rmse_3d_m"] = num(rmse(track_err));
  j["track_median_3d_m"] = num(quantile(track_err, 0.5));
  j["track_rmse_range_m"] = num(rmse(d_err));
  j["track_rmse_azimuth_rad"] = num(rmse(az_err));
  j["track_rmse_elevation_rad"] = num(rmse(el_err));
  j["fix_rmse_3d_m"] = num(rmse(fix_err));
  j["fix_median_3d_m"] = num(quantile(fix_err, 0.5));
  j["fix_rmse_3d_range_fixes_m"] = num(rmse(fix_err_range));
  j["fixes"] = static_cast<long>(fix_err.size());
  j["track_error_quantiles_m"] = qs;  // 0, 0.01, ..., 1
  write_file(dir.path() + "/fig13.csv", csv);
  write_file(dir.path() + "/fig13.json", j.dump(1) + "\n");
  dir.commit();
  if (!opt.quiet)
    std::printf("fig13: %ld samples, tracked %.1f %%, 3D RMSE %.3f m, median %.3f m -> %s/\n", samples,
                100.0 * j["tracked_fraction"].get<double>(), rmse(track_err), quantile(track_err, 0.5), opt.out.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------------
// uvframe: one camera frame of a swarm member with what its pipeline made of it.

struct FrameScore {
  int decoded = -1, points = -1;
  bool operator>(const FrameScore& o) const { return decoded != o.decoded ? decoded > o.decoded : points > o.points; }
};

FrameScore score(const sim::Simulator& s, int i, int c) {
  const auto* pipe = s.onboard(i).uvdar_pipeline();
  FrameScore r{0, static_cast<int>(pipe->last_points(c).size())};
  for (const auto& tr : pipe->decoder(c).tracks())
    if (tr.seen && tr.id >= 0) ++r.decoded;
  return r;
}

std::optional<Json> pixel_of(const uvdar::CameraMount& m, const Vec3& p_B) {
  const Vec3 p_C = m.R_BC.transpose() * (p_B - m.t_BC_m);
  if (p_C.z() <= -0.99 * p_C.norm() || p_C.norm() < 1e-6) return std::nullopt;  // behind the lens
  const uvdar::Pixel px = uvdar::project_C(uvdar::default_camera(), p_C);
  if (!(px.col_px >= 0 && px.col_px < 752 && px.row_px >= 0 && px.row_px < 480)) return std::nullopt;
  // Keep only directions the lens covers (the fisheye sees ~90 deg off its axis, not behind).
  if (std::atan2(std::hypot(p_C.x(), p_C.y()), p_C.z()) > 1.62) return std::nullopt;
  return Json::array({px.col_px, px.row_px});
}

int uvframe(const FigureDataOptions& opt) {
  const sim::Scenario sc = sim::load_scenario(opt.scenario, opt.sets, parse_seed(opt.seed));
  if (sc.neighbors.model != sim::NeighborModel::kUvdar)
    throw world::InputError("figure-data uvframe: needs --set perception.neighbors.model=uvdar (rendered frames)");
  if (!(opt.time_s > 0.0 && opt.time_s + 0.3 < sc.duration_s))
    throw world::InputError("--time must be in (0, duration - 0.3) s");
  const int n = sc.swarm.count;
  if (opt.agent >= n) throw world::InputError("--agent " + std::to_string(opt.agent) + ": the scenario has " + std::to_string(n) + " UAVs");
  StagedDir dir(opt.out);
  sim::Simulator simulator(sc, 1);
  simulator.keep_uv_images();  // The frames are read after each step.
  while (simulator.state().t_s + 1e-9 < opt.time_s) simulator.step();
  const int cams = simulator.uv_sensor()->cameras();
  if (opt.camera >= cams) throw world::InputError("--camera " + std::to_string(opt.camera) + ": the rig has " + std::to_string(cams) + " cameras");

  FrameScore best;
  cv::Mat image;
  Json best_json;
  const long look_ticks = std::lround(0.3 / sc.dt_s);
  for (long k = 0; k < look_ticks; ++k) {
    simulator.step();
    for (int i = 0; i < n; ++i) {
      if (opt.agent >= 0 && i != opt.agent) continue;
      const agent::SensorFrame& fr = simulator.sensor_frame(i);
      for (int c = 0; c < cams; ++c) {
        if (opt.camera >= 0 && c != opt.camera) continue;
        const agent::UvFrame& uf = fr.uv[static_cast<std::size_t>(c)];
        if (!uf.fresh || uf.image.data == nullptr) continue;
        const FrameScore sc_now = score(simulator, i, c);
        if (!(sc_now > best)) continue;
        best = sc_now;
        cv::Mat view(uf.image.height_px, uf.image.width_px, CV_8UC1, const_cast<std::uint8_t*>(uf.image.data),
                     static_cast<std::size_t>(uf.image.stride_bytes));
        image = view.clone();
        // What this camera's pipeline saw.
        const auto* pipe = simulator.onboard(i).uvdar_pipeline();
        const auto* sensor = simulator.uv_sensor();
        const uvdar::CameraMount& mount = sensor->mounts()[static_cast<std::size_t>(c)];
        Json j;
        j["scenario"] = sc.name;
        j["seed"] = sc.seed;
        j["t_s"] = uf.t_s;
        j["agent"] = i;
        j["own_id"] = sensor->id_of(i);
        j["camera"] = c;
        j["camera_name"] = mount.name;
        j["width_px"] = uf.image.width_px;
        j["height_px"] = uf.image.height_px;
        j["flight"] = simulator.flight_sim() ? "full" : "kinematic";
        Json pts = Json::array();
        for (const auto& pt : pipe->last_points(c)) pts.push_back({{"x_px", pt.x_px}, {"y_px", pt.y_px}, {"peak", pt.peak}});
        j["detections"] = pts;
        Json tracks = Json::array();
        for (const auto& tr : pipe->decoder(c).tracks())
          tracks.push_back({{"x_px", tr.x_px}, {"y_px", tr.y_px}, {"id", tr.id}, {"seen", tr.seen}});
        j["decoder_tracks"] = tracks;
        Json blobs = Json::array();
        const auto& bl = sensor->last_blobs(i, c);
        const auto& src = sensor->last_blob_sources(i, c);
        for (std::size_t b = 0; b < bl.size(); ++b)
          blobs.push_back({{"x_px", bl[b].x_px}, {"y_px", bl[b].y_px}, {"uav", src[b].first},
                           {"id", sensor->id_of(src[b].first)}, {"energy_dn", bl[b].energy_dn}});
        j["truth_blobs"] = blobs;
        // The agent's neighbor estimates (confirmed tracks, in its odometry frame) and the truth.
        const agent::OwnState& own = simulator.onboard(i).own();
        const sim::SimState& st = simulator.state();
        // The UV sensor renders every UAV level, at its true position and yaw (sim::UvTruth has no
        // attitude), so the truth is projected the same way.
        const geometry::Mat3 R_WB = geometry::yaw_matrix(st.yaw_rad[static_cast<std::size_t>(i)]);
        Json nbs = Json::array();
        const auto& filt = simulator.onboard(i).uvdar_filter();
        for (const auto& tr : filt.tracks()) {
          if (!filt.is_confirmed(tr)) continue;
          const Vec3 p_now = tr.p_W + tr.v_W * std::clamp(uf.t_s - tr.t_s, 0.0, 0.5);
          const Vec3 p_B = geometry::unrotate_yaw(own.yaw_rad, p_now - own.p_W);
          int who = -1;
          for (int k2 = 0; k2 < n; ++k2)
            if (k2 != i && sensor->id_of(k2) == tr.id) who = k2;
          Json e{{"id", tr.id}, {"uav", who}, {"estimate_B", vec(p_B)}, {"estimate_range_m", p_B.norm()}};
          const auto px = pixel_of(mount, p_B);
          e["estimate_px"] = px ? *px : Json(nullptr);
          if (who >= 0) {
            const Vec3 t_B = R_WB.transpose() * (st.p_W[static_cast<std::size_t>(who)] - st.p_W[static_cast<std::size_t>(i)]);
            e["true_B"] = vec(t_B);
            e["true_range_m"] = t_B.norm();
            const auto tp = pixel_of(mount, t_B);
            e["true_px"] = tp ? *tp : Json(nullptr);
          }
          nbs.push_back(e);
        }
        j["neighbors"] = nbs;
        best_json = j;
      }
    }
  }
  if (image.empty()) throw std::runtime_error("figure-data uvframe: no camera frame in (T, T + 0.3 s]");
  if (!cv::imwrite(dir.path() + "/frame.png", image)) throw std::runtime_error("cannot write frame.png");
  // The own-body mask of that camera, for drawing.
  const auto& mask = simulator.uv_sensor()->mask(best_json["camera"].get<int>());
  cv::Mat m(image.rows, image.cols, CV_8UC1, const_cast<std::uint8_t*>(mask.data()));
  if (!cv::imwrite(dir.path() + "/mask.png", m)) throw std::runtime_error("cannot write mask.png");
  write_file(dir.path() + "/frame.json", best_json.dump(1) + "\n");
  dir.commit();
  if (!opt.quiet)
    std::printf("uvframe: agent %d camera %d at t = %.3f s: %d decoded markers, %d detections -> %s/\n",
                best_json["agent"].get<int>(), best_json["camera"].get<int>(), best_json["t_s"].get<double>(), best.decoded,
                best.points, opt.out.c_str());
  return 0;
}

}  // namespace

void add_figure_data_command(CLI::App& app, FigureDataOptions& opt) {
  opt.command = app.add_subcommand("figure-data", "Data of the paper's figures the run files do not hold "
                                                  "(fig6, fig13, uvframe); used by tools/report/report.py.");
  auto* c = opt.command;
  c->add_option("what", opt.what, "fig6 | fig13 | uvframe")->required()->check(CLI::IsMember({"fig6", "fig13", "uvframe"}));
  c->add_option("scenario", opt.scenario, "Scenario YAML file (fig6, uvframe)");
  c->add_option("--out", opt.out, "Output directory; replaced whole on success")->required();
  c->add_option("--seed", opt.seed, "Seed (default 1)");
  c->add_option("--set", opt.sets, "Override a scenario key (fig6, uvframe; repeatable)");
  c->add_option("--every", opt.every_s, "fig6: snapshot period, s (default 0.5)");
  c->add_option("--duration", opt.duration_s, "fig13: flight time, s (default 300)");
  c->add_option("--time", opt.time_s, "uvframe: look at the frames from this time on, s (default 20)");
  c->add_option("--agent", opt.agent, "uvframe: the observing UAV (default: the one whose camera decodes most)");
  c->add_option("--camera", opt.camera, "uvframe: its camera index (default: chosen likewise)");
  c->add_flag("--quiet,-q", opt.quiet, "Print nothing but errors");
  c->footer("\nfig6 SCENARIO: agent 0's virtual particles, extracted obstacles and forces every --every s -> fig6.json\n"
            "fig13: a static ground observer (paper camera pair, 1 m up) and one UAV flying 4-13 m in front of it,\n"
            "       rendered frames through the onboard pipeline and filter, against the truth -> fig13.csv, fig13.json\n"
            "uvframe SCENARIO --time T (uvdar level): one camera frame with detections, IDs and estimated\n"
            "       neighbors -> frame.png, mask.png, frame.json\n"
            "Files and fields: docs/RESULTS.md, tools/report/report.py.");
}

int run_figure_data_command(const FigureDataOptions& opt) {
  if ((opt.what == "fig6" || opt.what == "uvframe") && opt.scenario.empty())
    throw world::InputError("figure-data " + opt.what + ": give a SCENARIO file");
  if (opt.what == "fig6") return fig6(opt);
  if (opt.what == "fig13") return fig13(opt);
  return uvframe(opt);
}

}  // namespace uvswarm::cli
