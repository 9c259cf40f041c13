// Unit tests of src/uvswarm/agent/onboard: one UAV's onboard loop, and the no-communication
// invariant (DESIGN §2) at its boundary.
//
// The invariant has three parts checked here:
//  1. at compile time, Onboard::step's signature: the agent's own SensorFrame in, its own Command out;
//  2. at compile time, SensorFrame holds exactly t_s, own, neighbors_updated, neighbors,
//     obstacles_updated, circles, lines, uv, scan, flight (a structured binding of 10 names only compiles
//     with exactly 10 data members; designated initializers only compile with these names in this order),
//     a UV frame is an image or points of the agent's own camera, a laser scan is its own ranges, and the
//     flight sensors are its own IMU, AHRS, GNSS and range finder samples;
//  3. the build graph (src/CMakeLists.txt, parsed here): the agent's CMake target links only
//     uvswarm_swarm, uvswarm_uvdar, uvswarm_lidar, uvswarm_flight and uvswarm_geometry, its whole link
//     closure holds none of the simulator's side (uvswarm_sim, uvswarm_world, the <module>_sim
//     libraries with the truth-side models: renderer, scanner model, dynamics, sensor models), no
//     target on it compiles one of their files, and the agent's and the onboard uvdar/lidar/flight
//     files include none of them; so onboard code cannot see the simulator, the world's truth or
//     another agent. The renderer, scanner, dynamics and sensor models sit beside the onboard files
//     of their module folder, in the separate *_sim target.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "uvswarm/agent/onboard.hpp"
#include "uvswarm/agent/sensor_frame.hpp"
#include "scan_fixtures.hpp"

namespace {

using namespace uvswarm::agent;  // NOLINT: the module under test.
namespace swarm = uvswarm::swarm;
using uvswarm::geometry::rotate_yaw;
using uvswarm::geometry::unrotate_yaw;

constexpr double kPi = std::numbers::pi;

void expect_near(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), tol) << "actual " << actual.transpose();
}

// =============================================================================================
// The no-communication invariant, at compile time.

static_assert(std::is_same_v<decltype(&Onboard::step), const Command& (Onboard::*)(const SensorFrame&)>,
              "Onboard::step must take only this agent's SensorFrame and return its Command");

// SensorFrame has exactly nine data members, of these types, in this order: a structured binding
// needs exactly one name per data member, and the deduced return type is only known after the body
// (with the binding) is instantiated, here inside decltype, so this is all checked at compile time.
template <typename... Ts>
struct TypeList {};

template <typename T>
auto members9(const T& x) {
  const auto& [a, b, c, d, e, f, g, h, i] = x;
  return TypeList<std::remove_cvref_t<decltype(a)>, std::remove_cvref_t<decltype(b)>,
                  std::remove_cvref_t<decltype(c)>, std::remove_cvref_t<decltype(d)>,
                  std::remove_cvref_t<decltype(e)>, std::remove_cvref_t<decltype(f)>,
                  std::remove_cvref_t<decltype(g)>, std::remove_cvref_t<decltype(h)>,
                  std::remove_cvref_t<decltype(i)>>{};
}

template <typename T>
auto members11(const T& x) {
  const auto& [a, b, c, d, e, f, g, h, i, j, k] = x;
  return TypeList<std::remove_cvref_t<decltype(a)>, std::remove_cvref_t<decltype(b)>,
                  std::remove_cvref_t<decltype(c)>, std::remove_cvref_t<decltype(d)>,
                  std::remove_cvref_t<decltype(e)>, std::remove_cvref_t<decltype(f)>,
                  std::remove_cvref_t<decltype(g)>, std::remove_cvref_t<decltype(h)>,
                  std::remove_cvref_t<decltype(i)>, std::remove_cvref_t<decltype(j)>,
                  std::remove_cvref_t<decltype(k)>>{};
}

template <typename T>
auto members10(const T& x) {
  const auto& [a, b, c, d, e, f, g, h, i, j] = x;
  return TypeList<std::remove_cvref_t<decltype(a)>, std::remove_cvref_t<decltype(b)>,
                  std::remove_cvref_t<decltype(c)>, std::remove_cvref_t<decltype(d)>,
                  std::remove_cvref_t<decltype(e)>, std::remove_cvref_t<decltype(f)>,
                  std::remove_cvref_t<decltype(g)>, std::remove_cvref_t<decltype(h)>,
                  std::remove_cvref_t<decltype(i)>, std::remove_cvref_t<decltype(j)>>{};
}

template <typename T>
auto members7(const T& x) {
  const auto& [a, b, c, d, e, f, g] = x;
  return TypeList<std::remove_cvref_t<decltype(a)>, std::remove_cvref_t<decltype(b)>,
                  std::remove_cvref_t<decltype(c)>, std::remove_cvref_t<decltype(d)>,
                  std::remove_cvref_t<decltype(e)>, std::remove_cvref_t<decltype(f)>,
                  std::remove_cvref_t<decltype(g)>>{};
}

template <typename T>
auto members4(const T& x) {
  const auto& [a, b, c, d] = x;
  return TypeList<std::remove_cvref_t<decltype(a)>, std::remove_cvref_t<decltype(b)>,
                  std::remove_cvref_t<decltype(c)>, std::remove_cvref_t<decltype(d)>>{};
}

template <typename T>
auto members3(const T& x) {
  const auto& [a, b, c] = x;
  return TypeList<std::remove_cvref_t<decltype(a)>, std::remove_cvref_t<decltype(b)>,
                  std::remove_cvref_t<decltype(c)>>{};
}

static_assert(std::is_aggregate_v<SensorFrame>);
static_assert(std::is_same_v<decltype(members11(std::declval<const SensorFrame&>())),
                             TypeList<double,                          // t_s
                                      OwnState,                        // own
                                      bool,                            // neighbors_updated
                                      std::vector<NeighborDetection>,  // neighbors
                                      bool,                            // obstacles_updated
                                      std::vector<ObstacleCircle>,     // circles
                                      std::vector<ObstacleLine>,       // lines
                                      std::vector<UvFrame>,            // uv
                                      uvswarm::lidar::LaserScan,       // scan
                                      uvswarm::flight::FlightSensors,  // flight
                                      // The opt-in radio of the collision-avoidance supervisor
                                      // (flight.collision_avoidance, off by default; then empty,
                                      // and summary.json says "communication": false).
                                      std::vector<PredictionMessage>>>,  // radio
              "SensorFrame must hold only the agent's own sensor outputs (and the opt-in radio)");
