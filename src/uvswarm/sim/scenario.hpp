// A scenario: the immutable model of one simulation run (MuJoCo's mjModel, Drake's System).
// Loaded from YAML (docs/scenarios.md documents every key), validated once; the simulator
// never changes it. Mutable state lives in sim::SimState.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uvswarm/agent/onboard.hpp"
#include "uvswarm/flight/airframe.hpp"
#include "uvswarm/lidar/scanner.hpp"
#include "uvswarm/sim/faults.hpp"
#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/led_layout.hpp"
#include "uvswarm/uvdar/ranging.hpp"
#include "uvswarm/world/world.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::sim {

using geometry::Vec3;
using geometry::Mat3;

/// Neighbor perception fidelity (DESIGN §3).
enum class NeighborModel { kIdeal, kNoisy, kUvdarPoints, kUvdar };
/// Obstacle perception fidelity.
enum class ObstacleModel { kKnown, kLidar };
/// Flight fidelity.
enum class FlightModel { kKinematic, kFull };

std::string to_string(NeighborModel m);
std::string to_string(ObstacleModel m);
std::string to_string(FlightModel m);

/// The UV cameras and markers of the uvdar-points and uvdar levels (docs/scenarios.md, docs/uvdar.md).
struct UvdarSettings {
  std::string layout = "quadrotor";      ///< LED layout: "quadrotor", "hexarotor550" or a layout file.
  uvdar::LedLayout led_layout = uvdar::quadrotor_layout();  ///< The layout, loaded from `layout`.
  uvdar::BlinkMode blink = uvdar::BlinkMode::kBinary;  ///< Code family (binary: 14 IDs; frequency: 7).
  std::string cameras = "three";         ///< Camera rig: "three" (left, right, back) or "paper" (left, right).
  double fps = 60.0;                     ///< Camera frame rate = LED bit rate, Hz (> 0, < base rate).
  double exposure_s = 0.001;             ///< Exposure time, s (> 0, < 1/fps).
  double pixel_sigma_px = 0.12;          ///< uvdar-points: std of a marker centroid, px (>= 0): the detector's on rendered frames (uvdar-eval's pixel_sigma_px).
  double frame_drop = 0.0;               ///< Probability a camera frame is lost, [0, 1).
  double max_range_m = 20.0;             ///< UAVs further than this are not drawn at all, m (> 0).
  bool sun = false;                      ///< A sun in the sky (set by sun_azimuth/sun_elevation).
  double sun_azimuth_rad = 0.0;          ///< Direction of the sun in W (azimuth from x), rad.
  double sun_elevation_rad = 0.3;        ///< Elevation of the sun above the horizon, rad.
  double sun_radius_px = 12.0;           ///< Radius of its saturated disk, px.
  int reflections = 0;                   ///< Steady small reflections of the sun (below the horizon).
  /// Full flight: cameras and LEDs fixed to the tilting body (true), or level at the heading (false,
  /// as on a stabilized mount; the default while body-fixed flies worse: docs/flight.md, "Body-fixed mounts").
  bool body_fixed = false;
  /// The onboard ranging's options (keys yaw_grid, border_margin, outlier, unexplained_missing,
  /// misfit_to_bearing; all off or at the 2026-12-15 values by default: docs/uvdar.md "Ranging options").
  uvdar::RangingParams ranging;
  /// The targets' roll and pitch std the ranging allows for (key target_tilt_sigma), rad; unset: the
  /// flight tilt with body-fixed LEDs at full flight, else 0 (resolve_agent_config).
  std::optional<double> target_tilt_sigma_rad;
  bool decisive_reset = false;           ///< The neighbor filter restarts a track at a rejected >= 3-marker fix.
};

