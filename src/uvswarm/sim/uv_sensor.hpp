// The UV cameras of every UAV, synthesized from the truth (the `uvdar-points` and `uvdar` levels).
//
// Per agent, every camera frame (the cameras of one UAV are triggered together, at fps, with a
// random trigger offset per UAV) and per other UAV within `max_range_m`:
//   for every LED of the target's layout (placed with both bodies' full attitudes when UvTruth::R_HB
//   is given, a body-fixed rig; level at their headings otherwise): position and axis in W at the frame time (positions are
//   extrapolated from the tick with the velocity); the LED shines toward the camera when the camera
//   is inside its cone (relative intensity cos^m); its blink state is the on-fraction of the
//   target's code during the exposure (the target's LED clock has its own random offset); the line
//   of sight must clear every obstacle (cylinders, walls) and every other UAV's body sphere; the
//   LEDs of one arm end are one blob (energies add); the blob must project inside the image.
//   The observer's own LEDs are drawn too (they fall inside its own-body mask).
//   The sun, when the scenario has one, is a saturated disk where its direction projects, and
//   `reflections` small steady blobs at fixed directions below the horizon.
// `uvdar`: the blobs are rendered (renderer.hpp) into the agent's frame buffers and the agent gets
// views of them. `uvdar-points`: the blob centres with Gaussian pixel noise, kept when their peak
// reaches the detector threshold, minus those within the detector's sun radius of a sun disk, plus
// the small reflections as points; no image.
// A camera frame is lost with probability frame_drop (the agent gets nothing for it).
// Faults (sim/faults.hpp): a dark camera's frame in its window is delivered without light (uvdar:
// the renderer's frame of no light, drawn once per camera; uvdar-points: no points), and its blobs
// are cleared; with uvdar_latency a frame taken in the window waits in a per-camera queue and is
// delivered delay_s later with its own time (uvdar: rendered at delivery from the blobs it was taken
// with), in order: a frame taken after the window waits behind them, one frame per camera per tick.
// A dark camera draws the same random numbers as without the fault, so the other cameras' frames are
// those of the run without it; so do held uvdar-points frames (their points are drawn when taken),
// while a held uvdar frame draws its render noise when it is delivered.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "uvswarm/agent/sensor_frame.hpp"
#include "uvswarm/sim/grid.hpp"
#include "uvswarm/sim/perception.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"
#include "uvswarm/uvdar/led_layout.hpp"
#include "uvswarm/uvdar/renderer.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::sim {

/// What the sensor needs to know of the truth at the current tick.
struct UvTruth {
  double t_s = 0.0;
  const std::vector<Vec3>* p_W = nullptr;
  const std::vector<Vec3>* v_W = nullptr;
  const std::vector<double>* yaw_rad = nullptr;
  /// Tilts R_HB (R_WB = Rz(yaw) R_HB): cameras and LEDs are body-fixed. Null: every body level.
  const std::vector<Mat3>* R_HB = nullptr;
};

class UvSensorSim {
 public:
  /// `obstacles` must outlive this object; built with a range >= uvdar.max_range_m.
  UvSensorSim(const Scenario& sc, const ObstacleIndex& obstacles);

  /// The frames agent `observer` took since the previous tick, written into frame.uv (one slot per
  /// camera; `fresh` set for each delivered frame). `grid` holds every UAV, cell >= max_range_m.
  /// Thread-safe for distinct observers.
  void sense(int observer, const UvTruth& truth, const UniformGrid& grid, agent::SensorFrame& frame);

  /// Where the `uvdar` level renders: into buffers of each agent (the default: frame.uv's views stay
  /// valid until that agent's next frame), or, with false, into scratch buffers of the calling
  /// thread, valid until the thread renders its next frame: far less memory to stream through, for
  /// a caller that consumes each agent's frames before it senses the next agent.
  void keep_images(bool keep) { keep_images_ = keep; }
  bool keeps_images() const { return keep_images_; }

  int cameras() const { return static_cast<int>(mounts_.size()); }
  /// The ID (code index) agent i blinks.
  int id_of(int agent) const { return agent % book_.size(); }
  const uvdar::Codebook& codebook() const { return book_; }
  const uvdar::LedLayout& layout() const { return layout_; }
  const std::vector<uvdar::CameraMount>& mounts() const { return mounts_; }
  const uvdar::RenderParams& render_params() const { return renderer_.params(); }