// The flight sensors are the agent's own: time, IMU, AHRS attitude, GNSS fix, range finder.
static_assert(std::is_same_v<decltype(members7(std::declval<const uvswarm::flight::FlightSensors&>())),
                             TypeList<double, uvswarm::flight::ImuSample, uvswarm::flight::AttitudeSample, bool,
                                      uvswarm::flight::GnssSample, bool, uvswarm::flight::RangeSample>>,
              "the flight sensors are the agent's own IMU, AHRS, GNSS and range finder");
// A laser scan is the agent's own laser's ranges and their geometry: fresh, t_s, angle_min,
// angle_increment, range_min, range_max, roll, pitch, ranges.
static_assert(std::is_same_v<decltype(members9(std::declval<const uvswarm::lidar::LaserScan&>())),
                             TypeList<bool, double, double, double, double, double, double, double, std::vector<float>>>,
              "a laser scan is the agent's own laser's ranges");
static_assert(std::is_same_v<decltype(members4(std::declval<const UvFrame&>())),
                             TypeList<bool, double, uvswarm::uvdar::ImageView, std::vector<uvswarm::uvdar::Point>>>,
              "a UV frame is the agent's own camera image or its detected points");

// The other values crossing the boundary carry only the agent's own data.
// The own state: position, velocity, heading and tilt (the agent's own estimate, or its odometry).
static_assert(std::is_same_v<decltype(members4(std::declval<const OwnState&>())),
                             TypeList<Vec3, Vec3, double, uvswarm::geometry::Mat3>>);
static_assert(std::is_same_v<decltype(members4(std::declval<const Command&>())),
                             TypeList<Vec3, Vec3, double, uvswarm::flight::MotorVector>>);
static_assert(std::is_same_v<decltype(members3(std::declval<const NeighborDetection&>())),
                             TypeList<int, Vec3, double>>);

TEST(NoCommunication, SensorFrameHasExactlyTheListedMembers) {
  // Designated initializers compile only with these member names, in declaration order.
  SensorFrame frame{.t_s = 1.5,
                    .own = OwnState{{1, 2, 3}, {0, 0, 0}, 0.25},
                    .neighbors_updated = true,
                    .neighbors = {NeighborDetection{4, {5, 0, 0}, 1.4}},
                    .obstacles_updated = true,
                    .circles = {ObstacleCircle{{3, 0, 0}, 0.5}},
                    .lines = {ObstacleLine{{0, 1, 0}, {0, -2, 0}}},
                    .uv = {UvFrame{.fresh = true, .t_s = 1.49, .image = {}, .points = {{10.0, 20.0, 200}}}},
                    .scan = {.fresh = true, .t_s = 1.45, .angle_min_rad = -kPi, .angle_increment_rad = kPi / 800,
                             .range_min_m = 0.15, .range_max_m = 14.0, .roll_rad = 0.0, .pitch_rad = 0.0,
                             .ranges_m = std::vector<float>(1600, 3.0f)},
                    .flight = {.t_s = 1.5, .imu = {}, .attitude = {}, .gnss_fresh = true, .gnss = {.t_s = 1.5, .p_W = {1, 2, 3}},
                               .range_fresh = false, .range = {}},
                    .radio = {}};
  EXPECT_EQ(frame.t_s, 1.5);
  EXPECT_TRUE(frame.flight.gnss_fresh);
  EXPECT_EQ(frame.uv.size(), 1u);
  EXPECT_EQ(frame.neighbors.size(), 1u);
  EXPECT_EQ(frame.circles.size(), 1u);
  EXPECT_EQ(frame.lines.size(), 1u);
  frame.clear_outputs();
  EXPECT_FALSE(frame.neighbors_updated);
  EXPECT_FALSE(frame.obstacles_updated);
  EXPECT_TRUE(frame.neighbors.empty() && frame.circles.empty() && frame.lines.empty());
  EXPECT_FALSE(frame.scan.fresh);
  EXPECT_EQ(frame.scan.ranges_m.size(), 1600u);  // Capacity kept: the simulator overwrites it.
  EXPECT_EQ(frame.t_s, 1.5);  // Own state and time are not outputs: kept.
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The build graph as src/CMakeLists.txt declares it: each add_library/add_executable's sources
// (paths relative to src/), and each target's link items over all its target_link_libraries calls,
// PUBLIC, PRIVATE and INTERFACE alike (a static library's private links are on its users' link
// lines too).
struct BuildGraph {
  std::map<std::string, std::vector<std::string>> sources;
  std::map<std::string, std::vector<std::string>> links;
};

BuildGraph parse_build_graph(const std::string& cmake) {
  std::string text;  // Comments dropped: '#' to the end of the line (the file has no '#' in strings).
  std::istringstream lines(cmake);
  for (std::string line; std::getline(lines, line);) text += line.substr(0, line.find('#')) + '\n';
  const std::regex command_re(R"(\b(add_library|add_executable|target_link_libraries)\s*\(([^)]*)\))");
  const std::set<std::string> keywords{"PUBLIC", "PRIVATE", "INTERFACE", "STATIC", "SHARED", "OBJECT", "MODULE"};
  BuildGraph g;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), command_re); it != std::sregex_iterator(); ++it) {
    std::istringstream args((*it)[2].str());
    std::string target;
    args >> target;
    std::vector<std::string>& items = (*it)[1].str() == "target_link_libraries" ? g.links[target] : g.sources[target];
    for (std::string w; args >> w;)
      if (!keywords.contains(w)) items.push_back(w);
  }
  return g;
}

BuildGraph source_build_graph() {
  return parse_build_graph(read_text(std::filesystem::path{UVSWARM_SOURCE_DIR} / "src" / "CMakeLists.txt"));
}

