// Benchmarks of the UVDAR pipeline: detection in one frame, blink decoding per frame, ranging per
// target; each parameterised by the number of markers (or targets): 2, 10, 60.
// DESIGN §4 budgets: detection <= 2.5x BM_PlainRead of the same frame; decoding <= 20 us per frame
// for 10 markers. Every setup is seeded (identical inputs run to run).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/uvdar/camera_rig.hpp"
#include "uvswarm/uvdar/decoder.hpp"
#include "uvswarm/uvdar/detector.hpp"
#include "uvswarm/uvdar/led_layout.hpp"
#include "uvswarm/uvdar/ranging.hpp"
#include "uvswarm/uvdar/renderer.hpp"
#include "uvswarm/world/random.hpp"

namespace {

namespace uvdar = uvswarm::uvdar;
namespace world = uvswarm::world;
using uvswarm::geometry::Vec3;

// One rendered 752x480 frame with n LED blobs at random positions (>= 8 px apart, >= 10 px from the
// border), energies of on-axis LEDs at random distances in [2, 12] m, always on.
struct DetectionFrame {
  uvdar::RenderParams params;
  std::vector<uvdar::Blob> blobs;
  std::vector<std::uint8_t> pixels;
  uvdar::ImageView view() const { return {pixels.data(), params.width_px, params.height_px, params.width_px}; }
};

DetectionFrame make_detection_frame(int n) {
  DetectionFrame f;
  f.params = uvdar::default_render_params();
  const double w = f.params.width_px, h = f.params.height_px;
  constexpr double kBorder = 10.0, kSpacing = 8.0;
  world::Rng place(1, static_cast<std::uint64_t>(n), 101);
  while (static_cast<int>(f.blobs.size()) < n) {
    const double x = kBorder + place.uniform() * (w - 1.0 - 2.0 * kBorder);
    const double y = kBorder + place.uniform() * (h - 1.0 - 2.0 * kBorder);
    const bool clear = std::all_of(f.blobs.begin(), f.blobs.end(), [&](const uvdar::Blob& b) {
      return std::hypot(b.x_px - x, b.y_px - y) >= kSpacing;
    });
    if (!clear) continue;
    const double d = 2.0 + 10.0 * place.uniform();
    f.blobs.push_back({x, y, uvdar::led_energy_dn(f.params, d, 1.0, 1.0)});
  }
  world::Rng pool(1, 0, world::kStreamUvdarPool);
  const uvdar::Renderer renderer(f.params, pool);
  world::Rng noise(1, 0, world::kStreamUvdarImage);
  renderer.render(f.blobs, {}, nullptr, noise, f.pixels);
  return f;
}

// Blobs with a detected point within 1.5 px.
int found_blobs(const std::vector<uvdar::Blob>& blobs, const std::vector<uvdar::Point>& points) {
  int found = 0;
  for (const auto& b : blobs) {
    found += std::any_of(points.begin(), points.end(), [&](const uvdar::Point& p) {
      return std::hypot(p.x_px - b.x_px, p.y_px - b.y_px) <= 1.5;
    });
  }
  return found;
}

void BM_UvdarDetection(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const DetectionFrame frame = make_detection_frame(n);
  const uvdar::ImageView view = frame.view();
  uvdar::Detector detector;
  const int found = found_blobs(frame.blobs, detector.detect(view));  // Also the warm-up.
  if (10 * found < 9 * n) {
    state.SkipWithError("the detector finds fewer than 90 % of the markers");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(view));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(frame.pixels.size()));
  state.counters["markers"] = n;
  state.counters["found"] = found;
}
BENCHMARK(BM_UvdarDetection)->Arg(2)->Arg(10)->Arg(60)->Unit(benchmark::kMicrosecond);

// The reference of the detection budget: one pass over the same frame (10 markers) computing its
// largest byte, block by block (256 bytes: the inner loop vectorises, and one reduction per block
// is cheap next to the loads; 64-byte blocks read at about half the speed).
void BM_PlainRead(benchmark::State& state) {
  const DetectionFrame frame = make_detection_frame(10);
  const std::uint8_t* data = frame.pixels.data();
  const std::size_t size = frame.pixels.size();
  for (auto _ : state) {
    benchmark::DoNotOptimize(data);
    std::uint8_t max = 0;
    std::size_t i = 0;
    for (; i + 256 <= size; i += 256) {
      std::uint8_t block = 0;
      for (std::size_t k = 0; k < 256; ++k) block = std::max(block, data[i + k]);
      max = std::max(max, block);
    }
    for (; i < size; ++i) max = std::max(max, data[i]);
    benchmark::DoNotOptimize(max);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(size));
}
BENCHMARK(BM_PlainRead)->Unit(benchmark::kMicrosecond);

