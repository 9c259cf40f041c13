// Blink decoding on synthetic point streams: the association must hold at 6 px/frame and the
// classifier must reject what does not blink a code.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "uvswarm/uvdar/decoder.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::uvdar {
namespace {

struct Emitter {
  double x, y, vx, vy;
  int code;
  long phase;
};

// Moves `emitters` for `frames` frames; returns the fraction of (emitter, frame) samples after
// `warmup` frames where the track nearest to the emitter carried the right ID.
double run(const Codebook& book, std::vector<Emitter> emitters, int frames, int warmup, double sigma_px,
           std::uint64_t seed, double* wrong_fraction = nullptr) {
  BlinkDecoder dec(book);
  world::Rng rng(seed, 0, 99);
  std::vector<Point> pts;
  long good = 0, total = 0, wrong = 0;
  for (int f = 0; f < frames; ++f) {
    pts.clear();
    for (auto& e : emitters) {
      if (book.bit(e.code, f + e.phase)) pts.push_back({e.x + sigma_px * rng.normal(), e.y + sigma_px * rng.normal(), 200});
    }
    dec.push(pts);
    if (f >= warmup) {
      for (const auto& e : emitters) {
        const MarkerTrack* best = nullptr;
        double bd = 1e9;
        for (const auto& t : dec.tracks()) {
          const double d = std::hypot(t.x_px - e.x, t.y_px - e.y);
          if (d < bd) { bd = d; best = &t; }
        }
        ++total;
        if (best && bd < 3.0 && best->id == e.code) ++good;
        if (best && bd < 3.0 && best->id >= 0 && best->id != e.code) ++wrong;
      }
    }
    for (auto& e : emitters) { e.x += e.vx; e.y += e.vy; }
  }
  if (wrong_fraction) *wrong_fraction = static_cast<double>(wrong) / static_cast<double>(total);
  return static_cast<double>(good) / static_cast<double>(total);
}

// A UAV's markers: 3 points 12 px apart moving together.
std::vector<Emitter> uav(double x, double y, double speed, double dir, int code, long phase) {
  std::vector<Emitter> e;
  for (int k = 0; k < 3; ++k)
    e.push_back({x + 12.0 * k, y + 2.0 * k, speed * std::cos(dir), speed * std::sin(dir), code, phase});
  return e;
}

class DecoderSpeed : public ::testing::TestWithParam<double> {};

TEST_P(DecoderSpeed, BinaryIdsStayCorrectWhileMoving) {
  const double speed = GetParam();
  const Codebook book = binary_codebook();
  std::vector<Emitter> all;
  world::Rng rng(7, 0, 1);
  for (int u = 0; u < 5; ++u) {
    auto e = uav(100 + 120 * u, 100 + 50 * u, speed, 2 * std::numbers::pi * rng.uniform(), u * 3 % book.size(),
                 static_cast<long>(rng.uniform() * 15));
    all.insert(all.end(), e.begin(), e.end());
  }
  double wrong = 0.0;
  const double acc = run(book, all, 60, 30, 0.3, 11, &wrong);
  EXPECT_GE(acc, 0.99) << "speed " << speed << " px/frame";
  EXPECT_LE(wrong, 0.005);
}

INSTANTIATE_TEST_SUITE_P(Speeds, DecoderSpeed, ::testing::Values(0.0, 0.3, 1.5, 3.0, 6.0));

TEST(Decoder, FrequencyModeTellsSevenFrequenciesApart) {
  const Codebook book = frequency_codebook();
  std::vector<Emitter> all;
  for (int k = 0; k < book.size(); ++k) {
    auto e = uav(60 + 90 * k, 200, 3.0, 0.5 * k, k, k);
    all.insert(all.end(), e.begin(), e.end());
  }
  EXPECT_GE(run(book, all, 80, 40, 0.3, 5), 0.99);
}

TEST(Decoder, NonBlinkingPointsGetNoId) {
  const Codebook book = binary_codebook();
  BlinkDecoder dec(book);
  std::vector<Point> pts{{300, 200, 255}, {400, 100, 120}};
  for (int f = 0; f < 100; ++f) dec.push(pts);
  ASSERT_EQ(dec.tracks().size(), 2u);
  for (const auto& t : dec.tracks()) EXPECT_EQ(t.id, -1);
}

TEST(Decoder, RandomFlickerIsRejectedMostOfTheTime) {
  const Codebook book = binary_codebook();
  BlinkDecoder dec(book);
  world::Rng rng(3, 0, 0);
  std::vector<Point> pts;
  int frames_with_id = 0, frames = 0;
  for (int f = 0; f < 2000; ++f) {
    pts.clear();
    if (rng.uniform() < 0.5) pts.push_back({200, 200, 200});
    dec.push(pts);
    if (f > 30) {
      ++frames;
      for (const auto& t : dec.tracks()) frames_with_id += t.id >= 0;
    }
  }
  // A fair coin matches a 15-bit code with <= 2 errors over 24 bits rarely.
  EXPECT_LT(static_cast<double>(frames_with_id) / frames, 0.05);
}

TEST(Decoder, DimHitsReadAsZero) {
  // An LED that goes off during the exposure leaves a dim blob; it must count as 0.
  const Codebook book = binary_codebook();
  BlinkDecoder dec(book);
  std::vector<Point> pts;
  for (int f = 0; f < 40; ++f) {
    pts.clear();
    pts.push_back({100, 100, book.bit(0, f) ? 200 : 30});  // Always detected, dim when off.
    dec.push(pts);
  }
  ASSERT_EQ(dec.tracks().size(), 1u);
  EXPECT_EQ(dec.tracks()[0].id, 0);
}

TEST(Decoder, LostFramesKeepTheHistoryAlignedWithTime) {
  // 20 % of the frames never arrive; the decoder is told so (push_lost_frame) and still decodes
  // every marker; pretending the frames did not exist (skipping them) shifts the histories.
  const Codebook book = binary_codebook();
  world::Rng rng(8, 0, 0);
  BlinkDecoder told(book), skipped(book);
  std::vector<Point> pts;
  for (int f = 0; f < 120; ++f) {
    pts.clear();
    for (int k = 0; k < 4; ++k)
      if (book.bit(k, f + 3 * k)) pts.push_back({100.0 + 80.0 * k + 2.0 * f, 200.0, 200});
    if (rng.uniform() < 0.2) {
      told.push_lost_frame();
      continue;
    }
    told.push(pts);
    skipped.push(pts);
  }
  int right_told = 0, right_skipped = 0;
  for (const auto& t : told.tracks()) right_told += t.id >= 0 && t.id == static_cast<int>(std::lround((t.x_px - 100.0 - 2.0 * 119) / 80.0));
  for (const auto& t : skipped.tracks()) right_skipped += t.id >= 0;
  EXPECT_EQ(right_told, 4);
  EXPECT_LT(right_skipped, 4);
}

TEST(Decoder, ClassifyExactAndCorruptedWindows) {
  const Codebook book = binary_codebook();
  const BlinkDecoder dec(book);
  for (int id = 0; id < book.size(); ++id) {
    std::uint64_t bits = 0;
    for (int i = 0; i < 24; ++i) bits |= static_cast<std::uint64_t>(book.bit(id, 100 - i)) << i;
    int d = -1;
    double conf = 0.0;
    EXPECT_EQ(dec.classify(bits, 24, &d, &conf), id);
    EXPECT_EQ(d, 0);
    EXPECT_GT(conf, 0.0);
    EXPECT_EQ(dec.classify(bits ^ 0x10, 24, &d, &conf), id) << "one flipped bit";
  }
}

// The reading of an emitter whose bit edges fall mid-exposure (both clocks at the same rate, so it
// lasts): half-bright frames on the code's edges, crisp frames elsewhere.
struct EdgeReading {
  std::uint64_t bits = 0, known = 0, partial = 0;
};
EdgeReading edge_reading(const Codebook& book, int id, long phase, int n) {
  EdgeReading r;
  for (int i = 0; i < n; ++i) {
    const bool b = book.bit(id, phase - i), prev = book.bit(id, phase - i - 1);
    const std::uint64_t m = std::uint64_t{1} << i;
    if (b != prev) r.partial |= m;
    else {
      r.known |= m;
      if (b) r.bits |= m;
    }
  }
  return r;
}

TEST(Decoder, EdgeAlignedReadingsDecodeToTheirCodeOnly) {
  // Every code at every phase, as an edge-aligned emitter would be read over the window: the right
  // ID with distance 0, still right with one frame misread (a crisp frame where an edge is, or the
  // other way) or else rejected, never another code's ID.
  for (const Codebook& book : {binary_codebook(), frequency_codebook()}) {
    const BlinkDecoder dec(book);
    const int n = dec.params().window_frames;
    int min_margin = n;
    long misread = 0, right = 0;
    for (int id = 0; id < book.size(); ++id) {
      for (long phase = 0; phase < static_cast<long>(book.codes[static_cast<std::size_t>(id)].size()); ++phase) {
        const EdgeReading r = edge_reading(book, id, 100 + phase, n);
        int d = -1;
        double conf = 0.0;
        ASSERT_EQ(dec.classify_edges(r.bits, r.known, r.partial, n, &d, &conf), id) << "code " << id << " phase " << phase;
        EXPECT_EQ(d, 0);
        min_margin = std::min(min_margin, static_cast<int>(std::lround(conf * n)));
        for (int i = 0; i < n; ++i) {
          const std::uint64_t m = std::uint64_t{1} << i;
          EdgeReading bad = r;
          if (bad.partial & m) {  // The edge frame read crisp (as the newer bit).
            bad.partial &= ~m;
            bad.known |= m;
            if (book.bit(id, 100 + phase - i)) bad.bits |= m;
          } else {  // A crisp frame read half-bright.
            bad.known &= ~m;
            bad.bits &= ~m;
            bad.partial |= m;
          }
          const int got = dec.classify_edges(bad.bits, bad.known, bad.partial, n, &d, &conf);
          EXPECT_TRUE(got == id || got == -1) << "code " << id << " phase " << phase << " frame " << i << " -> " << got;
          ++misread;
          right += got == id;
        }
      }
    }
    EXPECT_GE(min_margin, dec.params().min_margin) << "codebook of size " << book.size();
    // Measured: binary 4990 of 5040 (99.0 %), frequency all; the rest are rejected, never misnamed.
    EXPECT_GE(static_cast<double>(right) / static_cast<double>(misread), 0.985) << "codebook of size " << book.size();
  }
}

TEST(Decoder, AnEdgeAlignedEmitterIsDecodedAndASteadyPointIsNot) {
  // Code 8 of the binary book is mostly edges: read with the edges erased it has too few known
  // bits; the edge reading decodes it. A steady point with the same half-bright frames does not.
  const Codebook book = binary_codebook();
  for (int id = 0; id < book.size(); ++id) {
    BlinkDecoder dec(book);
    std::vector<Point> pts;
    for (int f = 0; f < 40; ++f) {
      const bool b = book.bit(id, f), prev = book.bit(id, f - 1);
      pts.clear();
      const double sum = b == prev ? (b ? 1000.0 : 0.0) : 500.0;  // Half the light on an edge.
      if (sum > 0.0) pts.push_back({100, 100, 200, sum});
      dec.push(pts);
    }
    ASSERT_EQ(dec.tracks().size(), 1u) << "code " << id;
    EXPECT_EQ(dec.tracks()[0].id, id);
  }
  BlinkDecoder dec(book);
  std::vector<Point> pts;
  for (int f = 0; f < 40; ++f) {
    pts.assign(1, {100, 100, 200, f % 7 == 3 ? 500.0 : 1000.0});
    dec.push(pts);
  }
  ASSERT_EQ(dec.tracks().size(), 1u);
  EXPECT_EQ(dec.tracks()[0].id, -1);
}

TEST(Decoder, SiblingsMustBlinkExactlyInStep) {
  // A marker found late (too few frames to decode itself) takes the ID of a decoded marker nearby
  // only if its history agrees on every bit both know (sibling_max_distance 0): one differing bit
  // and it stays without an ID.
  const Codebook book = binary_codebook();
  for (int flip : {-1, 3}) {
    BlinkDecoder dec(book);
    std::vector<Point> pts;
    for (int f = 0; f < 50; ++f) {
      pts.clear();
      const bool b = book.bit(0, f);
      if (b) pts.push_back({100, 100, 200});
      bool late = f >= 38 && book.bit(0, f);
      if (f == 50 - 1 - flip) late = !late;  // Frame `flip` frames before the last one.
      if (late) pts.push_back({130, 100, 200});
      dec.push(pts);
    }
    const MarkerTrack* late_track = nullptr;
    for (const auto& t : dec.tracks())
      if (std::abs(t.x_px - 130.0) < 1.0) late_track = &t;
    ASSERT_NE(late_track, nullptr);
    ASSERT_LT(late_track->frames, dec.params().min_frames);
    EXPECT_EQ(late_track->id, flip < 0 ? 0 : -1) << (flip < 0 ? "in step" : "one bit off");
  }
}

}  // namespace
}  // namespace uvswarm::uvdar