struct NeighborPerception {
  NeighborModel model = NeighborModel::kIdeal;
  double rate_hz = 10.0;             ///< Output rate of direct localization, Hz (> 0).
  double range_m = 15.0;             ///< Detection range, m (> 0).
  double fov_azimuth_rad = 2 * M_PI; ///< Full horizontal field of view, centred on the heading, rad.
  double fov_elevation_rad = M_PI;   ///< Full vertical field of view, centred on the horizon, rad.
  double sigma_r_m = 0.0;            ///< Std of the range error (noisy), m.
  double sigma_azimuth_rad = 0.0;    ///< Std of the azimuth error (noisy), rad.
  double sigma_elevation_rad = 0.0;  ///< Std of the elevation error (noisy), rad.
  double dropout = 0.0;              ///< Probability a detection is lost (noisy), [0, 1].
  double latency_s = 0.0;            ///< Delay from measurement to delivery (noisy), s (>= 0).
  UvdarSettings uvdar;               ///< uvdar-points and uvdar levels.
};

/// The simulated 2D laser of the lidar obstacle level (docs/lidar.md, docs/scenarios.md).
struct LidarSettings {
  lidar::ScannerParams scanner;        ///< Beams, range limits (range_max_m = ObstaclePerception::range_m), noise, dropout.
  double body_radius_m = 0.3;          ///< Other UAVs' bodies as the laser sees them: cylinder radius, m (> 0).
  double body_height_m = 0.25;         ///< ... and height, centred on the UAV's position, m (> 0).
  double garbage = 0.0;                ///< Fault injection: probability that a scan is all NaN, [0, 1].
  /// Full flight: the laser fixed to the tilting body (true: the scan plane is B's xy plane), or level
  /// on a stabilized mount (false, the default: docs/lidar.md, "The scanner").
  bool body_fixed = false;
  lidar::ExtractorParams extraction;   ///< The onboard extraction (copied into AgentConfig::obstacles.lidar).
};

struct ObstaclePerception {
  ObstacleModel model = ObstacleModel::kKnown;
  double rate_hz = 20.0;    ///< Output rate (the laser's), Hz (> 0).
  double range_m = 14.0;    ///< Obstacles whose surface is nearer than this are perceived (lidar: the laser's maximum range), m (> 0).
  LidarSettings lidar;      ///< The lidar level's scanner.
};

struct FlightParams {
  FlightModel model = FlightModel::kKinematic;
  double max_speed_mps = 4.0;          ///< Vehicle speed limit, m/s (> 0).
  double max_accel_mps2 = 3.0;         ///< Vehicle acceleration limit, m/s^2 (> 0).
  double time_constant_s = 0.3;        ///< Velocity tracking time constant, s (> 0).
  // The full level (docs/flight.md, "Integration"):
  std::string airframe_name = "f550";  ///< "f550", "x500" or an airframe file.
  flight::AirframeParams airframe = flight::f550();  ///< Loaded from airframe_name.
  std::string constraints = "medium";  ///< The MPC's constraint set: "slow", "medium", "fast".
  /// The MPC's horizontal acceleration bound per axis, at most the set's, m/s^2 (0: the set's). 1.2, a
  /// tilt of 7 deg, keeps a level neighbor ahead in a body-fixed camera's view (clear to 8 deg above
  /// its horizon); measured, not yet the default: docs/flight.md, "Holding the tilt".
  double max_horizontal_accel_mps2 = 0.0;
  bool range_finder = true;            ///< The UAVs carry a height range finder (else z from GNSS).
  bool land = true;                    ///< Land after the final goal was reached and dwelt at.
  double landing_pad_spacing_m = 4.0;  ///< Each UAV lands on its own pad around the final goal, pads this far apart (0: where the dwell ends), m (agent/mission.hpp).
  double trajectory_lead_s = 0.7;      ///< The MPC's reference follows the model's velocity this long, s (agent/flight_stack.hpp).
  double braking_margin = 0.0;         ///< Obstacles inflated onboard by this x v²/(2 a_max) (agent/obstacle_perception.hpp).
  double approach_decel = 0.5;         ///< Approach-speed cap toward obstacles and neighbors: braking at this x a_max (0: off; agent/command_shaping.hpp).
  /// The decentralized collision-avoidance supervisor (agent/collision_supervisor.hpp). It
  /// communicates (the UAVs broadcast their predicted positions), so it is off unless a scenario
  /// says so; the summary reports "communication": true when it is on. Full flight only.
  bool collision_avoidance = false;
};

