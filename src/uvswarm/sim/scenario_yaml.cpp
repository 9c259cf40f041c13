// Scenario YAML -> validated Scenario. The schema is documented key by key in docs/scenarios.md;
// keep the two in step.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"
#include "uvswarm/world/dart_grid.hpp"
#include "uvswarm/world/random.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::sim {

using world::InputError;
using world::MapReader;

std::string to_string(NeighborModel m) {
  switch (m) {
    case NeighborModel::kIdeal: return "ideal";
    case NeighborModel::kNoisy: return "noisy";
    case NeighborModel::kUvdarPoints: return "uvdar-points";
    case NeighborModel::kUvdar: return "uvdar";
  }
  return "?";
}
std::string to_string(ObstacleModel m) { return m == ObstacleModel::kKnown ? "known" : "lidar"; }
std::string to_string(FlightModel m) { return m == FlightModel::kKinematic ? "kinematic" : "full"; }
std::string to_string(LaserFaultMode m) { return m == LaserFaultMode::kNone ? "none" : "garbage"; }

namespace {

constexpr double kInf = MapReader::kInf;
// At most this many trunks in a generated forest (density x area): the count is an int, 200 darts each.
constexpr int kMaxForestTrunks = 1'000'000;
// Obstacles inflated by 0.2 m onboard: no trunk contact in 400 runs (docs/swarm_model.md).
constexpr double kDefaultObstacleMargin_m = 0.2;
constexpr double kFullFlightGoalMargin_m = 1.0;  // swarm.goal_margin at the full flight level (docs/scenarios.md).
// swarm.min_altitude: a laser tilted 12 deg (the 90th percentile in flight) meets the ground 4.8 m
// ahead from 1 m up, beyond the obstacle radius plus the stopping distance at v_m (docs/scenarios.md).
constexpr double kDefaultFloor_m = 1.0;
constexpr bool kExclusive = true;

void read_world(MapReader& r, Scenario& s, std::optional<world::ForestSpec>& forest,
                std::optional<std::uint64_t>& forest_seed, double& keep_out_margin, bool& clear_goals) {
  for (MapReader& c : r.map_list("cylinders")) {
    geometry::Cylinder cyl;
    if (!c.has("center")) c.fail("", "a cylinder needs 'center: [x, y]'");
    cyl.center_W = c.vec2("center", {0, 0});
    cyl.radius_m = c.number("radius", 0.2, 0.0, kInf, kExclusive);
    cyl.height_m = c.number("height", 20.0, 0.0, kInf, kExclusive);
    c.finish();
    s.world.cylinders.push_back(cyl);
  }
  for (MapReader& w : r.map_list("walls")) {
    geometry::Wall wall;
    if (!w.has("from") || !w.has("to")) w.fail("", "a wall needs 'from: [x, y]' and 'to: [x, y]'");
    wall.a_W = w.vec2("from", {0, 0});
    wall.b_W = w.vec2("to", {0, 0});
    wall.thickness_m = w.number("thickness", 0.3, 0.0, kInf, kExclusive);
    wall.height_m = w.number("height", 20.0, 0.0, kInf, kExclusive);
    w.finish();
    s.world.walls.push_back(wall);
  }
  if (auto f = r.map("forest")) {
    world::ForestSpec spec;
    spec.min_W = f->vec2("min", spec.min_W);
    spec.max_W = f->vec2("max", spec.max_W);
    if (spec.max_W.x() <= spec.min_W.x() || spec.max_W.y() <= spec.min_W.y())
      f->fail("max", "'world.forest.max' must exceed 'world.forest.min' in x and y");
    spec.density_per_m2 = f->number("density", spec.density_per_m2, 0.0, 10.0, kExclusive);
    const double trunks = spec.density_per_m2 * (spec.max_W - spec.min_W).prod();
    if (trunks > kMaxForestTrunks)
      f->fail("density", "'world.forest' asks for " + std::to_string(std::lround(std::min(trunks, 1e18))) +
                             " trunks (density x area); at most " + std::to_string(kMaxForestTrunks));
    spec.radius_min_m = f->number("radius_min", spec.radius_min_m, 0.0, kInf, kExclusive);
    spec.radius_max_m = f->number("radius_max", spec.radius_max_m, spec.radius_min_m, kInf);
    spec.min_spacing_m = f->number("min_spacing", spec.min_spacing_m, 2.0 * spec.radius_max_m, kInf, kExclusive);
    // Trunk centres at least d apart in an a x b rectangle: at most 2ab/(sqrt(3) d^2) + (a+b)/d + 1
    // (Groemer's bound for a convex region). A request above it can never be met.
    const geometry::Vec2 ab = spec.max_W - spec.min_W;
    const double d = spec.min_spacing_m;
    const double fit = 2.0 * ab.prod() / (std::sqrt(3.0) * d * d) + ab.sum() / d + 1.0;
    if (trunks > fit)
      f->fail("density", "'world.forest' asks for " + std::to_string(std::lround(trunks)) +
                             " trunks (density x area), but at min_spacing " + std::to_string(d) +
                             " m the region holds at most " + std::to_string(static_cast<long>(fit)));
    spec.height_m = f->number("height", spec.height_m, 0.0, kInf, kExclusive);
    keep_out_margin = f->number("keep_out", 2.0, 0.0, kInf);
    clear_goals = f->boolean("clear_goals", false);
    if (auto seed = f->optional_number("seed", 0.0, 9.0e15)) {
      if (*seed != std::floor(*seed)) f->fail("seed", "'world.forest.seed' must be a whole number");
      forest_seed = static_cast<std::uint64_t>(*seed);
    }
    f->finish();
    forest = spec;
  }
  r.finish();
}

swarm::ModelParams read_model(std::optional<MapReader> m, double max_rate_hz, bool& printed_preset) {
  printed_preset = false;
  if (!m) return swarm::ModelParams::tuned();
  const std::string preset = m->choice("preset", "tuned", {"tuned", "printed"});
  printed_preset = preset == "printed";
  swarm::ModelParams p = preset == "printed" ? swarm::ModelParams::printed() : swarm::ModelParams::tuned();
  p.neighbor_radius_m = m->number("neighbor_radius", p.neighbor_radius_m, 0.0, kInf, kExclusive);
  p.obstacle_radius_m = m->number("obstacle_radius", p.obstacle_radius_m, 0.0, kInf, kExclusive);
  p.rate_hz = m->number("rate", p.rate_hz, 0.0, max_rate_hz, kExclusive);
  const double old_max_speed = p.max_speed_mps;
  p.max_speed_mps = m->number("max_speed", p.max_speed_mps, 0.0, kInf, kExclusive);
  // The goal speed follows v_m unless set.
  if (p.goal.speed_mps == old_max_speed) p.goal.speed_mps = p.max_speed_mps;
  p.cohesion_weight = m->number("cohesion_weight", p.cohesion_weight, 0.0, kInf);
  p.alignment_weight = m->number("alignment_weight", p.alignment_weight, 0.0, kInf);
  const std::string profile = m->choice("repulsion_profile", std::string(swarm::to_string(p.repulsion_profile)),
                                        {"printed", "hold_peak", "unit"});
  p.repulsion_profile = profile == "hold_peak" ? swarm::RepulsionProfile::kHoldPeak
                         : profile == "unit"    ? swarm::RepulsionProfile::kUnit
                                                : swarm::RepulsionProfile::kPrinted;
  const auto sep = m->optional_number("separation_weight", 0.0, kInf);
  const auto spacing = m->optional_number("desired_spacing", 0.0, p.neighbor_radius_m, kExclusive);
  if (sep && spacing)
    m->fail("desired_spacing", "set either 'swarm.model.separation_weight' or 'swarm.model.desired_spacing', not both");
  if (spacing && *spacing >= p.neighbor_radius_m)
    m->fail("desired_spacing", "'swarm.model.desired_spacing' must be below neighbor_radius");
  if (sep) p.separation_weight = *sep;
  else if (spacing) p.separation_weight = swarm::separation_weight_for_spacing(*spacing, p.neighbor_radius_m, p.cohesion_weight, p.repulsion_profile);
  else if (preset == "tuned") {
    // Keep the tuned spacing when R_n or the cohesion weight were changed.
    const double d = swarm::pair_equilibrium_spacing_m(swarm::ModelParams::tuned());
    if (d < p.neighbor_radius_m)
      p.separation_weight = swarm::separation_weight_for_spacing(d, p.neighbor_radius_m, p.cohesion_weight, p.repulsion_profile);
  }
  p.obstacle_weight = m->number("obstacle_weight", p.obstacle_weight, 0.0, kInf);
  p.obstacle_velocity_weight = m->number("obstacle_velocity_weight", p.obstacle_velocity_weight, 0.0, kInf);
  p.obstacle_circulation_weight = m->number("obstacle_circulation_weight", p.obstacle_circulation_weight, 0.0, kInf);
  p.goal_weight = m->number("goal_weight", p.goal_weight, 0.0, kInf);
  p.goal.speed_mps = m->number("goal_speed", p.goal.speed_mps, 0.0, kInf);
  p.goal.slow_radius_m = m->number("goal_slow_radius", p.goal.slow_radius_m, 0.0, kInf);
  const std::string nv = m->choice("neighbor_velocity", std::string(swarm::to_string(p.neighbor_velocity)),
                                   {"neighbor", "printed"});
  p.neighbor_velocity = nv == "printed" ? swarm::NeighborVelocity::kPrinted : swarm::NeighborVelocity::kNeighbor;
  const std::string side = m->choice("circulation_side", std::string(swarm::to_string(p.circulation_side)),
                                     {"ccw", "goal"});
  p.circulation_side = side == "goal" ? swarm::CirculationSide::kGoal : swarm::CirculationSide::kCounterClockwise;
  p.circulation_release_radius_m =
      m->number("circulation_release_radius", p.circulation_release_radius_m, 0.0, kInf);
  p.circulation_yields_cohesion = m->boolean("circulation_yields_cohesion", p.circulation_yields_cohesion);
  p.circulation_stall_time_s = m->number("circulation_stall_time", p.circulation_stall_time_s, 0.0, kInf);
  p.circulation_stall_distance_m = m->number("circulation_stall_distance", p.circulation_stall_distance_m, 0.0, kInf);
  const std::string sep_agg = m->choice(
      "separation_aggregation", std::string(swarm::to_string(p.separation_aggregation)), {"mean", "sum"});
  p.separation_aggregation =
      sep_agg == "sum" ? swarm::SeparationAggregation::kSum : swarm::SeparationAggregation::kMean;
  const std::string agg = m->choice("obstacle_aggregation", std::string(swarm::to_string(p.obstacle_aggregation)),
                                    {"mean", "sum", "nearest"});
  p.obstacle_aggregation = agg == "mean"  ? swarm::ObstacleAggregation::kMean
                           : agg == "sum" ? swarm::ObstacleAggregation::kSum
                                          : swarm::ObstacleAggregation::kNearest;
  m->finish();
  return p;
}

void read_swarm(MapReader& r, Scenario& s) {
  SwarmSpec& sw = s.swarm;
  const bool has_count = r.has("count");
  sw.count = r.integer("count", 1, 1, 100000);
  if (auto st = r.map("start")) {
    sw.start.positions_W = st->vec3_list("positions");
    sw.start.region_center_W = st->vec3("center", sw.start.region_center_W);
    sw.start.region_radii_m = st->vec3("radii", sw.start.region_radii_m);
    if (sw.start.region_radii_m.minCoeff() < 0) st->fail("radii", "'swarm.start.radii' must be >= 0");
    sw.start.min_spacing_m = st->number("min_spacing", sw.start.min_spacing_m, 0.0, kInf, kExclusive);
    sw.start.yaw_rad = st->number("yaw", 0.0, -2 * M_PI, 2 * M_PI);
    if (!sw.start.positions_W.empty()) {
      if (has_count && static_cast<int>(sw.start.positions_W.size()) != sw.count)
        st->fail("positions", "'swarm.start.positions' holds " + std::to_string(sw.start.positions_W.size()) +
                                  " positions but 'swarm.count' is " + std::to_string(sw.count));
      sw.count = static_cast<int>(sw.start.positions_W.size());
    }
    st->finish();
  }
  if (r.has("goal") && r.has("goals")) r.fail("goal", "set either 'swarm.goal' or 'swarm.goals', not both");
  if (r.has("goal")) sw.goals_W.push_back(r.vec3("goal", {0, 0, 0}));
  else sw.goals_W = r.vec3_list("goals");
  // A loop: the sequence flown `laps` times, its last goal leading back to its first.
  const int laps = r.integer("laps", 1, 1, 10000);
  if (laps > 1 && sw.goals_W.empty()) r.fail("laps", "'swarm.laps' repeats the goals: set 'swarm.goals' too");
  if (laps > 1 && sw.goals_W.size() * static_cast<std::size_t>(laps) > 10000)
    r.fail("laps", "'swarm.laps' x " + std::to_string(sw.goals_W.size()) + " goals is over 10000 goals");
  const std::vector<geometry::Vec3> lap = sw.goals_W;
  for (int i = 1; i < laps; ++i) sw.goals_W.insert(sw.goals_W.end(), lap.begin(), lap.end());
  sw.goal_radius_m = r.number("goal_radius", 0.0, 0.0, kInf);
  // The onboard software's keys of this section, into their stages (the rest: resolve_agent_config).
  agent::AgentConfig& ag = sw.agent;
  ag.mission.goal_dwell_s = r.number("goal_dwell", ag.mission.goal_dwell_s, 0.0, kInf);
  ag.mission.goal_margin_m = r.number("goal_margin", -1.0, 0.0, kInf);  // -1: the flight level's default (resolved later)
  if (!r.has("goal_margin")) ag.mission.goal_margin_m = -1.0;
  ag.shaping.altitude_band_m = r.number("altitude_band", -1.0, 0.0, kInf);  // -1: the level's default (resolved later)
  if (!r.has("altitude_band")) ag.shaping.altitude_band_m = -1.0;
  ag.shaping.min_altitude_m = r.number("min_altitude", kDefaultFloor_m, 0.0, kInf);
  sw.body_radius_m = r.number("body_radius", sw.body_radius_m, 0.0, kInf, kExclusive);
  bool printed = false;
  ag.model = read_model(r.map("model"), 1.0 / s.dt_s, printed);
  // The printed model sees obstacles as they are; the tuned one keeps a margin.
  ag.obstacles.margin_m = r.number("obstacle_margin", printed ? 0.0 : kDefaultObstacleMargin_m, 0.0, kInf);
  if (auto t = r.map("tracker")) {
    agent::TrackerParams& tr = ag.neighbors.tracker;
    tr.alpha = t->number("alpha", tr.alpha, 0.0, 1.0, kExclusive);
    tr.beta = t->number("beta", tr.beta, 0.0, 2.0, kExclusive);
    tr.timeout_s = t->number("timeout", tr.timeout_s, 0.0, kInf, kExclusive);
    t->finish();
  }
  r.finish();
}

// With UVDAR neighbors the swarm keeps within this of its goal's altitude unless swarm.altitude_band
// says otherwise: two UAVs at its two edges 1 m apart are 5.7 deg apart in elevation, inside the 8 deg
// above the horizon that the cameras see past the own propellers from every direction (docs/flight.md).
constexpr double kUvdarAltitudeBand_m = 0.05;
// The std of a flying UAV's roll and pitch, each axis, that a neighbor's ranging allows for: the tilt
// its accelerations and hover jitter give it at full flight (measured: docs/uvdar.md, "A tilted target"), rad.
constexpr double kFlightTiltSigma_rad = 0.1;

void read_uvdar(MapReader& u, Scenario& s) {
  UvdarSettings& c = s.neighbors.uvdar;
  c.layout = u.text("layout", c.layout);
  try {
    c.led_layout = uvdar::led_layout_by_name(c.layout);
  } catch (const world::InputError& e) {
    u.fail("layout", std::string("cannot use this LED layout: ") + e.what());
  }
  c.cameras = u.choice("cameras", c.cameras, {"three", "paper"});
  const std::string blink = u.choice("blink", "binary", {"binary", "frequency"});
  c.blink = blink == "binary" ? uvdar::BlinkMode::kBinary : uvdar::BlinkMode::kFrequency;
  c.fps = u.number("fps", c.fps, 0.0, 1.0 / s.dt_s, kExclusive);
  c.exposure_s = u.number("exposure", c.exposure_s, 0.0, 1.0 / c.fps, kExclusive);
  c.pixel_sigma_px = u.number("pixel_sigma", c.pixel_sigma_px, 0.0, 50.0);
  c.frame_drop = u.number("frame_drop", c.frame_drop, 0.0, 1.0);
  if (c.frame_drop >= 1.0) u.fail("frame_drop", "frame_drop must be < 1 (every frame lost)");
  c.max_range_m = u.number("max_range", c.max_range_m, 0.0, kInf, kExclusive);
  if (u.has("sun_azimuth") || u.has("sun_elevation")) c.sun = true;
  c.sun_azimuth_rad = u.number("sun_azimuth", c.sun_azimuth_rad, -2 * M_PI, 2 * M_PI);
  c.sun_elevation_rad = u.number("sun_elevation", c.sun_elevation_rad, -M_PI_2, M_PI_2);
  c.sun_radius_px = u.number("sun_radius", c.sun_radius_px, 0.0, 200.0, kExclusive);
  c.reflections = u.integer("reflections", c.reflections, 0, 50);
  c.body_fixed = u.boolean("body_fixed", c.body_fixed);
  uvdar::RangingParams& rg = c.ranging;
  rg.yaw_hypotheses = u.integer("yaw_grid", rg.yaw_hypotheses, 1, 360);
  rg.border_margin_px = u.number("border_margin", rg.border_margin_px, 0.0, 100.0);
  rg.outlier_px = u.number("outlier", rg.outlier_px, 0.0, 100.0);
  rg.unexplained_missing_weight = u.number("unexplained_missing", rg.unexplained_missing_weight, 0.0, 1.0);
  rg.misfit_to_bearing = u.boolean("misfit_to_bearing", rg.misfit_to_bearing);
  rg.refine_yaw = u.boolean("refine_yaw", rg.refine_yaw);
  if (u.has("target_tilt_sigma")) c.target_tilt_sigma_rad = u.number("target_tilt_sigma", 0.0, 0.0, 0.5);
  c.decisive_reset = u.boolean("decisive_reset", c.decisive_reset);
  u.finish();
}

// perception.obstacles.lidar: the laser (sim) and the onboard extraction's main parameters.
void read_lidar(MapReader& l, Scenario& s) {
  LidarSettings& c = s.obstacles.lidar;
  c.scanner.beams = l.integer("beams", c.scanner.beams, 8, 100000);
  c.scanner.range_min_m = l.number("min_range", c.scanner.range_min_m, 0.0, kInf);
  c.scanner.sigma_m = l.number("sigma", c.scanner.sigma_m, 0.0, 1.0);
  c.scanner.dropout = l.number("dropout", c.scanner.dropout, 0.0, 1.0);
  c.body_radius_m = l.number("body_radius", c.body_radius_m, 0.0, 10.0, kExclusive);
  c.body_height_m = l.number("body_height", c.body_height_m, 0.0, 10.0, kExclusive);
  c.garbage = l.number("garbage", c.garbage, 0.0, 1.0);
  c.body_fixed = l.boolean("body_fixed", c.body_fixed);
  lidar::ExtractorParams& e = c.extraction;
  e.circle_max_radius_m = l.number("circle_max_radius", e.circle_max_radius_m, 0.0, 10.0, kExclusive);
  const std::string method = l.choice("circle_method", "fit", {"fit", "chord"});
  e.circle_method = method == "fit" ? lidar::CircleMethod::kFit : lidar::CircleMethod::kChord;
  e.neighbor_gate_m = l.number("neighbor_gate", e.neighbor_gate_m, 0.0, 10.0);
  e.ground_clearance_m = l.number("ground_clearance", e.ground_clearance_m, 0.0, 10.0);
  e.reserve_beams = c.scanner.beams;
  l.finish();
}

void read_perception(std::optional<MapReader> r, Scenario& s) {
  NeighborPerception& n = s.neighbors;
  n.rate_hz = s.swarm.agent.model.rate_hz;
  if (!r) return;
  if (auto nb = r->map("neighbors")) {
    const std::string m = nb->choice("model", "ideal", {"ideal", "noisy", "uvdar-points", "uvdar"});
    n.model = m == "ideal" ? NeighborModel::kIdeal : m == "noisy" ? NeighborModel::kNoisy
              : m == "uvdar-points" ? NeighborModel::kUvdarPoints : NeighborModel::kUvdar;
    n.rate_hz = nb->number("rate", n.rate_hz, 0.0, 1.0 / s.dt_s, kExclusive);
    n.range_m = nb->number("range", n.range_m, 0.0, kInf, kExclusive);
    n.fov_azimuth_rad = nb->number("fov_azimuth", n.fov_azimuth_rad, 0.0, 2 * M_PI, kExclusive);
    n.fov_elevation_rad = nb->number("fov_elevation", n.fov_elevation_rad, 0.0, M_PI, kExclusive);
    n.sigma_r_m = nb->number("sigma_r", n.sigma_r_m, 0.0, kInf);
    n.sigma_azimuth_rad = nb->number("sigma_azimuth", n.sigma_azimuth_rad, 0.0, kInf);
    n.sigma_elevation_rad = nb->number("sigma_elevation", n.sigma_elevation_rad, 0.0, kInf);
    n.dropout = nb->number("dropout", n.dropout, 0.0, 1.0);
    n.latency_s = nb->number("latency", n.latency_s, 0.0, 1.0);
    if (auto u = nb->map("uvdar")) read_uvdar(*u, s);
    // A noise parameter set on the command line acts only on the noisy model (UVDAR's errors come from
    // its images): say so rather than stay silent (the file's own values, for when it is switched to
    // noisy, are not mentioned).
    if (n.model != NeighborModel::kNoisy) {
      const std::pair<const char*, double> noise[] = {{"sigma_r", n.sigma_r_m}, {"sigma_azimuth", n.sigma_azimuth_rad},
                                                      {"sigma_elevation", n.sigma_elevation_rad}, {"dropout", n.dropout},
                                                      {"latency", n.latency_s}};
      for (const auto& [key, value] : noise)
        if (value > 0.0 && nb->overridden(key))
          s.warnings.push_back("'perception.neighbors." + std::string(key) +
                               "' has no effect with model '" + m + "' (set perception.neighbors.model=noisy to use it)");
    }
    nb->finish();
  }
  if (auto ob = r->map("obstacles")) {
    const std::string m = ob->choice("model", "known", {"known", "lidar"});
    s.obstacles.model = m == "lidar" ? ObstacleModel::kLidar : ObstacleModel::kKnown;
    s.obstacles.rate_hz = ob->number("rate", s.obstacles.rate_hz, 0.0, 1.0 / s.dt_s, kExclusive);
    s.obstacles.range_m = ob->number("range", s.obstacles.range_m, 0.0, kInf, kExclusive);
    if (auto l = ob->map("lidar")) read_lidar(*l, s);
    if (s.obstacles.range_m <= s.obstacles.lidar.scanner.range_min_m)
      ob->fail("range", "perception.obstacles.range must exceed perception.obstacles.lidar.min_range (" +
                            std::to_string(s.obstacles.lidar.scanner.range_min_m) + " m)");
    ob->finish();
  }
  r->finish();
}

void read_flight(std::optional<MapReader> r, Scenario& s) {
  if (!r) return;
  const std::string m = r->choice("model", "kinematic", {"kinematic", "full"});
  s.flight.model = m == "full" ? FlightModel::kFull : FlightModel::kKinematic;
  if (s.flight.model == FlightModel::kFull && std::abs(s.dt_s - 0.01) > 1e-12)
    r->fail("model", "flight.model 'full' runs at 100 Hz: it needs dt = 0.01 (got " + std::to_string(s.dt_s) + ")");
  s.flight.airframe_name = r->text("airframe", s.flight.airframe_name);
  s.flight.constraints = r->choice("constraints", s.flight.constraints, {"slow", "medium", "fast"});
  s.flight.max_horizontal_accel_mps2 = r->number("max_horizontal_accel", s.flight.max_horizontal_accel_mps2, 0.0, 100.0);
  s.flight.range_finder = r->boolean("range_finder", s.flight.range_finder);
  s.flight.land = r->boolean("land", s.flight.land);
  s.flight.landing_pad_spacing_m = r->number("landing_pad_spacing", s.flight.landing_pad_spacing_m, 0.0, 100.0);
  s.flight.trajectory_lead_s = r->number("trajectory_lead", s.flight.trajectory_lead_s, 0.0, 10.0, kExclusive);
  s.flight.braking_margin = r->number("braking_margin", s.flight.braking_margin, 0.0, 10.0);
  s.flight.approach_decel = r->number("approach_decel", s.flight.approach_decel, 0.0, 1.0);
  s.flight.collision_avoidance = r->boolean("collision_avoidance", s.flight.collision_avoidance);
  if (s.flight.collision_avoidance && s.flight.model != FlightModel::kFull)
    r->fail("collision_avoidance", "flight.collision_avoidance needs flight.model 'full' (it shares the MPC's predicted positions)");
  if (s.flight.model == FlightModel::kFull) {
    try {
      s.flight.airframe = flight::airframe_by_name(s.flight.airframe_name);
    } catch (const world::InputError& e) {
      r->fail("airframe", e.what());
    }
  }
  s.flight.max_speed_mps = r->number("max_speed", s.flight.max_speed_mps, 0.0, kInf, kExclusive);
  s.flight.max_accel_mps2 = r->number("max_accel", s.flight.max_accel_mps2, 0.0, kInf, kExclusive);
  s.flight.time_constant_s = r->number("time_constant", s.flight.time_constant_s, 0.0, kInf, kExclusive);
  r->finish();
}

void read_output(std::optional<MapReader> r, Scenario& s) {
  if (!r) return;
  s.output.metrics_rate_hz = r->number("metrics_rate", s.output.metrics_rate_hz, 0.0, 1000.0, kExclusive);
  s.output.connectivity_rate_hz = r->number("connectivity_rate", s.output.connectivity_rate_hz, 0.0, 1000.0, kExclusive);
  s.output.trajectory_rate_hz = r->number("trajectory_rate", s.output.trajectory_rate_hz, 0.0, 1000.0, kExclusive);
  s.output.camera_rate_hz = r->number("camera_rate", s.output.camera_rate_hz, 0.0, 1000.0);
  s.output.lattice_spacing_m = r->number("lattice_spacing", 0.0, 0.0, kInf);
  r->finish();
}

// faults.<name>.{start, duration}: a window of simulated time.
FaultWindow read_window(MapReader& f) {
  FaultWindow w;
  w.start_s = f.number("start", w.start_s, 0.0, kInf);
  w.duration_s = f.number("duration", w.duration_s, 0.0, kInf);
  return w;
}

// faults: read after the levels and the swarm, which each fault is checked against. A fault on a
// sensor the scenario does not simulate would inject nothing: an error, not a silent no-op.
void read_faults(MapReader& r, Scenario& s) {
  FaultSpec& fs = s.faults;
  const bool full = s.flight.model == FlightModel::kFull;
  const bool uvdar_level = s.neighbors.model == NeighborModel::kUvdar || s.neighbors.model == NeighborModel::kUvdarPoints;
  const bool lidar_level = s.obstacles.model == ObstacleModel::kLidar;
  const auto need = [&](const std::string& key, bool ok, const std::string& level) {
    if (!ok) r.fail(key, "'faults." + key + "' needs " + level + " (it is injected there)");
  };
  const std::string full_level = "flight.model 'full'";
  const std::string uvdar_level_name = "perception.neighbors.model 'uvdar' or 'uvdar-points'";
  // After finish(): a misspelt key is reported as unknown, not as the one it was meant to be.
  const auto required = [](const MapReader& f, const std::string& key) {
    if (!f.has(key)) f.fail("", "'" + f.path() + "' needs '" + key + "'");
  };
  if (auto f = r.map("gnss_outage")) {
    need("gnss_outage", full, full_level);
    fs.gnss_outage = GnssOutageFault{read_window(*f)};
    f->finish();
  }
  if (auto f = r.map("gnss_jump")) {
    need("gnss_jump", full, full_level);
    GnssJumpFault g;
    g.t_s = f->number("t", g.t_s, 0.0, kInf);
    // A number: a horizontal jump along x of W; a list: the whole offset in W.
    if (f->is_list("metres")) g.offset_W = f->vec3("metres", g.offset_W);
    else g.offset_W.x() = f->number("metres", 0.0);
    f->finish();
    required(*f, "metres");
    fs.gnss_jump = g;
  }
  if (auto f = r.map("imu_bias")) {
    need("imu_bias", full, full_level);
    ImuBiasFault b;
    b.t_s = f->number("t", b.t_s, 0.0, kInf);
    b.accel_mps2 = f->number("accel", b.accel_mps2);
    b.gyro_radps = f->number("gyro", b.gyro_radps);
    fs.imu_bias = b;
    f->finish();
  }
  if (auto f = r.map("camera_dark")) {
    need("camera_dark", uvdar_level, uvdar_level_name);
    CameraDarkFault c;
    c.camera = f->text("camera", c.camera);
    const std::string& rig = s.neighbors.uvdar.cameras;
    std::string names = "all";
    const std::vector<uvdar::CameraMount> mounts = uvdar::camera_rig(rig);
    for (std::size_t k = 0; k < mounts.size(); ++k) {
      names += ", " + mounts[k].name;
      if (mounts[k].name == c.camera) c.camera_index = static_cast<int>(k);
    }
    if (c.camera != "all" && c.camera_index < 0)
      f->fail("camera", "'faults.camera_dark.camera' must be one of " + names + " (the '" + rig + "' rig), got '" +
                            c.camera + "'");
    c.window = read_window(*f);
    fs.camera_dark = c;
    f->finish();
  }
  if (auto f = r.map("laser")) {
    need("laser", lidar_level, "perception.obstacles.model 'lidar'");
    LaserFault l;
    l.mode = f->choice("mode", "none", {"none", "garbage"}) == "none" ? LaserFaultMode::kNone : LaserFaultMode::kGarbage;
    l.window = read_window(*f);
    fs.laser = l;
    f->finish();
  }
  if (auto f = r.map("uvdar_latency")) {
    need("uvdar_latency", uvdar_level, uvdar_level_name);
    UvdarLatencyFault u;
    u.delay_s = f->number("seconds", 0.0, 0.0, 10.0, kExclusive);
    u.window = read_window(*f);
    f->finish();
    required(*f, "seconds");
    fs.uvdar_latency = u;
  }
  if (auto f = r.map("motor")) {
    need("motor", full, full_level);
    MotorFault m;
    m.agent = f->integer("agent", m.agent, 0, s.swarm.count - 1);
    m.t_s = f->number("t", m.t_s, 0.0, kInf);
    m.thrust_fraction = f->number("thrust_fraction", m.thrust_fraction, 0.0, 1.0);
    f->finish();
    required(*f, "thrust_fraction");
    fs.motor = m;
  }
  r.finish();
}

// Dart throwing in the start ellipsoid; deterministic from the seed. `horizontal`: the spacing is
// measured in the ground plane (the full flight level takes off from the spots below the start
// positions, so two positions stacked in 3D would share the ground).
// A dart is checked only against the UAVs in the cells (of the spacing's size, around the region's
// centre) next to its own: O(1) per dart, so that a region too small for the swarm fails after its
// 2000 darts per UAV in a moment, not in minutes (O(count) per dart before). Same darts, same
// positions as a check against every UAV.
std::vector<Vec3> place_start(const StartSpec& st, int count, std::uint64_t seed, MapReader& swarm_reader,
                              bool horizontal) {
  const double d = st.min_spacing_m;
  // Balls of diameter d around the positions are disjoint and inside the region grown by d/2: more
  // UAVs than the volume (horizontally: the area) holds cannot be placed, whatever the darts.
  const Vec3 grown = st.region_radii_m.array() + d / 2;
  const double fit = horizontal ? grown.x() * grown.y() / (d * d / 4)
                                : grown.x() * grown.y() * grown.z() / (d * d * d / 8);
  if (count > fit) {
    try {
      swarm_reader.fail("start", "the start region holds at most " + std::to_string(static_cast<long>(fit)) + " of " +
                                     std::to_string(count) + " UAVs at min_spacing " + std::to_string(d) + " m" +
                                     (horizontal ? " (horizontally: flight 'full' takes off from the ground)" : "") +
                                     ": enlarge 'swarm.start.radii'");
    } catch (const world::InputError& e) {
      throw PlacementError(e.what());
    }
  }
  world::Rng rng(seed, 0, world::kStreamStart);
  std::vector<Vec3> out;
  const double spacing2 = d * d;
  // Darts are checked against the UAVs in the cells next to their own (world/dart_grid.hpp); all in
  // one layer when the spacing is horizontal.
  world::DartGrid<3> grid(d);
  const long attempts = 2000L * count + 10000;
  for (long a = 0; a < attempts && static_cast<int>(out.size()) < count; ++a) {
    Vec3 u;
    do u = {2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1};
    while (u.squaredNorm() > 1.0);
    const Vec3 q = u.cwiseProduct(st.region_radii_m);
    const Vec3 p = st.region_center_W + q;
    const auto near = [&](int n) {
      const Vec3& o = out[static_cast<std::size_t>(n)];
      return (horizontal ? (p - o).head<2>().squaredNorm() : (p - o).squaredNorm()) < spacing2;
    };
    const auto cell = grid.cell(Vec3(q.x(), q.y(), horizontal ? 0.0 : q.z()));
    if (grid.any_near(cell, near)) continue;
    grid.insert(cell, static_cast<int>(out.size()));
    out.push_back(p);
  }
  if (static_cast<int>(out.size()) < count) {
    // A PlacementError: it depends on the drawn region, so a campaign draws again.
    try {
      swarm_reader.fail("start", "the start region holds only " + std::to_string(out.size()) + " of " +
                                     std::to_string(count) + " UAVs at min_spacing " +
                                     std::to_string(st.min_spacing_m) + " m" +
                                     (horizontal ? " (horizontally: flight 'full' takes off from the ground)" : "") +
                                     ": enlarge 'swarm.start.radii'");
    } catch (const world::InputError& e) {
      throw PlacementError(e.what());
    }
  }
  return out;
}

// The onboard software's configuration, stage by stage, from the rest of the scenario (read_swarm reads
// the swarm section's own keys into it; the simulator sets each UAV's take-off altitude and radio id).
void resolve_agent_config(Scenario& s, MapReader& r) {
  agent::AgentConfig& ag = s.swarm.agent;
  const bool uvdar_level = s.neighbors.model == NeighborModel::kUvdar || s.neighbors.model == NeighborModel::kUvdarPoints;
  std::shared_ptr<agent::FlightStackConfig> fc;
  if (s.flight.model == FlightModel::kFull) {
    fc = std::make_shared<agent::FlightStackConfig>();
    fc->airframe = s.flight.airframe;
    fc->constraints = s.flight.constraints == "slow"   ? flight::ConstraintSet::slow()
                      : s.flight.constraints == "fast" ? flight::ConstraintSet::fast()
                                                       : flight::ConstraintSet::medium();
    if (s.flight.max_horizontal_accel_mps2 > 0.0)
      fc->constraints.horizontal.a_max = std::min(fc->constraints.horizontal.a_max, s.flight.max_horizontal_accel_mps2);
    fc->estimator.altitude_from_range = s.flight.range_finder;
    fc->dt_s = s.dt_s;
    fc->model_period_s = 1.0 / ag.model.rate_hz;
    fc->land = s.flight.land;
    fc->trajectory_lead_s = s.flight.trajectory_lead_s;
  }

  // 1. Own state: one per tick, kept for the longest delay of a detection (UVDAR's: at least 1 s).
  ag.own_state.base_rate_hz = 1.0 / s.dt_s;
  ag.own_state.history_s = s.neighbors.latency_s + 0.5;
  if (uvdar_level) ag.own_state.history_s = std::max(ag.own_state.history_s, 1.0);

  // 2. Neighbor perception. Both halves of a sensor know its mount: the synthesis (sim) and the onboard software.
  ag.neighbors.uvdar_body_fixed = s.neighbors.uvdar.body_fixed;
  if (uvdar_level) {
    const UvdarSettings& u = s.neighbors.uvdar;
    uvdar::PipelineConfig pc;
    pc.codebook = u.blink == uvdar::BlinkMode::kBinary ? uvdar::binary_codebook(u.fps) : uvdar::frequency_codebook(u.fps);
    pc.layout = u.led_layout;
    pc.mounts = uvdar::camera_rig(u.cameras);
    pc.ranging = u.ranging;
    pc.ranging.target_tilt_sigma_rad = u.target_tilt_sigma_rad.value_or(u.body_fixed && fc ? kFlightTiltSigma_rad : 0.0);
    ag.neighbors.uvdar_filter.decisive_reset = u.decisive_reset;
    if (s.neighbors.model == NeighborModel::kUvdarPoints && u.pixel_sigma_px > 0.0) pc.ranging.pixel_sigma_px = u.pixel_sigma_px;
    if (s.swarm.count > pc.codebook.size())
      r.fail("swarm", "swarm.count " + std::to_string(s.swarm.count) + " needs that many blink IDs; perception.neighbors.uvdar.blink '" +
                          uvdar::to_string(u.blink) + "' has " + std::to_string(pc.codebook.size()));
    ag.neighbors.uvdar = std::make_shared<const uvdar::PipelineConfig>(std::move(pc));
    ag.neighbors.uvdar_rate_hz = s.neighbors.rate_hz;
  }

  // 3. Obstacle perception (the margin: read_swarm); full flight: the braking margin at the MPC's a_max.
  ag.obstacles.lidar_body_fixed = s.obstacles.lidar.body_fixed;
  if (s.obstacles.model == ObstacleModel::kLidar)
    ag.obstacles.lidar = std::make_shared<const lidar::ExtractorParams>(s.obstacles.lidar.extraction);
  if (fc) {
    ag.obstacles.braking_margin_factor = s.flight.braking_margin;
    ag.obstacles.braking_decel_mps2 = fc->constraints.horizontal.a_max;
  }

  // 4. Mission (the dwell: read_swarm). With GNSS (full flight) the own estimate is metres off: aim
  // at the packing disc itself.
  ag.mission.goals_W = s.swarm.goals_W;
  ag.mission.goal_radius_m = s.swarm.goal_radius_m;
  if (ag.mission.goal_margin_m < 0.0) ag.mission.goal_margin_m = fc ? kFullFlightGoalMargin_m : 0.0;
  // The self-check (acts at full flight): a position is lost beyond the navigation error the mission
  // allows for (a zero margin: the full flight level's).
  ag.health.max_speed_mps = ag.model.max_speed_mps;
  ag.health.position_lost_m = ag.mission.goal_margin_m > 0.0 ? ag.mission.goal_margin_m : kFullFlightGoalMargin_m;
  if (ag.obstacles.lidar) ag.health.wall_min_extent_m = ag.obstacles.lidar->neighbor_max_extent_m;

  // 6. Command shaping (the floor: read_swarm). The altitude band by default only with UVDAR; full
  // flight: the approach cap, braking at flight.approach_decel times the MPC's a_max.
  if (ag.shaping.altitude_band_m < 0.0) ag.shaping.altitude_band_m = uvdar_level ? kUvdarAltitudeBand_m : 0.0;
  if (fc) ag.shaping.approach_decel_mps2 = s.flight.approach_decel * fc->constraints.horizontal.a_max;

  // 7. Flight stack, and the opt-in supervisor.
  if (fc) {
    ag.flight = std::move(fc);
    if (s.flight.collision_avoidance) ag.supervisor = agent::SupervisorParams{};
  }
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides,
                       std::optional<std::uint64_t> seed) {
  YAML::Node root = world::load_yaml_file(path);
  auto source = std::make_shared<world::YamlSource>();
  source->file = path;
  for (const std::string& o : overrides) world::apply_override(root, o, *source);
  return load_scenario(root, source, seed);
}

Scenario load_scenario(const YAML::Node& root, std::shared_ptr<const world::YamlSource> source,
                       std::optional<std::uint64_t> seed) {
  MapReader r(root, "", source);
  Scenario s;
  s.file = source->file;
  s.name = r.text("name", "");
  if (s.name.empty()) r.fail("", "the scenario needs a 'name'");
  s.duration_s = r.number("duration", s.duration_s, 0.0, 1e7, kExclusive);
  s.dt_s = r.number("dt", s.dt_s, 0.0, 0.1, kExclusive);
  const double seed_value = r.number("seed", 1.0, 0.0, 9.0e15);
  if (seed_value != std::floor(seed_value)) r.fail("seed", "'seed' must be a whole number");
  s.seed = static_cast<std::uint64_t>(seed_value);
  if (seed) s.seed = *seed;

  std::optional<world::ForestSpec> forest;
  std::optional<std::uint64_t> forest_seed;
  double keep_out_margin = 2.0;
  bool clear_goals = false;
  if (auto w = r.map("world")) read_world(*w, s, forest, forest_seed, keep_out_margin, clear_goals);
  auto sw = r.map("swarm");
  if (!sw) r.fail("", "the scenario needs a 'swarm' section");
  read_swarm(*sw, s);
  read_perception(r.map("perception"), s);
  read_flight(r.map("flight"), s);
  read_output(r.map("output"), s);
  if (auto f = r.map("faults")) read_faults(*f, s);
  r.finish();

  // Start positions, then the forest around them.
  StartSpec& st = s.swarm.start;
  const bool uvdar_level = s.neighbors.model == NeighborModel::kUvdar || s.neighbors.model == NeighborModel::kUvdarPoints;
  // UVDAR cannot see a neighbor straight above or below, and the altitude band then brings such a
  // pair together: with UVDAR the start region is flattened to the band (the UAVs take off side by side).
  if (uvdar_level && st.positions_W.empty()) {
    const double band = s.swarm.agent.shaping.altitude_band_m >= 0.0 ? s.swarm.agent.shaping.altitude_band_m : kUvdarAltitudeBand_m;
    if (band > 0.0) st.region_radii_m.z() = std::min(st.region_radii_m.z(), band);
  }
  if (st.positions_W.empty())
    st.positions_W = place_start(st, s.swarm.count, s.seed, *sw, s.flight.model == FlightModel::kFull);
  if (s.swarm.goal_radius_m <= 0.0) {
    // A compact swarm cannot put every member on one point: the disc that holds `count` UAVs at
    // the model's spacing (hexagonal packing), plus one metre.
    const double d = swarm::pair_equilibrium_spacing_m(s.swarm.agent.model);
    s.swarm.goal_radius_m = 0.525 * d * std::sqrt(static_cast<double>(s.swarm.count)) + 1.0;
  }
  resolve_agent_config(s, r);

  if (forest) {
    const double start_r = std::max(st.region_radii_m.x(), st.region_radii_m.y());
    forest->keep_out.push_back({st.region_center_W.head<2>(), start_r + keep_out_margin});
    for (const Vec3& p : st.positions_W) forest->keep_out.push_back({p.head<2>(), keep_out_margin});
    // clear_goals: the goal's disc is sized to hold the swarm at its spacing; trunks would take that room.
    const double goal_keep_out = clear_goals ? std::max(keep_out_margin, s.swarm.goal_radius_m) : keep_out_margin;
    std::vector<Vec3> kept;  // once per place: the laps of a loop repeat their goals
    for (const Vec3& g : s.swarm.goals_W) {
      if (std::find(kept.begin(), kept.end(), g) != kept.end()) continue;
      kept.push_back(g);
      forest->keep_out.push_back({g.head<2>(), goal_keep_out});
    }
    const world::Forest f = world::generate_forest(*forest, forest_seed.value_or(s.seed));
    s.forest_requested = f.requested;
    s.world.cylinders.insert(s.world.cylinders.end(), f.trunks.begin(), f.trunks.end());
  }
  return s;
}

}  // namespace uvswarm::sim
