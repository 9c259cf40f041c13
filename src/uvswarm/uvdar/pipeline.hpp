// The onboard UVDAR pipeline of one UAV: its UV cameras' frames (or detected points) in, relative
// fixes of its neighbors out. Runs unchanged on real frames (agent/ composes it; no truth here).
//
//   per camera, per frame:  detection (detector.hpp; images only) -> blink decoding (decoder.hpp)
//   at the output rate:     per camera, the decoded markers of each ID that were seen within the
//                           last `recent_frames` frames, split into clusters > cluster_split_px
//                           apart (the biggest is kept) -> ranging (ranging.hpp) -> fusion of the
//                           cameras' fixes of one ID (information-weighted) -> one fix per neighbor
//
// The caller (agent::Onboard) turns fixes into tracks with NeighborFilter, using its own state.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"
#include "uvswarm/uvdar/decoder.hpp"
#include "uvswarm/uvdar/detector.hpp"
#include "uvswarm/uvdar/led_layout.hpp"
#include "uvswarm/uvdar/ranging.hpp"

namespace uvswarm::uvdar {

struct PipelineConfig {
  Codebook codebook = binary_codebook();
  LedLayout layout = quadrotor_layout();            ///< The neighbors' layout.
  OcamModel camera = default_camera();               ///< Every camera's calibration.
  std::vector<CameraMount> mounts = default_camera_mounts();
  AirframeShape own_airframe;                        ///< For the own-body masks.
  DetectorParams detector;
  DecoderParams decoder;
  RangingParams ranging;
  int own_id = -1;               ///< This UAV's own code (its reflections are not neighbors); -1: none.
  int recent_frames = 2;         ///< Markers seen within this many frames take part in ranging.
  double cluster_split_px = 300.0;  ///< Markers of one ID further apart are different clusters, px (a UAV 1 m away spans ~120 px).
};

/// One neighbor's fix at the output rate.
struct NeighborFix {
  int id = -1;
  RelativeFix fix;     ///< In the observer's body frame.
  double t_s = 0.0;    ///< Time of the newest frame used, s.
  int cameras = 0;     ///< Cameras that contributed.
};

/// Time spent per stage (for uvdar-eval and benchmarks), microseconds, summed.
struct PipelineTimings {
  double detection_us = 0.0;
  double decoding_us = 0.0;
  double ranging_us = 0.0;
  long frames = 0;
};

class Pipeline {
 public:
  explicit Pipeline(PipelineConfig config);

  int cameras() const { return static_cast<int>(config_.mounts.size()); }

  /// One camera frame as an image: detection with the camera's own-body mask, then decoding.
  void push_image(int camera, double t_s, const ImageView& image);
  /// One camera frame as detected points (the uvdar-points level, or points from elsewhere).
  /// Frames must come at the codebook's bit rate; a gap in t_s counts as lost frames.
  void push_points(int camera, double t_s, const std::vector<Point>& points);

  /// Ranging and fusion of the current decoded markers; the result stays valid until the next call.
  const std::vector<NeighborFix>& measure() { return measure(Mat3::Identity()); }
  /// The same for an observer tilted by R_HB (Ranger::estimate): the targets are taken upright in H.
  const std::vector<NeighborFix>& measure(const Mat3& R_HB);

  /// Points detected in the latest image of `camera` (for figures and tests).
  const std::vector<Point>& last_points(int camera) const { return cams_[static_cast<std::size_t>(camera)].points; }
  const BlinkDecoder& decoder(int camera) const { return cams_[static_cast<std::size_t>(camera)].decoder; }
  const Ranger& ranger(int camera) const { return cams_[static_cast<std::size_t>(camera)].ranger; }
  const std::vector<std::uint8_t>& mask(int camera) const { return cams_[static_cast<std::size_t>(camera)].mask; }
  const PipelineConfig& config() const { return config_; }

  /// Measure time per stage (off by default: a clock read costs ~20 ns per call).
  void enable_timing(bool on) { timing_ = on; }
  const PipelineTimings& timings() const { return timings_; }

 private:
  struct Camera {
    Detector detector;
    BlinkDecoder decoder;
    Ranger ranger;
    std::vector<std::uint8_t> mask;
    std::vector<Point> points;
    double t_s = -1.0;
  };
  PipelineConfig config_;
  std::vector<Camera> cams_;
  std::vector<NeighborFix> fixes_;
  // Scratch for measure().
  std::vector<int> ids_;
  std::vector<MarkerPixel> markers_;
  std::vector<RelativeFix> per_camera_;
  bool timing_ = false;
  PipelineTimings timings_;
};

}  // namespace uvswarm::uvdar
