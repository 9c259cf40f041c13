#include "uvswarm/sim/family.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "uvswarm/geometry/shapes.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::sim {

namespace {

using world::InputError;
using world::MapReader;
using Range = MapReader::Range;

constexpr double kPi = std::numbers::pi;

// A parameter of the schema: key, default, valid interval, integer.
struct ParamSpec {
  const char* key;
  Range fallback;
  double min, max;
  bool min_exclusive;
  bool integer;
};

// The start region's vertical semi-axis (the loader flattens it to the altitude band with UVDAR).
constexpr double kStartHeight_m = 0.25;
// The obstacles' height: well above every drawn altitude.
constexpr double kObstacleHeight_m = 20.0;
// Free room between the start region and the nearest obstacle surface, m: the take-off and the
// first seconds of swarming happen clear of it.
constexpr double kStartClearance_m = 2.0;

// The first kCommonParams of every schema are the same for every kind.
constexpr std::size_t kCommonParams = 10;

std::vector<ParamSpec> schema(FamilyKind kind) {
  const bool open = kind == FamilyKind::kOpen;
  std::vector<ParamSpec> p = {
      {"count", {4, 14}, 1, 100000, false, true},
      {"heading", {-kPi, kPi}, -2 * kPi, 2 * kPi, false, false},
      {"start_radius", {4, 8}, 0, 1000, true, false},
      {"start_spacing", {3, 3}, 0, 100, true, false},
      {"altitude", {4, 6}, 0.5, 100, false, false},
      {"goals", open ? Range{2, 5} : Range{1, 1}, 1, 50, false, true},
      {"goal_distance", open ? Range{20, 50} : Range{30, 45}, 0, 10000, true, false},
      {"turn", {-2.5, 2.5}, -kPi, kPi, false, false},
      {"duration_base", {100, 100}, 0, 1e6, true, false},
      {"duration_per_m", {4, 4}, 0, 1000, false, false},
  };
  const auto add = [&](std::initializer_list<ParamSpec> more) { p.insert(p.end(), more); };
  switch (kind) {
    case FamilyKind::kForest:
      add({{"density", {0.02, 0.08}, 0, 10, true, false},
           {"trunk_radius", {0.1, 0.45}, 0, 10, true, false},
           {"trunk_spacing", {3, 3}, 0, 100, true, false},
           {"width", {30, 30}, 0, 1000, true, false},
           {"clearing", {4, 4}, 0, 100, false, false}});
      break;
    case FamilyKind::kGap:
      add({{"gap_width", {3, 6}, 0, 100, true, false},
           {"wall_length", {10, 10}, 0, 1000, true, false},
           {"wall_thickness", {0.5, 0.5}, 0, 10, true, false},
           {"wall_angle", {0, 0}, -1.5, 1.5, false, false},
           {"gap_offset", {-2, 2}, -100, 100, false, false},
           {"obstacle_at", {0.4, 0.6}, 0, 1, true, false}});
      break;
    case FamilyKind::kWall:
      add({{"wall_length", {6, 20}, 0, 1000, true, false},
           {"wall_thickness", {0.5, 0.5}, 0, 10, true, false},
           {"wall_angle", {-kPi / 3, kPi / 3}, -1.5, 1.5, false, false},
           {"wall_offset", {-3, 3}, -100, 100, false, false},
           {"obstacle_at", {0.4, 0.6}, 0, 1, true, false}});
      break;
    case FamilyKind::kPillars:
      add({{"pillars", {3, 8}, 1, 1000, false, true},
           {"pillar_radius", {0.3, 0.8}, 0, 10, true, false},
           {"pillar_gap", {3, 3}, 0, 100, true, false},
           {"band_length", {14, 14}, 0, 1000, true, false},
           {"band_width", {16, 16}, 0, 1000, true, false},
           {"obstacle_at", {0.4, 0.6}, 0, 1, true, false}});
      break;
    case FamilyKind::kOpen:
      break;
  }
  return p;
}

const char* kind_name(FamilyKind k) {
  switch (k) {
    case FamilyKind::kForest: return "forest";
    case FamilyKind::kGap: return "gap";
    case FamilyKind::kWall: return "wall";
    case FamilyKind::kPillars: return "pillars";
    case FamilyKind::kOpen: return "open";
  }
  return "open";
}

// Keys of a scenario that the family draws: the `scenario:` part may not set them.
constexpr const char* kDrawnTopKeys[] = {"name", "seed", "duration", "world"};
constexpr const char* kDrawnSwarmKeys[] = {"count", "start", "goal", "goals"};

// A drawn value, rounded so that the file, the CSV and the run agree digit for digit.
double rounded(double v) { return std::round(v * 1e4) / 1e4; }
geometry::Vec2 rounded(const geometry::Vec2& p) { return {rounded(p.x()), rounded(p.y())}; }

std::string fmt(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  std::string s = buf;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

YAML::Node flow(std::initializer_list<double> xs) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : xs) n.push_back(fmt(x));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node flow_map() {
  YAML::Node n(YAML::NodeType::Map);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

class Drawer {
 public:
  Drawer(const Family& f, world::Rng& rng) : f_(f), rng_(rng) {}

  // A value of `key`'s range: uniform, or uniform over the whole numbers for an integer.
  double draw(const std::string& key) {
    const FamilyParam& p = f_.param(key);
    const double lo = p.range.lo, hi = p.range.hi;
    const double u = rng_.uniform();
    if (p.integer) return std::min(hi, lo + std::floor(u * (hi - lo + 1.0)));
    return rounded(lo + u * (hi - lo));
  }

 private:
  const Family& f_;
  world::Rng& rng_;
};

}  // namespace

std::string format_drawn(double v) { return fmt(v); }

const FamilyParam& Family::param(const std::string& key) const {
  for (const FamilyParam& p : params)
    if (p.key == key) return p;
  throw std::logic_error("family parameter '" + key + "' is not in the schema of " + kind_name(kind));
}

Family load_family(const std::string& path) {
  Family f;
  f.file = path;
  f.root = world::load_yaml_file(path);
  f.source = std::make_shared<world::YamlSource>();
  f.source->file = path;
  MapReader r(f.root, "", f.source);
  if (!r.has("family")) r.fail("", "the family file needs 'family' (forest, gap, wall, pillars or open)");
  const std::string kind = r.choice("family", "", {"forest", "gap", "wall", "pillars", "open"});
  f.kind = kind == "forest" ? FamilyKind::kForest
           : kind == "gap"  ? FamilyKind::kGap
           : kind == "wall" ? FamilyKind::kWall
           : kind == "pillars" ? FamilyKind::kPillars
                               : FamilyKind::kOpen;
  f.name = r.text("name", kind);
  if (auto sc = r.map("scenario")) {
    for (const char* k : kDrawnTopKeys)
      if (sc->has(k)) sc->fail(k, "'scenario." + std::string(k) + "' is drawn by the family: give its range under 'draw'");
    if (auto sw = sc->map("swarm"))
      for (const char* k : kDrawnSwarmKeys)
        if (sw->has(k))
          sw->fail(k, "'scenario.swarm." + std::string(k) + "' is drawn by the family: give its range under 'draw'");
  }
  std::optional<MapReader> d = r.map("draw");
  for (const ParamSpec& s : schema(f.kind)) {
    const Range v = d ? d->range(s.key, s.fallback, s.min, s.max, s.min_exclusive, s.integer) : s.fallback;
    f.params.push_back({s.key, v, s.integer});
  }
  if (d) {
    // What a scenario would reject later, said here at the family's own key.
    if (f.kind == FamilyKind::kForest && f.param("trunk_spacing").range.lo <= 2.0 * f.param("trunk_radius").range.hi)
      d->fail(d->has("trunk_spacing") ? "trunk_spacing" : "trunk_radius", "'draw.trunk_spacing' must be more than twice the largest trunk_radius (" +
                                   fmt(2.0 * f.param("trunk_radius").range.hi) + " m)");
    d->finish();
  }
  r.finish();
  return f;
}

Draw draw_scenario(Family& family, std::uint64_t campaign_seed, int index, int attempt,
                   const std::vector<std::string>& overrides) {
  world::Rng rng(campaign_seed, static_cast<std::uint64_t>(index),
                 world::kStreamFamilyDraw + 0x100ULL * static_cast<std::uint64_t>(attempt));
  Drawer dr(family, rng);
  Draw out;
  const auto keep = [&](const char* key, double v) {
    out.values.emplace_back(key, v);
    return v;
  };
  // Every scalar parameter is drawn once, in schema order; then the per-leg and per-pillar values.
  const int count = static_cast<int>(keep("count", dr.draw("count")));
  const double heading = keep("heading", dr.draw("heading"));
  const double start_r = keep("start_radius", dr.draw("start_radius"));
  const double start_spacing = keep("start_spacing", dr.draw("start_spacing"));
  const double altitude = keep("altitude", dr.draw("altitude"));
  const int n_goals = static_cast<int>(keep("goals", dr.draw("goals")));
  const double duration_base = keep("duration_base", dr.draw("duration_base"));
  const double duration_per_m = keep("duration_per_m", dr.draw("duration_per_m"));
  std::vector<std::pair<std::string, double>> kind_values;
  for (std::size_t i = kCommonParams; i < family.params.size(); ++i) {
    const std::string& key = family.params[i].key;
    if (key != "pillar_radius") kind_values.emplace_back(key, dr.draw(key));  // Radii: per pillar, below.
  }
  const auto kv = [&](const char* key) {
    for (const auto& [k, v] : kind_values)
      if (k == key) return v;
    throw std::logic_error(std::string("no drawn value for ") + key);
  };
  const std::uint64_t run_seed = 1 + rng.next() % 1000000000ULL;

  // The route: the start's centre, then the goals, each leg turned from the one before.
  const geometry::Vec2 start{0.0, 0.0};
  std::vector<geometry::Vec2> waypoints{start};
  double dir = heading, leg_sum = 0.0, turn_sum = 0.0;
  for (int k = 0; k < n_goals; ++k) {
    if (k > 0) {
      const double t = dr.draw("turn");
      dir += t;
      turn_sum += std::abs(t);
    }
    const double d = dr.draw("goal_distance");
    leg_sum += d;
    waypoints.push_back(waypoints.back() + d * geometry::Vec2{std::cos(dir), std::sin(dir)});
  }
  keep("goal_distance", leg_sum / n_goals);
  keep("turn", n_goals > 1 ? turn_sum / (n_goals - 1) : 0.0);
  keep("route_length", rounded(leg_sum));
  const double duration = rounded(duration_base + duration_per_m * leg_sum);

  // Along the first leg: u forward, n to its left; `at` is where its obstacle stands.
  const geometry::Vec2 u{std::cos(heading), std::sin(heading)}, n{-u.y(), u.x()};
  const double first_leg = (waypoints[1] - waypoints[0]).norm();
  YAML::Node world(YAML::NodeType::Map);
  std::vector<geometry::Wall> walls;
  std::vector<geometry::Cylinder> pillars;
  switch (family.kind) {
    case FamilyKind::kForest: {
      geometry::Vec2 lo = start, hi = start;
      for (const auto& w : waypoints) lo = lo.cwiseMin(w), hi = hi.cwiseMax(w);
      const double half = kv("width") / 2.0;
      const double ra = kv("trunk_radius"), rb = dr.draw("trunk_radius");  // The two ends of the radii.
      YAML::Node forest = flow_map();
      forest["min"] = flow({lo.x() - half, lo.y() - half});
      forest["max"] = flow({hi.x() + half, hi.y() + half});
      forest["density"] = fmt(kv("density"));
      forest["min_spacing"] = fmt(kv("trunk_spacing"));
      forest["radius_min"] = fmt(std::min(ra, rb));
      forest["radius_max"] = fmt(std::max(ra, rb));
      forest["height"] = fmt(kObstacleHeight_m);
      forest["keep_out"] = fmt(kv("clearing"));
      forest["clear_goals"] = "true";  // Like the walls and pillars: nothing stands in a goal's radius.
      world["forest"] = forest;
      for (auto& [k, v] : kind_values)
        if (k == "trunk_radius") v = std::max(ra, rb);  // The column is the larger radius.
      kind_values.emplace_back("trunk_radius_min", std::min(ra, rb));
      break;
    }
    case FamilyKind::kGap:
    case FamilyKind::kWall: {
      const double t = kv("wall_thickness"), at = kv("obstacle_at") * first_leg;
      const double offset = family.kind == FamilyKind::kGap ? kv("gap_offset") : kv("wall_offset");
      const double angle = kv("wall_angle");
      const geometry::Vec2 c = start + at * u + offset * n;
      const geometry::Vec2 w = std::cos(angle) * n - std::sin(angle) * u;  // Along the wall.
      const double len = kv("wall_length");
      if (family.kind == FamilyKind::kGap) {
        const double inner = kv("gap_width") / 2.0 + t / 2.0;  // The round end's centre: the gap is between surfaces.
        walls.push_back({rounded(c + inner * w), rounded(c + (inner + len) * w), t, kObstacleHeight_m});
        walls.push_back({rounded(c - inner * w), rounded(c - (inner + len) * w), t, kObstacleHeight_m});
      } else {
        walls.push_back({rounded(c - len / 2.0 * w), rounded(c + len / 2.0 * w), t, kObstacleHeight_m});
      }
      break;
    }
    case FamilyKind::kPillars: {
      const int m = static_cast<int>(kv("pillars"));
      const double gap = kv("pillar_gap"), along = kv("band_length"), across = kv("band_width");
      const geometry::Vec2 c = start + kv("obstacle_at") * first_leg * u;
      double radius_sum = 0.0;
      for (int k = 0, tries = 0; k < m; ++tries) {
        if (tries > 200 * m) throw DrawFailure("the pillars do not fit in their band at pillar_gap " + fmt(gap) + " m");
        const double r = dr.draw("pillar_radius");
        const geometry::Vec2 p = c + (rng.uniform() - 0.5) * along * u + (rng.uniform() - 0.5) * across * n;
        const geometry::Vec2 q = rounded(p);
        const bool clear = std::all_of(pillars.begin(), pillars.end(), [&](const geometry::Cylinder& o) {
          return (o.center_W - q).norm() - o.radius_m - r >= gap;
        });
        if (!clear) continue;
        pillars.push_back({q, r, kObstacleHeight_m});
        radius_sum += r;
        ++k;
      }
      kind_values.emplace_back("pillar_radius", rounded(radius_sum / m));
      break;
    }
    case FamilyKind::kOpen:
      break;
  }
  if (!walls.empty()) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& w : walls) {
      YAML::Node item = flow_map();
      item["from"] = flow({w.a_W.x(), w.a_W.y()});
      item["to"] = flow({w.b_W.x(), w.b_W.y()});
      item["thickness"] = fmt(w.thickness_m);
      item["height"] = fmt(w.height_m);
      list.push_back(item);
    }
    world["walls"] = list;
  }
  if (!pillars.empty()) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& p : pillars) {
      YAML::Node item = flow_map();
      item["center"] = flow({p.center_W.x(), p.center_W.y()});
      item["radius"] = fmt(p.radius_m);
      item["height"] = fmt(p.height_m);
      list.push_back(item);
    }
    world["cylinders"] = list;
  }
  // The obstacles as written (rounded) are the ones checked.
  for (const auto& w : walls)
    if (geometry::surface_distance(w, start) < start_r + kStartClearance_m)
      throw DrawFailure("a wall stands within " + fmt(kStartClearance_m) + " m of the start region");
  for (const auto& p : pillars)
    if (geometry::surface_distance(p, start) < start_r + kStartClearance_m)
      throw DrawFailure("a pillar stands within " + fmt(kStartClearance_m) + " m of the start region");
  out.values.insert(out.values.end(), kind_values.begin(), kind_values.end());

  // Into the family's `scenario:` map (its own keys keep their places in the family file).
  if (!family.root["scenario"].IsDefined() || family.root["scenario"].IsNull())
    family.root["scenario"] = YAML::Node(YAML::NodeType::Map);
  YAML::Node sc;
  sc.reset(family.root["scenario"]);
  char name[32];
  std::snprintf(name, sizeof name, "_%03d", index);
  sc["name"] = family.name + name;
  sc["seed"] = std::to_string(run_seed);
  sc["duration"] = fmt(duration);
  if (world.size() > 0) sc["world"] = world; else sc.remove("world");
  if (!sc["swarm"].IsDefined() || sc["swarm"].IsNull()) sc["swarm"] = YAML::Node(YAML::NodeType::Map);
  YAML::Node swarm;
  swarm.reset(sc["swarm"]);
  swarm["count"] = std::to_string(count);
  YAML::Node st = flow_map();
  st["center"] = flow({start.x(), start.y(), altitude});
  st["radii"] = flow({start_r, start_r, kStartHeight_m});
  st["min_spacing"] = fmt(start_spacing);
  st["yaw"] = fmt(heading);
  swarm["start"] = st;
  YAML::Node goals(YAML::NodeType::Sequence);
  for (std::size_t k = 1; k < waypoints.size(); ++k) goals.push_back(flow({waypoints[k].x(), waypoints[k].y(), altitude}));
  swarm["goals"] = goals;
  for (const std::string& o : overrides) world::apply_override(sc, o, *family.source);

  // Validated where the family's own keys are (their errors point into the family file) ...
  const Scenario checked = load_scenario(sc, family.source);
  for (const auto& g : checked.swarm.goals_W) {
    for (const auto& w : walls)
      if (geometry::surface_distance(w, g.head<2>()) < checked.swarm.goal_radius_m)
        throw DrawFailure("a wall stands inside a goal's radius");
    for (const auto& p : pillars)
      if (geometry::surface_distance(p, g.head<2>()) < checked.swarm.goal_radius_m)
        throw DrawFailure("a pillar stands inside a goal's radius");
  }

  // ... then written and read back as the draw's own file, which is what runs.
  YAML::Emitter em;
  em << sc;
  std::string text = "# Drawn from the family " + family.file + " (campaign seed " + std::to_string(campaign_seed) +
                     ", draw " + std::to_string(index) + ", attempt " + std::to_string(attempt) + "):\n#";
  for (const auto& [k, v] : out.values) text += " " + k + "=" + fmt(v);
  text += "\n";
  text += em.c_str();
  text += "\n";
  out.yaml = text;
  auto source = std::make_shared<world::YamlSource>();
  source->file = "draws/" + std::string(name + 1) + ".yaml";
  out.scenario = load_scenario(YAML::Load(text), source);
  return out;
}

}  // namespace uvswarm::sim
