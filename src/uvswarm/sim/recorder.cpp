#include "uvswarm/sim/recorder.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"

namespace uvswarm::sim {

namespace {

std::FILE* open_or_throw(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot create the file");
  return f;
}

// Non-finite numbers are written as JSON null.
nlohmann::ordered_json number_or_null(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

// Each configured fault: its settings and what it injected (a window open to the end: duration null).
nlohmann::ordered_json faults_json(const FaultSpec& f, const FaultCounts& c) {
  using json = nlohmann::ordered_json;
  json j = json::object();
  const auto window = [](const FaultWindow& w) {
    return json{{"start_s", w.start_s}, {"duration_s", number_or_null(w.duration_s)}};
  };
  if (f.gnss_outage) {
    j["gnss_outage"] = window(f.gnss_outage->window);
    j["gnss_outage"]["fixes_withheld"] = c.gnss_fixes_withheld;
  }
  if (f.gnss_jump) {
    const Vec3& o = f.gnss_jump->offset_W;
    j["gnss_jump"] = {{"t_s", f.gnss_jump->t_s}, {"offset_W_m", {o.x(), o.y(), o.z()}}, {"fixes_offset", c.gnss_fixes_offset}};
  }
  if (f.imu_bias)
    j["imu_bias"] = {{"t_s", f.imu_bias->t_s}, {"accel_x_B_mps2", f.imu_bias->accel_mps2},
                     {"gyro_z_B_radps", f.imu_bias->gyro_radps}, {"samples_biased", c.imu_samples_biased}};
  if (f.camera_dark) {
    j["camera_dark"] = {{"camera", f.camera_dark->camera}};
    j["camera_dark"].update(window(f.camera_dark->window));
    j["camera_dark"]["frames_darkened"] = c.uv_frames_darkened;
  }
  if (f.laser) {
    j["laser"] = {{"mode", to_string(f.laser->mode)}};
    j["laser"].update(window(f.laser->window));
    j["laser"]["scans_replaced"] = c.laser_scans_replaced;
  }
  if (f.uvdar_latency) {
    j["uvdar_latency"] = window(f.uvdar_latency->window);
    j["uvdar_latency"]["seconds"] = f.uvdar_latency->delay_s;
    j["uvdar_latency"]["frames_delayed"] = c.uv_frames_delayed;
  }
  if (f.motor)
    j["motor"] = {{"agent", f.motor->agent}, {"motor", MotorFault::kMotor}, {"t_s", f.motor->t_s},
                  {"thrust_fraction", f.motor->thrust_fraction}, {"ticks_degraded", c.motor_ticks_degraded}};
  return j;
}

}  // namespace

CsvRecorder::CsvRecorder(const std::string& dir, const Scenario& sc) : dir_(dir) {
  traj_ = open_or_throw(dir + "/trajectories.csv");
  metrics_ = open_or_throw(dir + "/metrics.csv");
  neighbors_ = open_or_throw(dir + "/neighbors.csv");
  std::fputs("t_s,observer,id,agent,x_H_m,y_H_m,z_H_m,true_x_H_m,true_y_H_m,true_z_H_m\n", neighbors_);
  const bool uvdar = sc.neighbors.model == NeighborModel::kUvdar || sc.neighbors.model == NeighborModel::kUvdarPoints;
  if (uvdar && sc.output.camera_rate_hz > 0.0) {
    uv_ = open_or_throw(dir + "/uv.csv");
    std::fputs("t_s,observer,camera,kind,x_px,y_px,id\n", uv_);
    camera_period_s_ = 1.0 / sc.output.camera_rate_hz;
    // The binary codes share a dark run and the UAVs' LED clocks run in step, so samples at whole
    // half-seconds would all fall into it: start 0.3 s in.
    next_camera_t_s_ = 0.3;
  }
  std::fputs("t_s,agent,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad\n", traj_);
  std::fputs("t_s,mean_uav_distance_m,min_uav_distance_m,min_obstacle_distance_m,deviation_energy,order,union,"
             "connectivity,goal_reached_fraction,mean_nearest_neighbor_m\n",
             metrics_);
}

CsvRecorder::~CsvRecorder() {
  for (std::FILE* f : {traj_, metrics_, neighbors_, uv_})
    if (f) std::fclose(f);
}

void CsvRecorder::on_sample(const Simulator& sim) {
  const SimState& s = sim.state();
  const UvSensorSim* uv = sim.uv_sensor();
  const int n = static_cast<int>(s.p_W.size());
  for (int i = 0; i < n; ++i) {
    const agent::Onboard& a = sim.onboard(i);
    // Only estimates the model made at this very tick, so the truth beside them is simultaneous.
    if (std::abs(a.trace().t_s - s.t_s) > 1e-9) continue;
    const auto& nbs = a.model_neighbors();
    const auto& ids = a.model_neighbor_ids();
    for (std::size_t k = 0; k < nbs.size(); ++k) {
      const Vec3& x_H = nbs[k].x_m;
      // The neighbor it stands for: the ID is the agent's index, or with UVDAR its code (agents sharing
      // a code: the one nearest to the estimate).
      int j = -1;
      Vec3 t_H = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
      double best = std::numeric_limits<double>::infinity();
      // Candidates: agent ids[k], and with UVDAR every agent whose code is ids[k] (agent index mod codes).
      const int stride = uv ? uv->codebook().size() : n;
      for (int c = ids[k]; c >= 0 && c < n; c += stride) {
        if (c == i) continue;
        const Vec3 rel_H = geometry::unrotate_yaw(s.yaw_rad[static_cast<std::size_t>(i)], s.p_W[static_cast<std::size_t>(c)] - s.p_W[static_cast<std::size_t>(i)]);
        const double d = (rel_H - x_H).squaredNorm();
        if (d < best) { best = d; j = c; t_H = rel_H; }
      }
      std::fprintf(neighbors_, "%.3f,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", s.t_s, i, ids[k], j, x_H.x(), x_H.y(),
                   x_H.z(), t_H.x(), t_H.y(), t_H.z());
    }
  }
  if (!uv_ || !uv || s.t_s + 1e-9 < next_camera_t_s_) return;
  next_camera_t_s_ += camera_period_s_;
  if (next_camera_t_s_ <= s.t_s) next_camera_t_s_ = s.t_s + camera_period_s_;
  const int kHeldFrames = static_cast<int>(std::lround(0.1 * sim.scenario().neighbors.uvdar.fps));
  for (int i = 0; i < n; ++i) {
    const uvdar::Pipeline* pipe = sim.onboard(i).uvdar_pipeline();
    for (int c = 0; c < uv->cameras(); ++c) {
      // What the agent's blink decoder holds (id -1: not decoded yet or rejected): kind 0, a marker
      // lit in the latest frame; kind 2, one dark in it (blinking off) but seen within the last
      // 0.1 s (the codes have runs of dark frames, and the UAVs' LED clocks run in step).
      if (pipe)
        for (const uvdar::MarkerTrack& t : pipe->decoder(c).tracks())
          if (t.seen || t.misses <= kHeldFrames)
            std::fprintf(uv_, "%.3f,%d,%d,%d,%.2f,%.2f,%d\n", s.t_s, i, c, t.seen ? 0 : 2, t.x_px, t.y_px, t.id);
      // kind 1: the truth's lit blobs of the latest frame, with the code of the UAV they belong to.
      const auto& blobs = uv->last_blobs(i, c);
      const auto& src = uv->last_blob_sources(i, c);
      for (std::size_t b = 0; b < blobs.size(); ++b)
        std::fprintf(uv_, "%.3f,%d,%d,1,%.2f,%.2f,%d\n", s.t_s, i, c, blobs[b].x_px, blobs[b].y_px, uv->id_of(src[b].first));
    }
  }
}

void CsvRecorder::on_trajectory(const SimState& s) {
  for (std::size_t i = 0; i < s.p_W.size(); ++i) {
    const Vec3& p = s.p_W[i];
    const Vec3& v = s.v_W[i];
    std::fprintf(traj_, "%.3f,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f\n", s.t_s, i, p.x(), p.y(), p.z(), v.x(), v.y(),
                 v.z(), s.yaw_rad[i]);
  }
}

void CsvRecorder::on_metrics(const MetricsRow& r) {
  // Costly metrics are blank on the rows where they were not computed.
  char uni[32] = "", conn[32] = "", obs[32] = "";
  if (r.union_value) std::snprintf(uni, sizeof uni, "%.6g", *r.union_value);
  if (r.connectivity) std::snprintf(conn, sizeof conn, "%.6g", *r.connectivity);
  if (std::isfinite(r.min_obstacle_distance_m)) std::snprintf(obs, sizeof obs, "%.4f", r.min_obstacle_distance_m);
  std::fprintf(metrics_, "%.3f,%.4f,%.4f,%s,%.6g,%.6g,%s,%s,%.6g,%.4f\n", r.t_s, r.mean_uav_distance_m,
               r.min_uav_distance_m, obs, r.deviation_energy, r.order, uni, conn, r.goal_reached_fraction,
               r.mean_nearest_neighbor_m);
}

void CsvRecorder::close() {
  bool ok = true;
  for (std::FILE** f : {&traj_, &metrics_, &neighbors_, &uv_}) {
    if (*f == nullptr) continue;
    ok = ok && std::ferror(*f) == 0;
    ok = (std::fclose(*f) == 0) && ok;
    *f = nullptr;
  }
  if (!ok) throw std::runtime_error(dir_ + ": writing the CSV files failed (disk full?)");
}

nlohmann::ordered_json summary_json(const Scenario& s, const RunSummary& r, const RunInfo& info) {
  using json = nlohmann::ordered_json;
  const auto& m = s.swarm.agent.model;
  json j;
  j["scenario"] = s.name;
  j["scenario_file"] = s.file;
  j["seed"] = s.seed;
  j["agents"] = s.swarm.count;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = info.wall_time_s;
  j["realtime_factor"] = info.wall_time_s > 0 ? json(r.sim_time_s / info.wall_time_s) : json(nullptr);
  j["threads"] = info.threads;
  j["collisions"] = {{"uav_uav", r.collisions_uav_uav},
                     {"uav_obstacle", r.collisions_uav_obstacle},
                     {"uav_ground", r.collisions_uav_ground}};
  j["min_uav_distance_m"] = number_or_null(r.min_uav_distance_m);
  j["mean_uav_distance_m"] = r.mean_uav_distance_m;
  j["min_obstacle_distance_m"] = number_or_null(r.min_obstacle_distance_m);
  j["goal_reached_fraction"] = r.goal_reached_fraction;
  j["time_to_goal_s"] = r.time_to_goal_s ? json(*r.time_to_goal_s) : json(nullptr);
  j["goal_radius_m"] = s.swarm.goal_radius_m;
  j["order"] = r.order;
  j["deviation_energy"] = r.deviation_energy;
  j["lattice_spacing_m"] = r.lattice_spacing_m;
  j["settled_spacing_m"] = r.settled_spacing_m;
  j["smoothness"] = {{"mean_horizontal_accel_mps2", r.mean_horizontal_accel_mps2 ? json(*r.mean_horizontal_accel_mps2) : json(nullptr)},
                     {"path_ratio", r.path_ratio ? json(*r.path_ratio) : json(nullptr)}};
  j["perception"] = {{"neighbors", to_string(s.neighbors.model)}, {"obstacles", to_string(s.obstacles.model)}};
  j["flight"] = to_string(s.flight.model);
  // The one invariant (DESIGN §2) holds unless a scenario turned on the supervisor's radio.
  j["communication"] = s.flight.collision_avoidance;
  j["obstacles"] = {{"cylinders", s.world.cylinders.size()}, {"walls", s.world.walls.size()}};
  j["model"] = {{"neighbor_radius_m", m.neighbor_radius_m},     {"obstacle_radius_m", m.obstacle_radius_m},
                {"rate_hz", m.rate_hz},                         {"max_speed_mps", m.max_speed_mps},
                {"pair_spacing_m", swarm::pair_equilibrium_spacing_m(m)},
                {"neighbor_velocity", swarm::to_string(m.neighbor_velocity)},
                {"separation_aggregation", swarm::to_string(m.separation_aggregation)},
                {"repulsion_profile", swarm::to_string(m.repulsion_profile)},
                {"obstacle_aggregation", swarm::to_string(m.obstacle_aggregation)}};
  j["numerical_warnings"] = r.numerical_warnings;
  if (s.flight.model == FlightModel::kFull) {
    const FlightSummary& f = r.flight;
    j["flight_stack"] = {{"airframe", s.flight.airframe.name}, {"constraints", s.flight.constraints},
                         {"range_finder", s.flight.range_finder}, {"rate_hz", 1.0 / s.dt_s},
                         {"took_off", f.took_off}, {"takeoff_time_max_s", f.takeoff_time_max_s},
                         {"land", s.flight.land}, {"landed", f.landed},
                         {"min_altitude_m", s.swarm.agent.shaping.min_altitude_m},
                         {"collision_avoidance", s.flight.collision_avoidance},
                         {"radio_messages", f.radio_messages}, {"avoidance_manoeuvres", f.avoidance_manoeuvres},
                         {"estimator_rmse_m", f.estimator_rmse_m},
                         {"estimator_horizontal_rmse_m", f.estimator_horizontal_rmse_m},
                         {"estimator_vertical_rmse_m", f.estimator_vertical_rmse_m},
                         {"estimator_velocity_rmse_mps", f.estimator_velocity_rmse_mps},
                         {"estimator_bias_corrected_rmse_m", f.estimator_bias_corrected_rmse_m},
                         {"mpc_solves", f.mpc_solves}, {"mpc_mean_iterations", f.mpc_mean_iterations},
                         {"mpc_max_iterations", f.mpc_max_iterations}, {"mpc_inexact", f.mpc_inexact},
                         {"mpc_failures", f.mpc_failures}, {"mpc_softened", f.mpc_softened}};
  }
  if (s.neighbors.model == NeighborModel::kUvdar || s.neighbors.model == NeighborModel::kUvdarPoints)
    j["uvdar"] = {{"cameras", s.neighbors.uvdar.cameras}, {"blink", uvdar::to_string(s.neighbors.uvdar.blink)},
                  {"frames", r.uv_frames}, {"frames_lost", r.uv_frames_lost}, {"frames_with_sun", r.uv_frames_with_sun},
                  {"altitude_band_m", s.swarm.agent.shaping.altitude_band_m}, {"body_fixed", s.neighbors.uvdar.body_fixed}};
  if (s.obstacles.model == ObstacleModel::kLidar)
    j["lidar"] = {{"beams", s.obstacles.lidar.scanner.beams}, {"body_fixed", s.obstacles.lidar.body_fixed}, {"scans", r.lidar.scans},
                  {"scan_warnings", r.lidar.garbage_scans}, {"injected_garbage", r.lidar_injected_garbage},
                  {"invalid_returns", r.lidar.invalid_returns}, {"neighbor_groups", r.lidar.neighbor_groups},
                  {"circles_per_scan", r.lidar.scans ? static_cast<double>(r.lidar.circles) / r.lidar.scans : 0.0},
                  {"lines_per_scan", r.lidar.scans ? static_cast<double>(r.lidar.lines) / r.lidar.scans : 0.0}};
  if (s.faults.any()) j["faults"] = faults_json(s.faults, r.faults);
  j["self_check"] = {{"cameras_doubted", r.cameras_doubted}};
  if (!r.agents_why.empty()) {
    json why = json::array();
    for (const auto& w : r.agents_why)
      why.push_back({{"agent", w.agent}, {"goals_reached", w.goals_reached},
                     {"failsafe", w.failsafe.empty() ? json(nullptr) : json(w.failsafe)},
                     {"failsafe_t_s", w.failsafe.empty() ? json(nullptr) : json(w.failsafe_t_s)}, {"why", w.why}});
    j["agents_why"] = why;
  }
  return j;
}

nlohmann::ordered_json world_json(const Scenario& s) {
  using json = nlohmann::ordered_json;
  json cyl = json::array(), walls = json::array(), starts = json::array(), goals = json::array();
  for (const auto& c : s.world.cylinders)
    cyl.push_back({{"center", {c.center_W.x(), c.center_W.y()}}, {"radius", c.radius_m}, {"height", c.height_m}});
  for (const auto& w : s.world.walls)
    walls.push_back({{"from", {w.a_W.x(), w.a_W.y()}}, {"to", {w.b_W.x(), w.b_W.y()}}, {"thickness", w.thickness_m},
                     {"height", w.height_m}});
  for (const auto& p : s.swarm.start.positions_W) starts.push_back({p.x(), p.y(), p.z()});
  for (const auto& g : s.swarm.goals_W) goals.push_back({g.x(), g.y(), g.z()});
  json j = {{"cylinders", cyl}, {"walls", walls}, {"start_positions", starts}, {"goals", goals},
            {"goal_radius_m", s.swarm.goal_radius_m}, {"body_radius_m", s.swarm.body_radius_m}};
  // For the replay viewer (docs/viewer.md): each UAV's blink code (the IDs of neighbors.csv and
  // uv.csv) and the cameras of uv.csv's `camera` column, in order, with their optical axis in B.
  const auto& u = s.neighbors.uvdar;
  if (s.neighbors.model == NeighborModel::kUvdar || s.neighbors.model == NeighborModel::kUvdarPoints) {
    const uvdar::Codebook book =
        u.blink == uvdar::BlinkMode::kBinary ? uvdar::binary_codebook(u.fps) : uvdar::frequency_codebook(u.fps);
    json ids = json::array(), cams = json::array();
    for (int i = 0; i < s.swarm.count; ++i) ids.push_back(i % book.size());  // UvSensorSim::id_of
    for (const auto& m : uvdar::camera_rig(u.cameras)) {
      const Vec3 axis_B = m.R_BC.col(2);
      cams.push_back({{"name", m.name}, {"axis_B", {axis_B.x(), axis_B.y(), axis_B.z()}},
                      {"t_B_m", {m.t_BC_m.x(), m.t_BC_m.y(), m.t_BC_m.z()}}});
    }
    const uvdar::OcamModel& cam = uvdar::default_camera();
    j["uvdar"] = {{"ids", ids}, {"cameras", cams}, {"image_width_px", cam.width_px}, {"image_height_px", cam.height_px}};
  }
  return j;
}

void flatten_json(const nlohmann::ordered_json& j, const std::string& prefix,
                  std::vector<std::pair<std::string, nlohmann::ordered_json>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) flatten_json(*it, key, out);
    else out.emplace_back(key, *it);
  }
}

}  // namespace uvswarm::sim
