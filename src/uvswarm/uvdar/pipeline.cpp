#include "uvswarm/uvdar/pipeline.hpp"

#include <algorithm>
#include <cmath>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::uvdar {

namespace {
using Clock = std::chrono::steady_clock;
double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}
}  // namespace

Pipeline::Pipeline(PipelineConfig config) : config_(std::move(config)) {
  UVSWARM_CHECK(!config_.mounts.empty(), "at least one camera");
  cams_.reserve(config_.mounts.size());
  for (const auto& mount : config_.mounts) {
    cams_.push_back(Camera{Detector(config_.detector), BlinkDecoder(config_.codebook, config_.decoder),
                           Ranger(config_.camera, mount, config_.layout, config_.ranging),
                           own_body_mask(config_.camera, mount, config_.own_airframe), {}, -1.0});
    cams_.back().points.reserve(128);
  }
  fixes_.reserve(64);
  ids_.reserve(64);
  markers_.reserve(32);
  per_camera_.reserve(config_.mounts.size());
}

void Pipeline::push_image(int camera, double t_s, const ImageView& image) {
  Camera& c = cams_.at(static_cast<std::size_t>(camera));
  const auto t0 = timing_ ? Clock::now() : Clock::time_point{};
  const ImageView mask{c.mask.data(), config_.camera.width_px, config_.camera.height_px, config_.camera.width_px};
  const bool mask_fits = image.width_px == mask.width_px && image.height_px == mask.height_px;
  c.detector.detect_into(image, mask_fits ? &mask : nullptr, c.points);
  if (timing_) timings_.detection_us += us_since(t0);
  push_points(camera, t_s, c.points);
}

void Pipeline::push_points(int camera, double t_s, const std::vector<Point>& points) {
  Camera& c = cams_.at(static_cast<std::size_t>(camera));
  const auto t0 = timing_ ? Clock::now() : Clock::time_point{};
  // Frames lost on the way (a gap in the timestamps) keep their place in the blink histories.
  if (c.t_s >= 0.0) {
    const double period = 1.0 / config_.codebook.bit_rate_hz;
    const long lost = std::lround((t_s - c.t_s) / period) - 1;
    for (long k = 0; k < std::min(lost, 64L); ++k) c.decoder.push_lost_frame();
  }
  c.decoder.push(points);
  c.t_s = t_s;
  if (timing_) {
    timings_.decoding_us += us_since(t0);
    ++timings_.frames;
  }
}

const std::vector<NeighborFix>& Pipeline::measure(const Mat3& R_HB) {
  const auto t0 = timing_ ? Clock::now() : Clock::time_point{};
  fixes_.clear();
  ids_.clear();
  for (const Camera& c : cams_)
    for (const MarkerTrack& t : c.decoder.tracks())
      if (t.id >= 0 && t.id != config_.own_id && t.misses < config_.recent_frames &&
          std::find(ids_.begin(), ids_.end(), t.id) == ids_.end())
        ids_.push_back(t.id);
  std::sort(ids_.begin(), ids_.end());
  for (int id : ids_) {
    per_camera_.clear();
    double newest = -1.0;
    int cameras = 0;
    for (const Camera& c : cams_) {
      // The markers of this ID; with several clusters, the one with the most markers (then the first).
      markers_.clear();
      const auto& tracks = c.decoder.tracks();
      int best_seed = -1, best_count = 0;
      for (std::size_t s = 0; s < tracks.size(); ++s) {
        const MarkerTrack& a = tracks[s];
        if (a.id != id || a.misses >= config_.recent_frames) continue;
        int count = 0;
        for (const MarkerTrack& b : tracks)
          if (b.id == id && b.misses < config_.recent_frames &&
              std::hypot(a.x_px - b.x_px, a.y_px - b.y_px) <= config_.cluster_split_px)
            ++count;
        if (count > best_count) {
          best_count = count;
          best_seed = static_cast<int>(s);
        }
      }
      if (best_seed < 0) continue;
      const MarkerTrack& seed = tracks[static_cast<std::size_t>(best_seed)];
      for (const MarkerTrack& b : tracks)
        if (b.id == id && b.misses < config_.recent_frames &&
            std::hypot(seed.x_px - b.x_px, seed.y_px - b.y_px) <= config_.cluster_split_px)
          markers_.push_back({b.x_px, b.y_px});
      RelativeFix f;
      if (c.ranger.estimate(markers_, R_HB, f)) {
        per_camera_.push_back(f);
        newest = std::max(newest, c.t_s);
        ++cameras;
      }
    }
    if (per_camera_.empty()) continue;
    fixes_.push_back({id, fuse(per_camera_), newest, cameras});
  }
  if (timing_) timings_.ranging_us += us_since(t0);
  return fixes_;
}

}  // namespace uvswarm::uvdar