// Everything on `target`'s link line, transitively (not `target` itself), each with the target that
// first links it.
std::map<std::string, std::string> link_closure(const BuildGraph& g, const std::string& target) {
  std::map<std::string, std::string> linked_by;
  std::vector<std::string> todo{target};
  while (!todo.empty()) {
    const std::string t = todo.back();
    todo.pop_back();
    if (const auto it = g.links.find(t); it != g.links.end())
      for (const std::string& l : it->second)
        if (l != target && linked_by.emplace(l, t).second) todo.push_back(l);
  }
  return linked_by;
}

// "target -> ... -> item": how `item` gets onto the link line of the closure's target.
std::string link_chain(const std::map<std::string, std::string>& linked_by, std::string item) {
  std::string chain = item;
  for (auto it = linked_by.find(item); it != linked_by.end(); it = linked_by.find(item)) {
    item = it->second;
    chain = item + " -> " + chain;
  }
  return chain;
}

// The simulator's side: sim, the world's truth, and every <module>_sim library (a module's
// truth-side models).
std::set<std::string> sim_side_targets(const BuildGraph& g) {
  std::set<std::string> out{"uvswarm_sim", "uvswarm_world"};
  for (const auto& entry : g.sources)
    if (entry.first.ends_with("_sim")) out.insert(entry.first);
  return out;
}

// The files of the simulator's side (relative to src/): its targets' sources and the headers beside
// them (renderer.cpp -> renderer.hpp).
std::set<std::string> sim_side_files(const BuildGraph& g) {
  std::set<std::string> out;
  for (const std::string& t : sim_side_targets(g)) {
    if (!g.sources.contains(t)) continue;
    for (const std::string& s : g.sources.at(t)) {
      out.insert(s);
      if (s.ends_with(".cpp")) out.insert(s.substr(0, s.size() - 4) + ".hpp");
    }
  }
  return out;
}

// The truth-side models, each in the simulator-side target it belongs to.
const std::map<std::string, std::string> kTruthSideSources{
    {"uvswarm/uvdar/renderer.cpp", "uvswarm_uvdar_sim"},
    {"uvswarm/lidar/scanner.cpp", "uvswarm_lidar_sim"},
    {"uvswarm/flight/dynamics.cpp", "uvswarm_flight_sim"},
    {"uvswarm/flight/sensor_models.cpp", "uvswarm_flight_sim"},
    {"uvswarm/world/world.cpp", "uvswarm_world"}};

TEST(NoCommunication, AgentLinkClosureHoldsNoSimulatorSideTarget) {
  const BuildGraph g = source_build_graph();
  const std::set<std::string> sim_side = sim_side_targets(g);
  // The simulator-side targets exist and sim links them (a rename cannot make this test vacuous).
  const auto sim_links = link_closure(g, "uvswarm_sim");
  for (const char* t : {"uvswarm_world", "uvswarm_uvdar_sim", "uvswarm_lidar_sim", "uvswarm_flight_sim"}) {
    EXPECT_TRUE(g.sources.contains(t)) << t << " is not defined in src/CMakeLists.txt";
    EXPECT_TRUE(sim_links.contains(t)) << "uvswarm_sim does not link " << t;
  }
  const auto agent_links = link_closure(g, "uvswarm_agent");
  for (const std::string& t : sim_side)
    EXPECT_FALSE(agent_links.contains(t)) << "the agent links the simulator's side: "
                                          << link_chain(agent_links, t);
  // All of it: the onboard modules, the YAML reader (layout and airframe files) and their libraries.
  std::set<std::string> closure;
  for (const auto& entry : agent_links) closure.insert(entry.first);
  EXPECT_EQ(closure, (std::set<std::string>{"Eigen3::Eigen", "uvswarm_flight", "uvswarm_geometry", "uvswarm_lidar",
                                            "uvswarm_swarm", "uvswarm_uvdar", "uvswarm_yaml", "yaml-cpp"}));
}

TEST(NoCommunication, OnboardTargetsCompileNoTruthSideSource) {
  const std::filesystem::path src = std::filesystem::path{UVSWARM_SOURCE_DIR} / "src";
  const BuildGraph g = source_build_graph();
  // Each truth-side model is compiled in its simulator-side target...
  for (const auto& [file, target] : kTruthSideSources) {
    EXPECT_TRUE(std::filesystem::exists(src / file)) << file;
    ASSERT_TRUE(g.sources.contains(target)) << target << " is not defined in src/CMakeLists.txt";
    EXPECT_EQ(std::ranges::count(g.sources.at(target), file), 1) << target << " does not compile " << file;
  }
  // ... and no target on the agent's link line compiles one of them (wherever it is listed), nor any
  // other source of the simulator's side.
  std::set<std::string> truth_side = sim_side_files(g);
  for (const auto& entry : kTruthSideSources) truth_side.insert(entry.first);
  std::set<std::string> onboard{"uvswarm_agent"};
  for (const auto& entry : link_closure(g, "uvswarm_agent"))
    if (g.sources.contains(entry.first)) onboard.insert(entry.first);
  int sources = 0;
  for (const std::string& t : onboard)
    for (const std::string& s : g.sources.at(t)) {
      ++sources;
      EXPECT_TRUE(std::filesystem::exists(src / s)) << t << ": " << s;
      EXPECT_FALSE(truth_side.contains(s) || s.starts_with("uvswarm/sim/"))
          << t << " compiles " << s << ", the simulator's";
    }
  EXPECT_EQ(onboard.size(), 7u);  // agent, swarm, uvdar, lidar, flight, geometry, yaml
  EXPECT_GE(sources, 26);
}