  /// The blobs of the latest frame of (observer, camera): for figures and tests.
  const std::vector<uvdar::Blob>& last_blobs(int observer, int camera) const {
    return agents_[static_cast<std::size_t>(observer)].blobs[static_cast<std::size_t>(camera)];
  }
  /// Where each of last_blobs came from: (UAV index, marker point index of its layout).
  const std::vector<std::pair<int, int>>& last_blob_sources(int observer, int camera) const {
    return agents_[static_cast<std::size_t>(observer)].sources[static_cast<std::size_t>(camera)];
  }
  /// The disks (sun, reflections) of the latest frame of (observer, camera).
  const std::vector<uvdar::Disk>& last_disks(int observer, int camera) const {
    return agents_[static_cast<std::size_t>(observer)].disks[static_cast<std::size_t>(camera)];
  }
  /// Camera frames taken, lost (frame_drop), with the sun in view, taken dark (faults.camera_dark)
  /// and taken in the latency window (faults.uvdar_latency), summed over agents and cameras.
  struct Counts { long frames = 0, lost = 0, with_sun = 0, darkened = 0, delayed = 0; };
  Counts counts() const {
    Counts c;
    for (const auto& a : agents_) {
      c.frames += a.counts.frames;
      c.lost += a.counts.lost;
      c.with_sun += a.counts.with_sun;
      c.darkened += a.counts.darkened;
      c.delayed += a.counts.delayed;
    }
    return c;
  }
  /// The own-body mask of camera c (255 = free).
  const std::vector<std::uint8_t>& mask(int camera) const { return masks_[static_cast<std::size_t>(camera)]; }

 private:
  // A camera frame held back by faults.uvdar_latency.
  struct DelayedFrame {
    double t_s = 0.0;          // Mid-exposure time, s.
    double deliver_t_s = 0.0;  // Due at the first tick at or after this, s.
    bool lost = false;         // frame_drop: it never arrives (its slot stays not fresh).
    bool dark = false;         // faults.camera_dark.
    std::vector<uvdar::Point> points;  // uvdar-points.
    std::vector<uvdar::Blob> blobs;    // uvdar: rendered at delivery.
    std::vector<uvdar::Disk> disks;
  };
  // Frames in flight of one camera, oldest first: a ring of fixed capacity (no allocation once warm).
  struct DelayQueue {
    std::vector<DelayedFrame> slots;
    std::size_t head = 0, size = 0;
    bool empty() const { return size == 0; }
    DelayedFrame& front() { return slots[head]; }
    DelayedFrame& back() { return slots[(head + size - 1) % slots.size()]; }
    DelayedFrame& push();
    void pop() {
      head = (head + 1) % slots.size();
      --size;
    }
  };

  struct AgentState {
    double led_phase_s = 0.0;     // LED clock offset.
    double trigger_phase_s = 0.0; // Camera trigger offset.
    long next_frame = 0;          // Index of the next camera frame.
    world::Rng rng;
    std::vector<std::vector<uvdar::Blob>> blobs;        // Per camera, scratch.
    std::vector<std::vector<uvdar::Disk>> disks;        // Per camera, scratch.
    std::vector<std::vector<std::pair<int, int>>> sources;  // Per camera: (UAV, marker) of each blob.
    std::vector<uvdar::FrameBuffer> images;             // Per camera (uvdar level, keep_images).
    std::vector<int> near;                              // Scratch: UAVs near the observer.
    Counts counts;
    std::vector<DelayQueue> delayed;                    // Per camera (faults.uvdar_latency only).
  };

  static uvdar::FrameBuffer& scratch_frame(std::size_t camera);
  void blobs_for_camera(int observer, int camera, double t_frame, const UvTruth& truth, AgentState& a);
  void take_frames(int observer, const UvTruth& truth, const UniformGrid& grid, agent::SensorFrame& frame, AgentState& a);
  void deliver_delayed(double t_s, agent::SensorFrame& frame, AgentState& a);
  uvdar::ImageView dark_view(std::size_t camera) const { return renderer_.view(dark_images_[camera]); }
  bool occluded(const Vec3& from_W, const Vec3& to_W, int observer, int target, const UvTruth& truth,
                double t_frame, const AgentState& a) const;

  const Scenario& sc_;
  const ObstacleIndex& obstacles_;
  UvdarSettings cfg_;
  uvdar::Codebook book_;
  uvdar::LedLayout layout_;
  std::vector<Vec3> marker_points_B_;
  std::vector<std::vector<int>> leds_at_;
  uvdar::OcamModel camera_;
  std::vector<uvdar::CameraMount> mounts_;
  std::vector<std::vector<std::uint8_t>> masks_;  // Own-body mask per camera (same airframe for all).
  uvdar::Renderer renderer_;
  uvdar::DetectorParams detector_;
  std::vector<Vec3> reflections_W_;               // Unit directions of the sun's reflections.
  std::vector<AgentState> agents_;
  bool keep_images_ = true;
  std::optional<CameraDarkFault> dark_;           // faults.camera_dark.
  std::optional<UvdarLatencyFault> latency_;      // faults.uvdar_latency.
  std::vector<std::vector<std::uint8_t>> dark_images_;  // uvdar level with dark_: per camera, no light.
};

}  // namespace uvswarm::sim
