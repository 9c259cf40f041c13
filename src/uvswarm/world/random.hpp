// Deterministic random streams: one independent stream per (seed, agent, purpose), so results
// do not depend on the order in which agents are stepped or on the thread count.
#pragma once

#include <cmath>
#include <cstdint>

namespace uvswarm::world {

/// Purposes of random streams (the third key of Rng).
enum RngStream : std::uint64_t {
  kStreamForest = 1,
  kStreamStart = 2,
  kStreamNeighborNoise = 3,
  kStreamObstacleNoise = 4,
  kStreamUvdarClock = 5,   ///< Each UAV's LED clock offset and camera trigger offset.
  kStreamUvdarImage = 6,   ///< Image noise, pixel noise, dropped frames.
  kStreamUvdarPool = 7,    ///< The renderer's background noise pool.
  kStreamFlightImu = 8,    ///< Full flight level: the IMU's turn-on biases, bias walks and white noise.
  kStreamFlightGnss = 9,   ///< ... the GNSS bias and white noise.
  kStreamFlightRange = 10, ///< ... the range finder's noise and outliers.
  kStreamFlightAhrs = 11,  ///< ... the AHRS attitude error.
  kStreamFamilyDraw = 12,  ///< A campaign's draws from a scenario family (agent = the draw's index).
};

/// splitmix64 finalizer: a bijective 64-bit mix.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// xoshiro256** generator seeded from (seed, agent, stream); its own normal sampler so the
/// numbers are the same with every standard library.
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t agent, std::uint64_t stream) {
    std::uint64_t z = mix64(mix64(mix64(seed) ^ agent) ^ (stream * 0x632be59bd9b4e019ULL));
    for (auto& word : s_) word = z = mix64(z);
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Standard normal (Marsaglia polar method).
  double normal() {
    if (has_spare_) { has_spare_ = false; return spare_; }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace uvswarm::world