TEST(NoCommunication, AgentSourcesReachOnlySwarmUvdarLidarFlightAndGeometry) {
  const std::filesystem::path root{UVSWARM_SOURCE_DIR};
  BuildGraph g = source_build_graph();
  EXPECT_EQ(g.links["uvswarm_agent"], (std::vector<std::string>{"uvswarm_swarm", "uvswarm_uvdar", "uvswarm_lidar",
                                                                "uvswarm_flight", "uvswarm_geometry"}));
  // lidar links geometry only: the extraction cannot reach the world's obstacles.
  EXPECT_EQ(g.links["uvswarm_lidar"], (std::vector<std::string>{"uvswarm_geometry"}));
  const std::set<std::string> sim_files = sim_side_files(g);
  for (const char* h : {"uvswarm/uvdar/renderer.hpp", "uvswarm/lidar/scanner.hpp", "uvswarm/flight/dynamics.hpp",
                        "uvswarm/flight/sensor_models.hpp", "uvswarm/world/world.hpp"})
    ASSERT_TRUE(sim_files.contains(h)) << h;

  const std::regex include_re(R"(#\s*include\s*"([^"]+)\")");
  auto includes = [&](const std::filesystem::path& p) {
    const std::string text = read_text(p);
    std::vector<std::string> out;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), include_re); it != std::sregex_iterator(); ++it)
      out.push_back((*it)[1].str());
    return out;
  };

  // The agent's sources: project headers only from agent, swarm, uvdar, lidar, flight and geometry,
  // none of the simulator's side (flight/sensors.hpp is the samples, FlightSensors; the models are in
  // sensor_models.hpp), and no name of the truth or of a model of the simulator's.
  const std::regex sim_only_re(R"(\b(Dynamics|RigidBodyState|ImuModel|GnssModel|RangeFinderModel|AhrsModel|ImuState|)"
                               R"(GnssState|AhrsState|Renderer|RenderParams|Scanner|ScannerParams|ScanPose)\b)");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(root / "src" / "uvswarm" / "agent")) {
    ++files;
    for (const std::string& inc : includes(entry.path())) {
      const bool allowed = inc.starts_with("uvswarm/agent/") || inc.starts_with("uvswarm/swarm/") ||
                           inc.starts_with("uvswarm/uvdar/") || inc.starts_with("uvswarm/lidar/") ||
                           inc.starts_with("uvswarm/flight/") || inc.starts_with("uvswarm/geometry/");
      EXPECT_TRUE(allowed) << entry.path() << " includes \"" << inc << "\"";
      EXPECT_FALSE(sim_files.contains(inc)) << entry.path() << " includes \"" << inc << "\", the simulator's";
    }
    EXPECT_FALSE(std::regex_search(read_text(entry.path()), sim_only_re))
        << entry.path() << " names the truth or a model of the simulator's";
  }
  EXPECT_GE(files, 23);  // onboard.{hpp,cpp}, its stages' (onboard.hpp lists them) and their helpers, sensor_frame.hpp

  // The onboard files of uvdar/, lidar/ and flight/ (the agent links them) include only their module
  // and geometry, none of the simulator's side (the renderer, the scanner model, the dynamics and the
  // sensor models beside them), and of world/ only the YAML reader (uvdar: layout files; flight:
  // airframe files). The simulator's files there are the simulator's business.
  struct Module {
    const char* name;
    bool reads_yaml;
    int min_onboard_files;
  };
  for (const Module& m : {Module{"uvdar", true, 18}, Module{"lidar", false, 4}, Module{"flight", true, 13}}) {
    const std::string dir = std::string("uvswarm/") + m.name + "/";
    int onboard_files = 0, sim_side = 0;
    for (const auto& entry : std::filesystem::directory_iterator(root / "src" / dir)) {
      const std::string rel = dir + entry.path().filename().string();
      if (sim_files.contains(rel)) {
        ++sim_side;
        continue;
      }
      ++onboard_files;
      for (const std::string& inc : includes(entry.path())) {
        const bool allowed = inc.starts_with(dir) || inc.starts_with("uvswarm/geometry/") ||
                             (m.reads_yaml && inc == "uvswarm/world/yaml_reader.hpp");
        EXPECT_TRUE(allowed) << rel << " includes \"" << inc << "\"";
        EXPECT_FALSE(sim_files.contains(inc)) << rel << " includes \"" << inc << "\", the simulator's";
      }
    }
    EXPECT_GE(onboard_files, m.min_onboard_files) << m.name;
    EXPECT_GE(sim_side, 2) << m.name;  // renderer, scanner, dynamics + sensor_models: .hpp and .cpp
  }
}

// =============================================================================================
// Helpers

AgentConfig base_config() {
  AgentConfig c;
  c.model = swarm::ModelParams{};  // Unit weights, kNeighbor, R_n = 8, R_o = 5, lambda = 10, v_m = 2.
  c.own_state.base_rate_hz = 100.0;
  return c;
}

SensorFrame frame_at(double t_s, const OwnState& own) {
  SensorFrame f;
  f.t_s = t_s;
  f.own = own;
  return f;
}

// =============================================================================================
// Behaviour

TEST(Onboard, NothingSensedNoGoalHovers) {
  Onboard ob(base_config());
  const Command& cmd = ob.step(frame_at(0.0, OwnState{{1, 2, 3}, {0, 0, 0}, 0.3}));
  EXPECT_EQ(cmd.v_ref_W, Vec3::Zero());
  expect_near(cmd.p_ref_W, {1, 2, 3}, 0.0);
  EXPECT_EQ(cmd.yaw_ref_rad, 0.3);
  EXPECT_FALSE(ob.final_goal_reached());
}

TEST(Onboard, MovesTowardAFarNeighbor) {
  // Heading yaw = pi/2 (x_H = y_W). A neighbor 6 m ahead in H, i.e. at own + (0, 6, 0) in W.
  // f_b = (1 - kappa(6, 8)) (6,0,0), kappa = 1/sqrt 6 - 1/sqrt 8 ~ 0.055 -> |f| ~ 5.67 m,
  // lambda |f| ~ 57 > v_m = 2: v_H = (2,0,0), v_W = RotZ(pi/2) v_H = (0, 2, 0).
  Onboard ob(base_config());
  SensorFrame f = frame_at(0.0, OwnState{{1, 2, 0}, {0, 0, 0}, kPi / 2});
  f.neighbors_updated = true;
  f.neighbors = {NeighborDetection{1, {6, 0, 0}, 0.0}};
  const Command& cmd = ob.step(f);
  EXPECT_EQ(ob.trace().neighbors, 1);
  const double kap = 1.0 / std::sqrt(6.0) - 1.0 / std::sqrt(8.0);
  expect_near(ob.trace().out.f_b, {(1.0 - kap) * 6.0, 0, 0}, 1e-12);  // Closed form, O(10) values.
  // 1e-12 (not 0): cos(pi/2) ~ 6e-17 enters through the rotations.
  expect_near(cmd.v_ref_W, {0, 2, 0}, 1e-12);
  expect_near(cmd.p_ref_W, {1, 2.2, 0}, 1e-12);  // r_k = own + v/lambda (figure 5).
  EXPECT_EQ(cmd.yaw_ref_rad, kPi / 2);
}