/// Start of the swarm: explicit positions, or a random region with a minimum spacing.
struct StartSpec {
  std::vector<Vec3> positions_W;         ///< Start positions, m: explicit, or placed in the region at load.
  Vec3 region_center_W{0, 0, 5};         ///< Centre of the ellipsoidal start region, m.
  Vec3 region_radii_m{5, 5, 1};          ///< Semi-axes of the region, m (>= 0).
  double min_spacing_m = 2.5;            ///< Minimum distance between start positions, m (> 0).
  double yaw_rad = 0.0;                  ///< Initial heading of every UAV, rad.
};

struct SwarmSpec {
  int count = 1;                         ///< Number of UAVs (>= 1).
  StartSpec start;
  std::vector<Vec3> goals_W;             ///< Goal sequence shared by every UAV, m.
  double goal_radius_m = 0.0;            ///< Per-UAV goal radius, m; set from the swarm size when 0.
  double body_radius_m = 0.4;            ///< Radius of one UAV's body for collisions, m (> 0).
  agent::AgentConfig agent;              ///< Onboard software, by stage (scenario_yaml.cpp: resolve_agent_config).
};

struct OutputSpec {
  double metrics_rate_hz = 10.0;         ///< Rate of metrics.csv rows, Hz (> 0).
  double connectivity_rate_hz = 1.0;     ///< Rate of the costly metrics (union, connectivity), Hz (> 0).
  double trajectory_rate_hz = 10.0;      ///< Rate of trajectories.csv and neighbors.csv rows, Hz (> 0).
  double camera_rate_hz = 2.0;           ///< Rate of uv.csv samples (UVDAR levels), Hz (>= 0; 0: no uv.csv).
  double lattice_spacing_m = 0.0;        ///< d of the deviation energy; 0: the model's pair equilibrium.
};

struct Scenario {
  std::string name;                 ///< Scenario name (for summaries).
  std::string file;                 ///< File it came from.
  double duration_s = 60.0;         ///< Simulated time, s (> 0).
  double dt_s = 0.01;               ///< Base tick (dynamics, control), s (> 0).
  std::uint64_t seed = 1;           ///< Seed of every random stream.
  world::World world;               ///< Obstacles (explicit plus generated forest).
  int forest_requested = 0;         ///< Trunks the forest generator was asked for (0: no forest).
  SwarmSpec swarm;
  NeighborPerception neighbors;
  ObstaclePerception obstacles;
  FlightParams flight;
  OutputSpec output;
  FaultSpec faults;                 ///< Injected sensor and motor faults (none unless the file's `faults:` sets them).
  std::vector<std::string> warnings;  ///< Settings that were accepted but have no effect (printed by the CLI).
};

/// The start region cannot hold the swarm at its spacing: an InputError that depends on the drawn
/// values of a scenario family, so a campaign draws again (sim/family.hpp).
class PlacementError : public world::InputError {
 public:
  using world::InputError::InputError;
};

/// Loads and validates a scenario: `overrides` are "dotted.key=value" strings applied before
/// validation; `seed` (if given) replaces the file's. Generates the forest and places the start
/// positions (deterministic from the seed). Throws world::InputError naming the place.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides,
                       std::optional<std::uint64_t> seed = std::nullopt);

/// The same from a YAML tree already in memory (overrides applied); `source` names the file its
/// nodes' marks point into. A scenario family builds its draws this way (sim/family.hpp).
Scenario load_scenario(const YAML::Node& root, std::shared_ptr<const world::YamlSource> source,
                       std::optional<std::uint64_t> seed = std::nullopt);

}  // namespace uvswarm::sim
