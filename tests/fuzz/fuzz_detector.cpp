// The bright-point detector on arbitrary images: size, stride, mask and content come from the input
// (tests/fuzz/corpus/detector/). The pixel buffer is allocated to the exact extent the view spans,
// (height - 1) * stride + width bytes, so that AddressSanitizer catches any read past the image.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "uvswarm/uvdar/detector.hpp"

namespace {

// An image of the given size, its bytes taken from `fdp` (zeros once the input runs out).
std::vector<std::uint8_t> pixels(FuzzedDataProvider& fdp, int width_px, int height_px, int stride_bytes) {
  const std::size_t extent = static_cast<std::size_t>(height_px - 1) * static_cast<std::size_t>(stride_bytes) +
                             static_cast<std::size_t>(width_px);
  std::vector<std::uint8_t> bytes = fdp.ConsumeBytes<std::uint8_t>(extent);
  bytes.resize(extent, 0);
  bytes.shrink_to_fit();
  return bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider fdp(data, size);
  uvswarm::uvdar::DetectorParams params;
  params.threshold = fdp.ConsumeIntegralInRange(1, 255);
  params.ring_allowed_failures = fdp.ConsumeIntegralInRange(0, 32);
  params.sun_threshold = fdp.ConsumeIntegralInRange(0, 256);
  params.sun_suppress_radius_px = fdp.ConsumeFloatingPointInRange(0.0, 100.0);
  params.merge_radius_px = fdp.ConsumeFloatingPointInRange(0.0, 20.0);
  params.max_points = fdp.ConsumeIntegralInRange(0, 200);
  // Up to 800 x 500 px: the real cameras' 752 x 480 fit, and one execution stays short.
  const int width_px = fdp.ConsumeIntegralInRange(1, 800);
  const int height_px = fdp.ConsumeIntegralInRange(1, 500);
  const int stride_bytes = width_px + fdp.ConsumeIntegralInRange(0, 64);
  const bool with_mask = fdp.ConsumeBool();
  const int mask_stride_bytes = width_px + fdp.ConsumeIntegralInRange(0, 64);
  std::vector<std::uint8_t> mask_bytes;
  if (with_mask) mask_bytes = pixels(fdp, width_px, height_px, mask_stride_bytes);
  const std::vector<std::uint8_t> image_bytes = pixels(fdp, width_px, height_px, stride_bytes);

  const uvswarm::uvdar::ImageView image{image_bytes.data(), width_px, height_px, stride_bytes};
  const uvswarm::uvdar::ImageView mask{mask_bytes.data(), width_px, height_px, mask_stride_bytes};
  uvswarm::uvdar::Detector detector(params);
  const std::vector<uvswarm::uvdar::Point> points = detector.detect(image, with_mask ? &mask : nullptr);
  // Every centroid lies inside the image (its window is inside), and a full frame returns nothing.
  if (params.max_points > 0 && static_cast<int>(points.size()) > params.max_points) __builtin_trap();
  for (const auto& p : points)
    if (!(p.x_px >= 0.0 && p.x_px <= width_px - 1.0 && p.y_px >= 0.0 && p.y_px <= height_px - 1.0)) __builtin_trap();
  return 0;
}