// The floor: a far neighbor straight below draws the UAV down (cohesion), but never below
// min_altitude: 1/s times the room left on the way down, and back up from below it.
TEST(Onboard, MinAltitudeFloorsTheCommandedDescent) {
  auto vz_at = [](double floor_m, double z_m) {
    AgentConfig c = base_config();
    c.shaping.min_altitude_m = floor_m;
    Onboard ob(c);
    SensorFrame f = frame_at(0.0, OwnState{{0, 0, z_m}, {0, 0, 0}, 0.0});
    f.neighbors_updated = true;
    f.neighbors = {NeighborDetection{1, {0, 0, -6.0}, 0.0}};  // Far below: drawn to it at v_m.
    return ob.step(f).v_ref_W.z();
  };
  EXPECT_LT(vz_at(0.0, 1.2), -0.5);                // No floor: down it goes.
  EXPECT_NEAR(vz_at(1.0, 1.2), -0.2, 1e-12);       // 0.2 m of room: at most 0.2 m/s down.
  EXPECT_NEAR(vz_at(1.0, 0.6), 0.4, 1e-12);        // Below the floor: back up.
  EXPECT_LT(vz_at(1.0, 5.0), -0.5);                // Far above it: untouched.
}

TEST(Onboard, PrintedReadingSubtractsTwiceOwnVelocity) {
  // Same single first sighting (tracked velocity 0) while moving at v_W = (1,0,0), yaw 0.
  // kNeighbor: v_ij = 0. kPrinted: v_ij = 0 - 2 (1,0,0), so f_b differs by -2 v_i/lambda = (-0.2,0,0).
  const OwnState own{{0, 0, 0}, {1, 0, 0}, 0.0};
  SensorFrame f = frame_at(0.0, own);
  f.neighbors_updated = true;
  f.neighbors = {NeighborDetection{1, {3, 1, 0}, 0.0}};
  AgentConfig neighbor_cfg = base_config();
  AgentConfig printed_cfg = base_config();
  printed_cfg.model.neighbor_velocity = swarm::NeighborVelocity::kPrinted;
  Onboard a(neighbor_cfg), b(printed_cfg);
  a.step(f);
  b.step(f);
  expect_near(b.trace().out.f_b - a.trace().out.f_b, {-0.2, 0, 0}, 1e-12);
}

TEST(Onboard, VelocityCommandNeverExceedsMaxSpeed) {
  AgentConfig cfg = base_config();
  cfg.model.max_speed_mps = 1.5;
  cfg.model.goal_weight = 5.0;
  cfg.model.obstacle_weight = 8.0;
  cfg.own_state.base_rate_hz = 10.0;  // One model step per frame.
  cfg.mission.goals_W = {{30, 0, 0}};
  Onboard ob(cfg);
  double max_norm = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.1;
    const OwnState own{{0.5 * t, std::sin(t), 0}, {0.5, std::cos(t), 0}, 0.2 * t};
    SensorFrame f = frame_at(t, own);
    f.neighbors_updated = true;
    f.neighbors = {NeighborDetection{1, {0.3 + 0.2 * std::sin(t), 0.1, 0}, t},  // Very close: strong push.
                   NeighborDetection{2, {7, -3 * std::cos(t), 0}, t},
                   NeighborDetection{3, {-2, 4, 0.5}, t}};
    f.obstacles_updated = true;
    f.circles = {ObstacleCircle{{0.9 + 0.3 * std::cos(t), -0.2, 0}, 0.4}};
    f.lines = {ObstacleLine{{0, 1, 0}, {0.5, -0.6, 0}}};
    const Command& cmd = ob.step(f);
    const double n = cmd.v_ref_W.norm();
    max_norm = std::max(max_norm, n);
    EXPECT_LE(n, 1.5 + 1e-12) << "t = " << t;  // 1e-12: rounding of gamma's f/|f| rescaling.
    EXPECT_LE((cmd.p_ref_W - own.p_W).norm(), 1.5 / 10.0 + 1e-12);  // |r_d| = |v|/lambda.
  }
  EXPECT_NEAR(max_norm, 1.5, 1e-12);  // The bound is reached: the case is not trivially slow.
}

TEST(Onboard, GoalSequenceAdvancesWithinGoalRadius) {
  AgentConfig cfg = base_config();
  cfg.mission.goals_W = {{10, 0, 0}, {10, 10, 0}};
  cfg.mission.goal_radius_m = 3.0;
  cfg.mission.goal_dwell_s = 0.0;  // Move on as soon as the goal is within the radius (dwell: next test).
  Onboard ob(cfg);
  const double yaw = 1.0;  // The heading must not change where the goal is in W.
  // 1) At the origin, 10 m from goal 0: heading to it. f_n = (2/10)(1,0,0)_W, lambda |f| = 2 = v_m.
  Command cmd = ob.step(frame_at(0.0, OwnState{{0, 0, 0}, {0, 0, 0}, yaw}));
  EXPECT_EQ(ob.goal_index(), 0);
  expect_near(cmd.v_ref_W, {2, 0, 0}, 1e-12);
  // 2) 3.1 m from goal 0: not yet.
  cmd = ob.step(frame_at(0.1, OwnState{{6.9, 0, 0}, {0, 0, 0}, yaw}));
  EXPECT_EQ(ob.goal_index(), 0);
  // 3) 2.5 m from goal 0: advance to goal 1, and head there: (10,10) - (7.5,0) = (2.5, 10).
  cmd = ob.step(frame_at(0.2, OwnState{{7.5, 0, 0}, {0, 0, 0}, yaw}));
  EXPECT_EQ(ob.goal_index(), 1);
  EXPECT_FALSE(ob.final_goal_reached());
  expect_near(cmd.v_ref_W, 2.0 * Vec3(2.5, 10, 0).normalized(), 1e-12);
  // 4) 2 m from the last goal: reached; the index stays on the last goal.
  ob.step(frame_at(0.3, OwnState{{10, 8, 0}, {0, 0, 0}, yaw}));
  EXPECT_EQ(ob.goal_index(), 1);
  EXPECT_TRUE(ob.final_goal_reached());
}

