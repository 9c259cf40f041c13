// The laser's obstacle extraction on arbitrary scans (tests/fuzz/corpus/extraction/): the header
// (angles, range limits, tilt) and every range are any float or double, NaN and infinities
// included (a driver's message), with the UAV's height and a few tracked neighbors.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "uvswarm/lidar/extraction.hpp"

namespace {

// Mostly a plausible value in [lo, hi]; sometimes any double.
double value(FuzzedDataProvider& fdp, double lo, double hi) {
  return fdp.ConsumeIntegralInRange(0, 7) == 0 ? fdp.ConsumeFloatingPoint<double>()
                                               : fdp.ConsumeFloatingPointInRange(lo, hi);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider fdp(data, size);
  uvswarm::lidar::LaserScan scan;
  scan.fresh = true;
  scan.angle_min_rad = value(fdp, -M_PI, M_PI);
  scan.angle_increment_rad = value(fdp, 0.0, 0.1);
  scan.range_min_m = value(fdp, 0.0, 1.0);
  scan.range_max_m = value(fdp, 1.0, 30.0);
  scan.roll_rad = value(fdp, -0.5, 0.5);
  scan.pitch_rad = value(fdp, -0.5, 0.5);
  const double height_m = value(fdp, 0.0, 10.0);
  std::vector<uvswarm::lidar::Vec3> neighbors_H(fdp.ConsumeIntegralInRange(0, 4));
  for (auto& n : neighbors_H) n = {value(fdp, -10, 10), value(fdp, -10, 10), value(fdp, -2, 2)};
  // Up to 4000 beams (a 0.1 deg laser has 3600); a beam is a range of a few metres or any float.
  const int beams = fdp.ConsumeIntegralInRange(0, 4000);
  for (int i = 0; i < beams && fdp.remaining_bytes() > 0; ++i)
    scan.ranges_m.push_back(fdp.ConsumeBool() ? fdp.ConsumeFloatingPoint<float>()
                                              : fdp.ConsumeIntegralInRange(0, 3000) / 100.0f);
  uvswarm::lidar::Extractor extractor;
  const uvswarm::lidar::ScanStats& stats = extractor.extract(scan, height_m, neighbors_H);
  // A garbage scan yields nothing; otherwise every output is finite.
  if (stats.garbage && (!extractor.circles().empty() || !extractor.segments().empty())) __builtin_trap();
  for (const auto& c : extractor.circles())
    if (!c.c_H.allFinite() || !std::isfinite(c.radius_m)) __builtin_trap();
  for (const auto& s : extractor.segments())
    if (!s.n_H.allFinite() || !s.p_nearest_H.allFinite()) __builtin_trap();
  return 0;
}
