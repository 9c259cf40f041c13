#include "uvswarm/uvdar/blink.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::uvdar {

namespace {

constexpr int kBinaryLength = 15;
constexpr int kBinaryMaxRun = 3;
constexpr int kBinaryMinDistance = 4;

using Bits = std::vector<std::uint8_t>;

Bits bits_of(unsigned word, int length) {
  Bits b(static_cast<std::size_t>(length));
  for (int i = 0; i < length; ++i) b[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>((word >> i) & 1u);
  return b;
}

unsigned rotate(unsigned word, int shift, int length) {
  const unsigned mask = (1u << length) - 1u;
  if (shift == 0) return word & mask;
  return ((word >> shift) | (word << (length - shift))) & mask;
}

// Longest cyclic run of equal bits (length if constant).
int longest_cyclic_run(unsigned word, int length) {
  int best = 0;
  for (int start = 0; start < length; ++start) {
    const unsigned b = (word >> start) & 1u;
    int run = 0;
    while (run < length && ((word >> ((start + run) % length)) & 1u) == b) ++run;
    best = std::max(best, run);
  }
  return best;
}

int popcount(unsigned x) { return __builtin_popcount(x); }

}  // namespace

std::string to_string(BlinkMode mode) { return mode == BlinkMode::kFrequency ? "frequency" : "binary"; }

bool Codebook::bit(int id, long k) const {
  const auto& c = codes[static_cast<std::size_t>(id)];
  const long n = static_cast<long>(c.size());
  long i = k % n;
  if (i < 0) i += n;
  return c[static_cast<std::size_t>(i)] != 0;
}

double Codebook::frequency_hz(int id) const {
  if (mode != BlinkMode::kFrequency) return 0.0;
  return bit_rate_hz / static_cast<double>(codes[static_cast<std::size_t>(id)].size());
}

double Codebook::on_fraction(int id, double phase_s, double t0_s, double t1_s) const {
  UVSWARM_CHECK(t1_s > t0_s, "on_fraction needs a non-empty interval");
  const double T = 1.0 / bit_rate_hz;
  // Bit index k covers [phase + k T, phase + (k + 1) T).
  const double u0 = (t0_s - phase_s) / T, u1 = (t1_s - phase_s) / T;
  const long k0 = static_cast<long>(std::floor(u0)), k1 = static_cast<long>(std::floor(u1));
  double on = 0.0;
  for (long k = k0; k <= k1; ++k) {
    if (!bit(id, k)) continue;
    const double a = std::max(u0, static_cast<double>(k)), b = std::min(u1, static_cast<double>(k + 1));
    if (b > a) on += b - a;
  }
  return std::clamp(on / (u1 - u0), 0.0, 1.0);
}

Codebook frequency_codebook(double bit_rate_hz, const std::vector<int>& periods_bits) {
  UVSWARM_CHECK(bit_rate_hz > 0.0, "bit rate > 0");
  Codebook book;
  book.mode = BlinkMode::kFrequency;
  book.bit_rate_hz = bit_rate_hz;
  std::set<int> seen;
  for (int p : periods_bits) {
    UVSWARM_CHECK(p >= 2 && seen.insert(p).second, "distinct blink periods of >= 2 bits");
    Bits c(static_cast<std::size_t>(p), 0);
    for (int i = 0; i < (p + 1) / 2; ++i) c[static_cast<std::size_t>(i)] = 1;
    book.codes.push_back(std::move(c));
  }
  return book;
}

Codebook binary_codebook(double bit_rate_hz) {
  UVSWARM_CHECK(bit_rate_hz > 0.0, "bit rate > 0");
  const int L = kBinaryLength;
  // Candidates: one representative (the smallest rotation) per necklace, balanced, bounded runs,
  // and with every non-trivial shift >= kBinaryMinDistance away from itself.
  struct Candidate { int autocorrelation_distance; unsigned word; };
  std::vector<Candidate> candidates;
  for (unsigned w = 1; w < (1u << L) - 1; ++w) {
    const int ones = popcount(w);
    if (std::abs(2 * ones - L) > 1) continue;
    unsigned canonical = w;
    for (int s = 1; s < L; ++s) canonical = std::min(canonical, rotate(w, s, L));
    if (canonical != w) continue;
    if (longest_cyclic_run(w, L) > kBinaryMaxRun) continue;
    int auto_d = L;
    for (int s = 1; s < L; ++s) auto_d = std::min(auto_d, popcount(w ^ rotate(w, s, L)));
    if (auto_d < kBinaryMinDistance) continue;
    candidates.push_back({auto_d, w});
  }
  // Greedy: best autocorrelation first (then the smaller word), keep a code when it is at least
  // kBinaryMinDistance from every kept code at every relative shift.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.autocorrelation_distance != b.autocorrelation_distance ? a.autocorrelation_distance > b.autocorrelation_distance
                                                                    : a.word < b.word;
  });
  std::vector<unsigned> kept;
  for (const auto& c : candidates) {
    bool ok = true;
    for (unsigned k : kept) {
      for (int s = 0; s < L && ok; ++s) ok = popcount(c.word ^ rotate(k, s, L)) >= kBinaryMinDistance;
      if (!ok) break;
    }
    if (ok) kept.push_back(c.word);
  }
  Codebook book;
  book.mode = BlinkMode::kBinary;
  book.bit_rate_hz = bit_rate_hz;
  for (unsigned w : kept) book.codes.push_back(bits_of(w, L));
  return book;
}

int cyclic_distance(const Codebook& book, int a, int b, int window) {
  UVSWARM_CHECK(a >= 0 && b >= 0 && a < book.size() && b < book.size() && window > 0, "valid codes and window");
  const long pa = static_cast<long>(book.codes[static_cast<std::size_t>(a)].size());
  const long pb = static_cast<long>(book.codes[static_cast<std::size_t>(b)].size());
  int best = std::numeric_limits<int>::max();
  for (long sa = 0; sa < pa; ++sa) {
    for (long sb = 0; sb < pb; ++sb) {
      if (a == b && (sa - sb) % pa == 0) continue;  // The trivial shift of a code against itself.
      int d = 0;
      for (long i = 0; i < window; ++i) d += book.bit(a, sa + i) != book.bit(b, sb + i);
      best = std::min(best, d);
    }
  }
  return best;
}

}  // namespace uvswarm::uvdar