// Decoding: n markers, each blinking code k % 15 of the binary codebook at a random phase (a point
// in frame f iff book.bit(code, f + phase)), moving at 3 px/frame. Each marker runs around a circle
// of 200 frames (radius 3 * 200 / 2 pi = 95.5 px, from a random start angle: a random initial
// direction; it turns by 1.8 deg per frame), so that the 600 precomputed frames (= 3 laps and
// 40 code periods) repeat seamlessly: pushing frame i % 600 forever is one continuous scene.
void BM_UvdarDecoding(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  constexpr int kFrames = 600, kLap = 200;
  constexpr double kSpeed = 3.0;  // px/frame
  const double radius = kSpeed * kLap / (2.0 * std::numbers::pi);
  const uvdar::Codebook book = uvdar::binary_codebook();
  const auto params = uvdar::default_render_params();

  struct Marker { double cx, cy, angle0; int code; int phase; };
  std::vector<Marker> markers(static_cast<std::size_t>(n));
  world::Rng rng(1, static_cast<std::uint64_t>(n), 102);
  const double margin = radius + 10.0;
  for (int k = 0; k < n; ++k) {
    auto& m = markers[static_cast<std::size_t>(k)];
    m.cx = margin + rng.uniform() * (params.width_px - 1.0 - 2.0 * margin);
    m.cy = margin + rng.uniform() * (params.height_px - 1.0 - 2.0 * margin);
    m.angle0 = 2.0 * std::numbers::pi * rng.uniform();
    m.code = k % book.size();
    m.phase = static_cast<int>(rng.next() % static_cast<std::uint64_t>(book.codes[static_cast<std::size_t>(m.code)].size()));
  }
  std::vector<std::vector<uvdar::Point>> frames(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    const double a = 2.0 * std::numbers::pi * f / kLap;
    for (const auto& m : markers) {
      if (!book.bit(m.code, f + m.phase)) continue;
      uvdar::Point p;
      p.x_px = m.cx + radius * std::cos(m.angle0 + a);
      p.y_px = m.cy + radius * std::sin(m.angle0 + a);
      p.peak = 200;
      p.sum = 300.0;
      frames[static_cast<std::size_t>(f)].push_back(p);
    }
  }

  uvdar::BlinkDecoder decoder(book);
  std::size_t i = 0;
  for (; i < 100; ++i) decoder.push(frames[i % kFrames]);  // Warm-up: tracks established, IDs decoded.
  for (auto _ : state) {
    decoder.push(frames[i % kFrames]);
    ++i;
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());  // frames
  int decoded = 0;
  for (const auto& t : decoder.tracks()) decoded += t.id >= 0;
  state.counters["markers"] = n;
  state.counters["decoded_tracks"] = decoded;
}
BENCHMARK(BM_UvdarDecoding)->Arg(2)->Arg(10)->Arg(60)->Unit(benchmark::kMicrosecond);

// Ranging: n estimates per iteration of a quadrotor 6 m to the left (in the left camera's view) at a
// relative yaw of 45 deg, which shows 3 markers.
void BM_UvdarRanging(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const uvdar::Ranger ranger(uvdar::default_camera(), uvdar::default_camera_mounts()[0], uvdar::quadrotor_layout());
  const Vec3 p_B(0.0, 6.0, 0.0);
  const double psi = std::numbers::pi / 4.0;
  std::vector<int> visible;
  ranger.visible_points(p_B, psi, visible);
  const auto points = ranger.layout().marker_points_B();
  std::vector<uvdar::MarkerPixel> pixels;
  const double c = std::cos(psi), s = std::sin(psi);
  for (int j : visible) {
    const Vec3 m = points[static_cast<std::size_t>(j)];
    const Vec3 q = p_B + Vec3(c * m.x() - s * m.y(), s * m.x() + c * m.y(), m.z());
    const uvdar::Pixel px = uvdar::project_C(ranger.model(), ranger.mount().R_BC.transpose() * (q - ranger.mount().t_BC_m));
    pixels.push_back({px.col_px, px.row_px});
  }
  uvdar::RelativeFix fix;
  if (pixels.size() != 3 || !ranger.estimate(pixels, fix) || (fix.p_B - p_B).norm() > 0.3) {
    state.SkipWithError("the 3-marker target at 6 m is not ranged");
    return;
  }
  const std::vector<std::vector<uvdar::MarkerPixel>> targets(static_cast<std::size_t>(n), pixels);
  for (auto _ : state) {
    for (const auto& t : targets) {
      benchmark::DoNotOptimize(ranger.estimate(t, fix));
      benchmark::DoNotOptimize(fix);
    }
  }
  state.SetItemsProcessed(state.iterations() * n);  // estimates
  state.counters["targets"] = n;
}
BENCHMARK(BM_UvdarRanging)->Arg(2)->Arg(10)->Arg(60)->Unit(benchmark::kMicrosecond);

}  // namespace