// A goal sent in flight (the swarm node's goal topic): the mission restarts at it; the own heading
// and the model's schedule are untouched.
TEST(Onboard, SetGoalsReplacesTheMission) {
  AgentConfig cfg = base_config();
  cfg.mission.goals_W = {{10, 0, 0}};
  cfg.mission.goal_radius_m = 3.0;
  cfg.mission.goal_dwell_s = 0.0;
  Onboard ob(cfg);
  ob.step(frame_at(0.0, OwnState{{9, 0, 0}, {0, 0, 0}, 0.0}));  // Within the radius: reached.
  EXPECT_TRUE(ob.final_goal_reached());
  ob.set_goals({{0, -10, 0}, {0, -20, 0}});
  EXPECT_FALSE(ob.final_goal_reached());
  EXPECT_EQ(ob.goal_index(), 0);
  EXPECT_EQ(ob.config().mission.goals_W.size(), 2u);
  // 10 m from the new first goal: f_n = (2/10) (-9, -10, 0) / |.| * 10 -> v = v_m toward it.
  const Command& cmd = ob.step(frame_at(0.1, OwnState{{9, 0, 0}, {0, 0, 0}, 0.0}));
  expect_near(cmd.v_ref_W, 2.0 * Vec3(-9, -10, 0).normalized(), 1e-12);
  ob.set_goals({});  // No goal: it only flocks (alone: hovers).
  EXPECT_EQ(ob.step(frame_at(0.2, OwnState{{9, 0, 0}, {0, 0, 0}, 0.0})).v_ref_W, Vec3::Zero());
}

// Two goals, (10, 0, 0) then (10, 10, 0), radius 3 m, the model at 10 Hz: the goal-sequence tests.
AgentConfig two_goal_config(double dwell_s) {
  AgentConfig cfg = base_config();
  cfg.mission.goals_W = {{10, 0, 0}, {10, 10, 0}};
  cfg.mission.goal_radius_m = 3.0;
  cfg.mission.goal_dwell_s = dwell_s;
  cfg.own_state.base_rate_hz = 10.0;
  return cfg;
}

TEST(Onboard, GoalDwellDelaysAdvancing) {
  // goal_dwell_s = 0.25: the agent must stay within the radius of an intermediate goal that long
  // (measured from entering it, at model steps) before moving on; leaving restarts the clock.
  const AgentConfig cfg = two_goal_config(0.25);
  Onboard ob(cfg);
  const OwnState inside{{8, 0, 0}, {0, 0, 0}, 0.0};   // 2 m from goal 0
  const OwnState outside{{5, 0, 0}, {0, 0, 0}, 0.0};  // 5 m from goal 0
  ob.step(frame_at(0.0, inside));   // Enters at t = 0.
  EXPECT_EQ(ob.goal_index(), 0);
  ob.step(frame_at(0.1, inside));   // 0.1 s < 0.25 s.
  EXPECT_EQ(ob.goal_index(), 0);
  ob.step(frame_at(0.2, outside));  // Leaves: the clock restarts.
  EXPECT_EQ(ob.goal_index(), 0);
  ob.step(frame_at(0.3, inside));   // Re-enters at t = 0.3.
  ob.step(frame_at(0.5, inside));   // 0.2 s < 0.25 s (would have advanced had the clock not restarted).
  EXPECT_EQ(ob.goal_index(), 0);
  ob.step(frame_at(0.6, inside));   // 0.3 s >= 0.25 s: advance.
  EXPECT_EQ(ob.goal_index(), 1);
  EXPECT_FALSE(ob.final_goal_reached());
  // Heading to goal 1 now: (10,10) - (8,0) = (2,10), at v_m = 2.
  expect_near(ob.trace().out.v_mps, 2.0 * Vec3(2, 10, 0).normalized(), 1e-12);
  // The last goal needs no dwell: reached on the first model step inside its radius.
  ob.step(frame_at(0.7, OwnState{{10, 9, 0}, {0, 0, 0}, 0.0}));
  EXPECT_TRUE(ob.final_goal_reached());
  EXPECT_EQ(ob.goal_index(), 1);
}

TEST(Onboard, GoalDwellLastsWhileWeStillGetCloser) {
  // open_4 with UVDAR, seed 6: a UAV left goal 1 after its 3 s dwell while still closing in at
  // 0.5 m/s; its GNSS estimate was 2.9 m from the goal, its truth 5.3 m (radius 5.2 m). The dwell now
  // lasts on while the estimated distance still shrinks (by 0.1 m within dwell/3), at most 3 x dwell.
  const AgentConfig cfg = two_goal_config(0.3);
  auto at = [](double x) { return OwnState{{x, 0, 0}, {0, 0, 0}, 0.0}; };
  Onboard ob(cfg);
  ob.step(frame_at(0.0, at(7.5)));  // Enters, 2.5 m from goal 0.
  ob.step(frame_at(0.1, at(7.7)));
  ob.step(frame_at(0.2, at(7.9)));
  ob.step(frame_at(0.3, at(8.1)));  // 0.3 s in, but 0.2 m closer than 0.1 s ago: on.
  ob.step(frame_at(0.4, at(8.3)));
  EXPECT_EQ(ob.goal_index(), 0);
  ob.step(frame_at(0.5, at(8.3)));  // Stopped: 0.1 s (dwell/3) since the last step closer.
  EXPECT_EQ(ob.goal_index(), 1);
  // Closing in all the while: moves on at 3 x dwell all the same.
  Onboard on(cfg);
  int k = 0;
  for (; k <= 12 && on.goal_index() == 0; ++k) on.step(frame_at(0.1 * k, at(7.05 + 0.2 * k)));
  EXPECT_EQ(on.goal_index(), 1);
  EXPECT_EQ(k - 1, 9);  // Advanced at t = 0.9 s.
}

