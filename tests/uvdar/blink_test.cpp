// Blink codes: the properties blink.hpp promises, computed, not assumed.
#include <gtest/gtest.h>

#include <algorithm>

#include "uvswarm/uvdar/blink.hpp"

namespace uvswarm::uvdar {
namespace {

int longest_cyclic_run(const std::vector<std::uint8_t>& c) {
  const int n = static_cast<int>(c.size());
  int best = 0;
  for (int s = 0; s < n; ++s) {
    int run = 0;
    while (run < n && c[static_cast<std::size_t>((s + run) % n)] == c[static_cast<std::size_t>(s)]) ++run;
    best = std::max(best, run);
  }
  return best;
}

TEST(BinaryCodebook, AtLeastTwelveCodesWithTheDocumentedProperties) {
  const Codebook book = binary_codebook();
  ASSERT_GE(book.size(), 12);
  EXPECT_EQ(book.size(), 14);  // What the greedy search keeps (docs/uvdar.md, docs/scenarios.md).
  EXPECT_EQ(book.mode, BlinkMode::kBinary);
  for (int a = 0; a < book.size(); ++a) {
    const auto& c = book.codes[static_cast<std::size_t>(a)];
    ASSERT_EQ(c.size(), 15u);
    const int ones = static_cast<int>(std::count(c.begin(), c.end(), 1));
    EXPECT_TRUE(ones == 7 || ones == 8) << "code " << a;
    EXPECT_LE(longest_cyclic_run(c), 3) << "code " << a;
    EXPECT_GE(cyclic_distance(book, a, a, 15), 4) << "autocorrelation of code " << a;
    for (int b = a + 1; b < book.size(); ++b) EXPECT_GE(cyclic_distance(book, a, b, 15), 4) << a << " vs " << b;
  }
}

TEST(BinaryCodebook, IsDeterministic) {
  EXPECT_EQ(binary_codebook().codes, binary_codebook().codes);
}

TEST(FrequencyCodebook, SevenSquareWavesAtSixtyFps) {
  const Codebook book = frequency_codebook();
  ASSERT_EQ(book.size(), 7);
  const double expected_hz[] = {30, 20, 15, 12, 10, 7.5, 6};
  for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(book.frequency_hz(i), expected_hz[i]);
  // 15 Hz: on for two bits, off for two.
  EXPECT_EQ(book.codes[2], (std::vector<std::uint8_t>{1, 1, 0, 0}));
  // Over the decoder's 24-frame window any two frequencies differ in >= 6 frames at every alignment.
  for (int a = 0; a < book.size(); ++a)
    for (int b = a + 1; b < book.size(); ++b) EXPECT_GE(cyclic_distance(book, a, b, 24), 6) << a << " vs " << b;
}

TEST(Codebook, OnFractionOfAnExposure) {
  const Codebook book = frequency_codebook(60.0, {4});  // 1100 1100 ...
  const double T = 1.0 / 60.0;
  // Wholly inside bit 0 (on) and bit 2 (off).
  EXPECT_DOUBLE_EQ(book.on_fraction(0, 0.0, 0.1 * T, 0.2 * T), 1.0);
  EXPECT_DOUBLE_EQ(book.on_fraction(0, 0.0, 2.1 * T, 2.2 * T), 0.0);
  // The 1 -> 0 edge at 2T inside the exposure [1.75T, 2.25T]: half on.
  EXPECT_NEAR(book.on_fraction(0, 0.0, 1.75 * T, 2.25 * T), 0.5, 1e-12);
  // A clock offset shifts the pattern.
  EXPECT_DOUBLE_EQ(book.on_fraction(0, 2.0 * T, 0.1 * T, 0.2 * T), 0.0);
  // Cyclic at negative bit indices too.
  EXPECT_DOUBLE_EQ(book.on_fraction(0, 0.0, -3.9 * T, -3.8 * T), 1.0);
}

}  // namespace
}  // namespace uvswarm::uvdar
