// The blink decoder on arbitrary point streams (tests/fuzz/corpus/blink_decoder/): the codebook
// family, then frame after frame a lost frame or a list of points whose coordinates and brightness
// are any double, NaN and infinities included (a point list may come from another node's message).
#include <fuzzer/FuzzedDataProvider.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider fdp(data, size);
  // Made once: binary_codebook() searches all 15-bit words, which would dominate an execution.
  static const uvswarm::uvdar::Codebook kBinary = uvswarm::uvdar::binary_codebook();
  static const uvswarm::uvdar::Codebook kFrequency = uvswarm::uvdar::frequency_codebook();
  uvswarm::uvdar::Codebook book = fdp.ConsumeBool() ? kBinary : kFrequency;
  uvswarm::uvdar::DecoderParams params;
  params.window_frames = fdp.ConsumeIntegralInRange(2, 64);
  params.min_frames = fdp.ConsumeIntegralInRange(1, params.window_frames);
  uvswarm::uvdar::BlinkDecoder decoder(std::move(book), params);
  std::vector<uvswarm::uvdar::Point> points;
  // At most 600 frames: 10 s of a 60 Hz camera.
  for (int frame = 0; frame < 600 && fdp.remaining_bytes() > 0; ++frame) {
    const int n = fdp.ConsumeIntegralInRange(-1, 250);
    if (n < 0) {
      decoder.push_lost_frame();
      continue;
    }
    points.clear();
    for (int i = 0; i < n && fdp.remaining_bytes() > 0; ++i) {
      uvswarm::uvdar::Point p;
      // Mostly pixels of a 752 x 480 frame, so that tracks form; sometimes any double.
      const bool any = fdp.ConsumeIntegralInRange(0, 15) == 0;
      p.x_px = any ? fdp.ConsumeFloatingPoint<double>() : fdp.ConsumeIntegralInRange(0, 7520) / 10.0;
      p.y_px = any ? fdp.ConsumeFloatingPoint<double>() : fdp.ConsumeIntegralInRange(0, 4800) / 10.0;
      p.peak = fdp.ConsumeIntegralInRange(0, 255);
      p.sum = any ? fdp.ConsumeFloatingPoint<double>() : fdp.ConsumeIntegralInRange(0, 20000);
      points.push_back(p);
    }
    decoder.push(points);
    for (const auto& t : decoder.tracks())
      if (t.id < -1 || t.id >= decoder.codebook().size()) __builtin_trap();
  }
  return 0;
}