TEST(Onboard, GoalMarginGatesEnteringButTheDwellHoldsWithinTheFullRadius) {
  // goal_radius 3 m, margin 1 m: the goal is entered within 2 m of the own estimate; the dwell then
  // goes on within 3 m (a UAV at the edge of the crowd at a goal stays counted while it jostles), and
  // only leaving the 3 m restarts it.
  AgentConfig cfg = two_goal_config(0.25);
  cfg.mission.goal_margin_m = 1.0;
  Onboard ob(cfg);
  const OwnState deep{{8.5, 0, 0}, {0, 0, 0}, 0.0};   // 1.5 m from goal 0: inside the margin
  const OwnState edge{{7.5, 0, 0}, {0, 0, 0}, 0.0};   // 2.5 m: within the radius, not the margin
  const OwnState out{{6.5, 0, 0}, {0, 0, 0}, 0.0};    // 3.5 m: outside
  ob.step(frame_at(0.0, edge));  // The edge alone does not enter.
  ob.step(frame_at(0.1, edge));
  ob.step(frame_at(0.2, edge));
  ob.step(frame_at(0.3, edge));
  EXPECT_EQ(ob.goal_index(), 0);
  ob.step(frame_at(0.4, deep));  // Enters at t = 0.4.
  ob.step(frame_at(0.5, edge));  // Still dwelling at the edge.
  ob.step(frame_at(0.6, edge));  // 0.2 s < 0.25 s.
  EXPECT_EQ(ob.goal_index(), 0);
  ob.step(frame_at(0.7, edge));  // 0.3 s: moves on.
  EXPECT_EQ(ob.goal_index(), 1);
  // Leaving the full radius restarts the clock, and the edge alone does not enter again.
  Onboard again(cfg);
  again.step(frame_at(0.0, deep));
  again.step(frame_at(0.1, out));   // Left: restart.
  again.step(frame_at(0.2, edge));  // The edge does not re-enter.
  again.step(frame_at(0.3, edge));
  again.step(frame_at(0.4, edge));
  EXPECT_EQ(again.goal_index(), 0);
}

TEST(Onboard, ModelRunsAtItsOwnRate) {
  // step() is called at 100 Hz; the model at lambda = 10 Hz. The own position changes every call
  // (y = t), so the goal direction, hence f, changes at every model step: the trace must change
  // exactly at t = 0, 0.1, 0.2, ... and stay bit-identical in between.
  AgentConfig cfg = base_config();
  cfg.mission.goals_W = {{10, 0, 0}};
  cfg.mission.goal_radius_m = 0.5;
  Onboard ob(cfg);
  Vec3 last_f = Vec3::Constant(std::nan(""));
  Vec3 last_v = last_f;
  int changes = 0;
  for (int k = 0; k < 100; ++k) {
    const double t = k / 100.0;
    const Command cmd = ob.step(frame_at(t, OwnState{{0, t, 0}, {0, 1, 0}, 0.0}));
    const Vec3 f = ob.trace().out.f;
    const bool changed = !(f == last_f);
    if (k % 10 == 0) {
      EXPECT_TRUE(changed) << "model should run at k = " << k;
      // At a model step the force is the one for the current position: (2/10) unit((10, -t, 0)).
      expect_near(f, 0.2 * Vec3(10, -t, 0).normalized(), 1e-12);
    } else {
      EXPECT_FALSE(changed) << "model should not run at k = " << k;
      EXPECT_EQ(cmd.v_ref_W, last_v) << "command held between model steps, k = " << k;
    }
    changes += changed ? 1 : 0;
    last_f = f;
    last_v = cmd.v_ref_W;
  }
  EXPECT_EQ(changes, 10);
}

TEST(Onboard, ObstaclesBecomeVirtualParticlesAndPersist) {
  // Yaw 0, own velocity (1,2,0), no margin. Circle c = (4,0,0), r = 1 -> particle x = (3,0,0),
  // v = (1/4)(0,2,0) = (0,0.5,0) (eqs. (10)-(11)). Line n = (0,1,0), p_hat = (0,-3,0) -> x = (0,-3,0),
  // v = (1,0,0)/3 (eqs. (12)-(13)). A circle the agent is inside (c = (0.2,0,0), r = 0.5) is held
  // 0.05 m away on the right side: r' = 0.2 - 0.05 = 0.15, x = (1 - 0.75) c = (0.05,0,0),
  // v = 0.75 (0,2,0) = (0,1.5,0); it still pushes the agent out, along -x.
  AgentConfig cfg = base_config();
  cfg.own_state.base_rate_hz = 10.0;
  cfg.obstacles.margin_m = 0.0;
  Onboard ob(cfg);
  const OwnState own{{0, 0, 0}, {1, 2, 0}, 0.0};
  SensorFrame f = frame_at(0.0, own);
  f.obstacles_updated = true;
  f.circles = {ObstacleCircle{{4, 0, 0}, 1.0}, ObstacleCircle{{0.2, 0, 0}, 0.5}};
  f.lines = {ObstacleLine{{0, 1, 0}, {0, -3, 0}}};
  ob.step(f);
  EXPECT_EQ(ob.trace().obstacles, 3);
  const std::vector<swarm::VirtualParticle> expected{
      {{3, 0, 0}, {0, 0.5, 0}}, {{0.05, 0, 0}, {0, 1.5, 0}}, {{0, -3, 0}, Vec3(1, 0, 0) / 3.0}};
  // 1e-12: closed-form arithmetic.
  expect_near(ob.trace().out.f_n, swarm::obstacle_force(expected, cfg.model), 1e-12);

  // No new perception output: the last one is kept.
  ob.step(frame_at(0.1, own));
  EXPECT_EQ(ob.trace().obstacles, 3);
  // A new, empty output: no obstacles.
  SensorFrame empty = frame_at(0.2, own);
  empty.obstacles_updated = true;
  ob.step(empty);
  EXPECT_EQ(ob.trace().obstacles, 0);
}

