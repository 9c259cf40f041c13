// What one UAV's onboard software receives: its own sensors' samples, nothing else
// (DESIGN §2: no communication). The simulator fills one per agent per tick; on a real UAV
// the ROS adapters do. Containers keep their capacity between ticks: no allocation in the loop.
#pragma once

#include <array>
#include <vector>

#include "uvswarm/flight/airframe.hpp"  // MotorVector
#include "uvswarm/flight/sensors.hpp"
#include "uvswarm/geometry/types.hpp"
#include "uvswarm/lidar/scan.hpp"
#include "uvswarm/uvdar/detector.hpp"

namespace uvswarm::agent {

using geometry::Vec3;

/// The UAV's own state as its self-localization estimates it (at the kinematic flight level:
/// an ideal odometry; at the full level: the GNSS/IMU estimator's output).
struct OwnState {
  Vec3 p_W = Vec3::Zero();   ///< Position in the world (odometry) frame, m.
  Vec3 v_W = Vec3::Zero();   ///< Velocity in W, m/s.
  double yaw_rad = 0.0;      ///< Heading: rotation of H about W's z, rad.
  /// Tilt: the attitude of the body B in H (R_WB = Rz(yaw) R_HB; from the AHRS at the full flight
  /// level, identity at the kinematic level, which flies level). Body-fixed sensors (the UV
  /// cameras, the laser) measure in B; this takes their measurements to H.
  geometry::Mat3 R_HB = geometry::Mat3::Identity();
};

/// One neighbor detection from direct localization (ideal, noisy or UVDAR).
struct NeighborDetection {
  int id = -1;                ///< Identity decoded from the neighbor's blinking (>= 0).
  Vec3 p_H = Vec3::Zero();    ///< Neighbor's position relative to the observer, in the observer's H at t_s, m.
  double t_s = 0.0;           ///< Time the measurement was taken (before any latency), s.
};

/// A circular obstacle cross-section at the observer's altitude.
struct ObstacleCircle {
  Vec3 c_H = Vec3::Zero();   ///< Centre relative to the observer, in H (z = 0: same altitude), m.
  double radius_m = 0.0;     ///< Radius, m.
};

/// A line obstacle (a wall's face) as seen in the horizontal plane.
struct ObstacleLine {
  Vec3 n_H = Vec3::UnitX();         ///< Unit normal in H, pointing from the line toward the observer.
  Vec3 p_nearest_H = Vec3::Zero();  ///< Observed point nearest to the observer, in H, m (eq. (13)).
};

/// One UV camera frame (the uvdar and uvdar-points levels). On a real UAV the camera driver fills it.
struct UvFrame {
  bool fresh = false;                 ///< A new frame of this camera arrived this tick.
  double t_s = 0.0;                   ///< Mid-exposure time, s.
  uvdar::ImageView image;             ///< uvdar level: the 8-bit frame (data owned by the sender; null otherwise).
  std::vector<uvdar::Point> points;   ///< uvdar-points level: detected marker centroids (no image).
};

/// The radio of the optional collision-avoidance supervisor (REFERENCE §3; the scenario's
/// `flight.collision_avoidance`, off by default): a UAV's predicted positions, broadcast at 2 Hz.
/// It is the only communication in uvswarm and exists only when a scenario asks for it (the summary
/// then says `"communication": true`); otherwise SensorFrame::radio stays empty.
struct PredictionMessage {
  static constexpr int kPoints = 40;
  static constexpr double kStep_s = 0.2;
  int sender = -1;                   ///< The sender's priority: the one with the larger number yields.
  double t_s = 0.0;                  ///< Sent at, s; point k is predicted for t_s + (k + 1) kStep_s.
  std::array<Vec3, kPoints> p_W{};   ///< Predicted positions in the shared (GNSS) frame W, m.
};

/// Everything one agent's sensors delivered at time t_s.
struct SensorFrame {
  double t_s = 0.0;                          ///< Time of this frame, s.
  OwnState own;                              ///< Self-localization sample at t_s.
  bool neighbors_updated = false;            ///< A new direct-localization output arrived this tick.
  std::vector<NeighborDetection> neighbors;  ///< That output (valid when neighbors_updated).
  bool obstacles_updated = false;            ///< A new obstacle-perception output arrived this tick.
  std::vector<ObstacleCircle> circles;       ///< Circles (valid when obstacles_updated).
  std::vector<ObstacleLine> lines;           ///< Lines (valid when obstacles_updated).
  std::vector<UvFrame> uv;                   ///< One slot per UV camera (empty without UVDAR).
  lidar::LaserScan scan;                     ///< The 2D laser's latest revolution (the lidar level; fresh when new).
  /// The flight controller's own sensors (the full flight level: IMU, AHRS every tick, GNSS at 10 Hz,
  /// range finder). At that level `own` is not filled: the onboard estimator makes the own state.
  flight::FlightSensors flight;
  /// The supervisor's radio: messages received this tick (empty unless the scenario enables it).
  std::vector<PredictionMessage> radio;

  void clear_outputs() {
    radio.clear();
    neighbors_updated = obstacles_updated = false;
    neighbors.clear();
    circles.clear();
    lines.clear();
    for (auto& f : uv) f.fresh = false;
    scan.fresh = false;
  }
};

/// What the onboard software asks of its flight stack.
struct Command {
  Vec3 v_ref_W = Vec3::Zero();  ///< Desired velocity (the swarming velocity v_i in W), m/s.
  Vec3 p_ref_W = Vec3::Zero();  ///< Position reference r_k = r_{k-1} + r_d (figure 5), in W, m.
  double yaw_ref_rad = 0.0;     ///< Desired heading, rad.
  flight::MotorVector throttle; ///< Motor commands in [0, 1], one per motor (the full flight level; empty otherwise).
};

}  // namespace uvswarm::agent
