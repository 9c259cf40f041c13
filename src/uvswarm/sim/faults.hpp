// Injected faults: the scenario's `faults:` map (docs/scenarios.md, "faults"). Each one is applied
// on the simulator's side, where it synthesizes a UAV's sensors from the truth or moves its body
// (docs/ARCHITECTURE.md §4, "Faults"); the onboard software is never told, it sees only its
// sensors' samples. A fault that is not set changes nothing: without the map a run is bit for bit
// the run without faults.
#pragma once

#include <limits>
#include <optional>
#include <string>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::sim {

/// Simulated time [start_s, start_s + duration_s). Sample times within 1e-9 s of a bound count as
/// on it (tick times are multiples of dt, not exact decimals).
struct FaultWindow {
  double start_s = 0.0;                                          ///< First instant, s (>= 0).
  double duration_s = std::numeric_limits<double>::infinity();  ///< Length, s (>= 0; inf: to the end of the run).
  bool contains(double t_s) const { return t_s + 1e-9 >= start_s && t_s + 1e-9 < start_s + duration_s; }
};

/// True from t_s on (with the window's 1e-9 s).
inline bool fault_active_from(double from_s, double t_s) { return t_s + 1e-9 >= from_s; }

/// faults.gnss_outage: no GNSS fix reaches any UAV in the window (the receiver's bias walk and noise go on).
struct GnssOutageFault {
  FaultWindow window;
};

/// faults.gnss_jump: every UAV's GNSS fixes from t_s on are shifted by offset_W.
struct GnssJumpFault {
  double t_s = 0.0;                       ///< From this fix time on, s (>= 0).
  geometry::Vec3 offset_W = geometry::Vec3::Zero();  ///< Added to each fix, in W, m.
};

/// faults.imu_bias: constant biases added to every UAV's IMU samples from t_s on.
struct ImuBiasFault {
  double t_s = 0.0;         ///< From this sample time on, s (>= 0).
  double accel_mps2 = 0.0;  ///< Added to the accelerometer's x_B component, m/s².
  double gyro_radps = 0.0;  ///< Added to the gyroscope's z_B component (yaw rate), rad/s.
};

/// faults.camera_dark: one UV camera (or all) of every UAV delivers frames with no light in the window.
struct CameraDarkFault {
  std::string camera = "all";  ///< A camera of the rig (uvdar/camera_rig.hpp) or "all".
  int camera_index = -1;       ///< Its index in the rig, resolved at load (-1: all).
  FaultWindow window;          ///< Of the frames' mid-exposure times.
  bool covers(int camera_idx) const { return camera_index < 0 || camera_index == camera_idx; }
};

enum class LaserFaultMode {
  kNone,     ///< Every beam +inf: the driver reports no return (REP 117).
  kGarbage,  ///< Every beam NaN: the scan of perception.obstacles.lidar.garbage.
};
std::string to_string(LaserFaultMode m);

/// faults.laser: every UAV's laser scans are replaced in the window.
struct LaserFault {
  FaultWindow window;                         ///< Of the scans' times.
  LaserFaultMode mode = LaserFaultMode::kNone;
};

/// faults.uvdar_latency: the UV camera frames (or points) taken in the window reach the agent
/// delay_s late, with their own timestamps, in order (a frame after the window waits behind them).
struct UvdarLatencyFault {
  FaultWindow window;    ///< Of the frames' mid-exposure times.
  double delay_s = 0.0;  ///< Extra delay, s (> 0).
};

/// faults.motor: from t_s on, motor 0 of UAV `agent` gives thrust_fraction of the thrust k_f rpm²
/// its speed would give (its reaction torque likewise).
struct MotorFault {
  int agent = 0;                 ///< UAV index, [0, swarm.count).
  double t_s = 0.0;              ///< From the tick starting at this time on, s (>= 0).
  double thrust_fraction = 1.0;  ///< [0, 1].
  static constexpr int kMotor = 0;  ///< The motor that fails (airframe order, airframe.hpp).
};

/// Every configured fault (unset: not injected).
struct FaultSpec {
  std::optional<GnssOutageFault> gnss_outage;
  std::optional<GnssJumpFault> gnss_jump;
  std::optional<ImuBiasFault> imu_bias;
  std::optional<CameraDarkFault> camera_dark;
  std::optional<LaserFault> laser;
  std::optional<UvdarLatencyFault> uvdar_latency;
  std::optional<MotorFault> motor;

  bool any() const {
    return gnss_outage || gnss_jump || imu_bias || camera_dark || laser || uvdar_latency || motor;
  }
};

/// What was injected over a run, summed over the UAVs (summary.json "faults").
struct FaultCounts {
  long gnss_fixes_withheld = 0;   ///< gnss_outage: fixes that did not reach their UAV.
  long gnss_fixes_offset = 0;     ///< gnss_jump: fixes delivered shifted.
  long imu_samples_biased = 0;    ///< imu_bias: IMU samples delivered with the biases.
  long uv_frames_darkened = 0;    ///< camera_dark: camera frames taken dark (lost ones too).
  long uv_frames_delayed = 0;     ///< uvdar_latency: camera frames taken in the window (lost ones too).
  long laser_scans_replaced = 0;  ///< laser: scans replaced.
  long motor_ticks_degraded = 0;  ///< motor: base ticks the UAV flew with the degraded motor.
};

}  // namespace uvswarm::sim