TEST(Onboard, ObstacleMarginInflatesObstacles) {
  // Margin 0.5 m. Circle c = (4,0,0), r = 1 -> r' = 1.5: x = (1 - 1.5/4) c = (2.5,0,0),
  // v = (1.5/4)(0,2,0) = (0,0.75,0). Line n = (0,1,0) at distance 3 -> moved 0.5 toward us:
  // p = (0,-2.5,0), x = (0,-2.5,0), v = (1,0,0)/2.5 = (0.4,0,0).
  AgentConfig cfg = base_config();
  cfg.obstacles.margin_m = 0.5;
  Onboard ob(cfg);
  SensorFrame f = frame_at(0.0, OwnState{{0, 0, 0}, {1, 2, 0}, 0.0});
  f.obstacles_updated = true;
  f.circles = {ObstacleCircle{{4, 0, 0}, 1.0}};
  f.lines = {ObstacleLine{{0, 1, 0}, {0, -3, 0}}};
  ob.step(f);
  ASSERT_EQ(ob.trace().obstacles, 2);
  const std::vector<swarm::VirtualParticle> expected{{{2.5, 0, 0}, {0, 0.75, 0}}, {{0, -2.5, 0}, {0.4, 0, 0}}};
  expect_near(ob.trace().out.f_n, swarm::obstacle_force(expected, cfg.model), 1e-12);
}

TEST(Onboard, LostNeighborIsForgotten) {
  AgentConfig cfg = base_config();
  cfg.own_state.base_rate_hz = 10.0;
  cfg.neighbors.tracker.timeout_s = 1.0;
  Onboard ob(cfg);
  SensorFrame f = frame_at(0.0, OwnState{});
  f.neighbors_updated = true;
  f.neighbors = {NeighborDetection{1, {4, 0, 0}, 0.0}};
  ob.step(f);
  EXPECT_EQ(ob.trace().neighbors, 1);
  ob.step(frame_at(0.5, OwnState{}));   // Not seen for 0.5 s: still tracked (predicted).
  EXPECT_EQ(ob.trace().neighbors, 1);
  ob.step(frame_at(1.2, OwnState{}));   // 1.2 s > timeout: dropped.
  EXPECT_EQ(ob.trace().neighbors, 0);
  EXPECT_EQ(ob.trace().out.f, Vec3::Zero());
}

TEST(Onboard, DelayedDetectionsArePlacedWithTheOwnStateAtMeasurementTime) {
  // The observer flies at 1 m/s along x; a static neighbor at (5,1,0). Each detection arrives
  // 50 ms late (det.t_s = t - 0.05, relative to where the observer was then). Placed with the own
  // state at det.t_s the track is static and at the truth, so at a model step f_b is exactly that of
  // a resting neighbor at p_nb - own(t). (Placed with the current state it would be 5 cm off.)
  AgentConfig cfg = base_config();
  Onboard ob(cfg);
  const Vec3 p_nb{5, 1, 0};
  auto own_at = [](int k) { return OwnState{{k / 100.0, 0, 0}, {1, 0, 0}, 0.0}; };
  for (int k = 0; k <= 50; ++k) {
    SensorFrame f = frame_at(k / 100.0, own_at(k));
    if (k >= 5) {
      f.neighbors_updated = true;
      const OwnState then = own_at(k - 5);
      f.neighbors = {NeighborDetection{1, p_nb - then.p_W, (k - 5) / 100.0}};
    }
    ob.step(f);
  }
  // k = 50 is a model step (t = 0.5). x = (5,1,0) - (0.5,0,0) = (4.5,1,0), v = 0.
  const std::vector<swarm::Neighbor> truth{{{4.5, 1, 0}, Vec3::Zero()}};
  // 1e-9: the tracker's finite differences of O(5) m positions over 10 ms leave ~1e-13 m/s.
  expect_near(ob.trace().out.f_b, swarm::boids_force(truth, cfg.model), 1e-9);
}

using uvswarm::agent::fixtures::scan_of_circle;

TEST(Onboard, LidarScansBecomeVirtualParticlesAndGarbageIsHeldThenDropped) {
  AgentConfig cfg = base_config();
  cfg.obstacles.lidar = std::make_shared<const uvswarm::lidar::ExtractorParams>();
  Onboard ob(cfg);
  SensorFrame f = frame_at(0.0, OwnState{{0, 0, 3}, {0, 0, 0}, 0.0});
  f.scan = scan_of_circle(0.0, {2.0, 0.0, 0.0}, 0.3);
  ob.step(f);
  EXPECT_EQ(ob.trace().obstacles, 1);
  EXPECT_LT(ob.trace().out.v_mps.x(), 0.0);  // Pushed away from the trunk ahead.
  EXPECT_EQ(ob.lidar_counts().circles, 1);
  // Garbage (all NaN): counted, the last obstacles held for lidar_hold_s (0.5 s), then dropped.
  f.scan.ranges_m.assign(1600, std::numeric_limits<float>::quiet_NaN());
  for (int k = 1; k <= 8; ++k) {
    f.t_s = f.scan.t_s = 0.1 * k;
    ob.step(f);
    EXPECT_EQ(ob.trace().obstacles, k <= 5 ? 1 : 0) << "t " << f.t_s;
  }
  EXPECT_EQ(ob.lidar_counts().garbage_scans, 8);
  EXPECT_EQ(ob.lidar_counts().scans, 9);
}

TEST(Onboard, LidarReturnsOfATrackedNeighborAreNotObstacles) {
  AgentConfig cfg = base_config();
  cfg.obstacles.lidar = std::make_shared<const uvswarm::lidar::ExtractorParams>();
  Onboard ob(cfg);
  SensorFrame f = frame_at(0.0, OwnState{{0, 0, 3}, {0, 0, 0}, 0.0});
  f.neighbors_updated = true;
  f.neighbors = {NeighborDetection{1, {3.2, 0.3, 0.0}, 0.0}};  // A noisy fix of the UAV at (3, 0).
  f.scan = scan_of_circle(0.0, {3.0, 0.0, 0.0}, 0.3);          // Its body in the scan.
  ob.step(f);
  EXPECT_EQ(ob.trace().obstacles, 0);
  EXPECT_EQ(ob.trace().neighbors, 1);
  EXPECT_EQ(ob.lidar_counts().neighbor_groups, 1);
}

}  // namespace
