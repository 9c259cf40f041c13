// Image synthesis: the defaults (the 15 m design point), the LED energy law, the background
// statistics, energy conservation, saturation, sub-pixel accuracy through the real detector, the
// sun, the own-body mask, overlapping blobs, determinism and the allocation-free frame loop.
#include "uvswarm/uvdar/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "uvswarm/uvdar/detector.hpp"

namespace uvswarm::uvdar {
namespace {

using world::Rng;

// A renderer with its own seed stream.
Renderer make_renderer(const RenderParams& p, std::uint64_t seed = 7) {
  Rng seed_rng(seed, 0, 100);
  return Renderer(p, seed_rng);
}

// Parameters with a visible noisy background (the real frames' defaults have none).
RenderParams noisy_params() {
  RenderParams p = default_render_params();
  p.background_dn = 30.0;
  p.read_noise_dn = 3.0;
  return p;
}

double pixel(const std::vector<std::uint8_t>& f, const RenderParams& p, int row, int col) {
  return f[static_cast<std::size_t>(row) * static_cast<std::size_t>(p.width_px) + static_cast<std::size_t>(col)];
}

// Sum of (pixel - background) over the square of half-size `half` around (row, col).
double window_sum(const std::vector<std::uint8_t>& f, const RenderParams& p, int row, int col, int half) {
  double s = 0.0;
  for (int r = row - half; r <= row + half; ++r)
    for (int c = col - half; c <= col + half; ++c) s += pixel(f, p, r, c) - p.background_dn;
  return s;
}

// ---- Parameters and the energy law --------------------------------------------------------------

TEST(Renderer, DefaultsAreTheMemberDefaultsAndMeetTheDesignPoint) {
  const RenderParams d = default_render_params();
  const RenderParams m;
  EXPECT_EQ(d.width_px, m.width_px);
  EXPECT_EQ(d.height_px, m.height_px);
  EXPECT_EQ(d.exposure_s, m.exposure_s);
  EXPECT_EQ(d.background_dn, m.background_dn);
  EXPECT_EQ(d.read_noise_dn, m.read_noise_dn);
  EXPECT_EQ(d.gain_dn_per_e, m.gain_dn_per_e);
  EXPECT_EQ(d.psf_sigma_px, m.psf_sigma_px);
  EXPECT_EQ(d.led_energy_1m_dn, m.led_energy_1m_dn);
  EXPECT_EQ(d.body_level, m.body_level);
  EXPECT_EQ(d.width_px, 752);
  EXPECT_EQ(d.height_px, 480);
  // The design point: an on-axis LED at 15 m (1 ms, always on) peaks at 45..55 DN, just above the
  // detector's threshold of 40.
  const double peak_15m = blob_peak_dn(d, led_energy_dn(d, 15.0, 1.0, 1.0));
  EXPECT_GT(peak_15m, 45.0);
  EXPECT_LT(peak_15m, 55.0);
  EXPECT_GT(peak_15m, DetectorParams{}.threshold);
}

TEST(Renderer, LedEnergyFallsAsInverseSquareAndScalesWithExposureAndOnFraction) {
  RenderParams p = default_render_params();
  const double e1 = led_energy_dn(p, 1.0, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(e1, p.led_energy_1m_dn);
  EXPECT_NEAR(led_energy_dn(p, 2.0, 1.0, 1.0), e1 / 4.0, 1e-9 * e1);
  EXPECT_NEAR(led_energy_dn(p, 10.0, 1.0, 1.0), e1 / 100.0, 1e-9 * e1);
  EXPECT_NEAR(led_energy_dn(p, 3.0, 0.5, 1.0), e1 / 18.0, 1e-9 * e1);
  EXPECT_NEAR(led_energy_dn(p, 1.0, 1.0, 0.25), e1 / 4.0, 1e-9 * e1);
  EXPECT_EQ(led_energy_dn(p, 5.0, 0.0, 1.0), 0.0);
  EXPECT_EQ(led_energy_dn(p, 5.0, 1.0, 0.0), 0.0);
  p.exposure_s = 0.003;
  EXPECT_NEAR(led_energy_dn(p, 1.0, 1.0, 1.0), 3.0 * e1, 1e-9 * e1);
  // Closer than 1 cm counts as 1 cm: finite.
  EXPECT_DOUBLE_EQ(led_energy_dn(p, 0.0, 1.0, 1.0), led_energy_dn(p, 0.01, 1.0, 1.0));
}

TEST(Renderer, BlobPeakIsTheCentralPixelsShare) {
  RenderParams p = default_render_params();
  p.halo_fraction = 0.0;  // the core alone first
  p.psf_sigma_px = 3.0;  // wide: the Gaussian's peak density E / (2 pi sigma^2)
  EXPECT_NEAR(blob_peak_dn(p, 1000.0), 1000.0 / (2.0 * M_PI * 9.0), 0.01 * 1000.0 / (2.0 * M_PI * 9.0));
  p.psf_sigma_px = 0.05;  // sharp: all of it in one pixel
  EXPECT_NEAR(blob_peak_dn(p, 1000.0), 1000.0, 1e-6);
  // With a halo, the centre pixel also gets the halo's central share.
  p.halo_fraction = 0.1;
  p.halo_sigma_px = 3.0;
  EXPECT_NEAR(blob_peak_dn(p, 1000.0), 900.0 + 100.0 / (2.0 * M_PI * 9.0), 0.02);
}

TEST(Renderer, WindowSumGrowsAfterThePeakSaturates) {
  // What the decoder relies on to tell a full blob from a partial one at close range.
  const RenderParams p = default_render_params();
  const double e = led_energy_dn(p, 1.0, 1.0, 1.0);
  EXPECT_EQ(std::min(255.0, blob_peak_dn(p, e)), std::min(255.0, blob_peak_dn(p, 0.5 * e)));  // both saturated
  EXPECT_GT(blob_window_sum_dn(p, e), 1.3 * blob_window_sum_dn(p, 0.5 * e));
  // And the rendered frame agrees: the detector's sum of a full blob exceeds a half one's.
  const Renderer r = make_renderer(p);
  Rng rng(2, 0, 0);
  std::vector<std::uint8_t> f;
  Detector detector;
  r.render({Blob{200.0, 200.0, e}}, {}, nullptr, rng, f);
  const auto full = detector.detect(r.view(f));
  r.render({Blob{200.0, 200.0, 0.5 * e}}, {}, nullptr, rng, f);
  const auto half = detector.detect(r.view(f));
  ASSERT_EQ(full.size(), 1u);
  ASSERT_EQ(half.size(), 1u);
  EXPECT_GT(full[0].sum, 1.3 * half[0].sum);
  EXPECT_NEAR(full[0].sum, blob_window_sum_dn(p, e), 0.25 * full[0].sum);
}

TEST(Renderer, RejectsBadParameters) {
  Rng rng(1, 0, 0);
  RenderParams p = default_render_params();
  p.psf_sigma_px = 0.0;
  EXPECT_THROW(Renderer(p, rng), std::invalid_argument);
  p = default_render_params();
  p.width_px = 0;
  EXPECT_THROW(Renderer(p, rng), std::invalid_argument);
  p = default_render_params();
  p.read_noise_dn = -1.0;
  EXPECT_THROW(Renderer(p, rng), std::invalid_argument);
  p = default_render_params();
  p.body_level = 1.5;
  EXPECT_THROW(Renderer(p, rng), std::invalid_argument);
}

// ---- Background ----------------------------------------------------------------------------------

TEST(Renderer, DefaultEmptyFrameIsBlackLikeTheRealFrames) {
  const Renderer r = make_renderer(default_render_params());
  Rng rng(3, 0, 0);
  std::vector<std::uint8_t> f;
  r.render({}, {}, nullptr, rng, f);
  ASSERT_EQ(f.size(), 752u * 480u);
  for (const std::uint8_t v : f) ASSERT_EQ(v, 0);
}

TEST(Renderer, EmptyFrameHasTheBackgroundMeanAndNoise) {
  const RenderParams p = noisy_params();
  const Renderer r = make_renderer(p);
  Rng rng(3, 0, 0);
  std::vector<std::uint8_t> f;
  for (int frame = 0; frame < 3; ++frame) {
    r.render({}, {}, nullptr, rng, f);
    double sum = 0.0, sum2 = 0.0;
    for (const std::uint8_t v : f) {
      sum += v;
      sum2 += static_cast<double>(v) * v;
    }
    const double n = static_cast<double>(f.size());
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    // Within 5 %; quantization adds 1/12 DN^2 to the variance (+0.5 % of the std at 3 DN).
    EXPECT_NEAR(mean, p.background_dn, 0.05 * p.background_dn);
    EXPECT_NEAR(sd, p.read_noise_dn, 0.05 * p.read_noise_dn);
  }
}

// ---- Blobs ----------------------------------------------------------------------------------------

TEST(Renderer, BlobEnergyIsConserved) {
  // Default PSF (0.23 px), unsaturated (E = 200: peak 188 DN), and a wide PSF on a noisy
  // background; mean over 20 frames of the window sum minus the background, at several sub-pixel
  // positions. Tolerance 3 %: the shot noise of the default blob (gain 0.23) is 6.8 DN per frame,
  // 0.8 % of E over 20 frames; the read noise of the wide case 62 DN per frame, 0.5 % of 3000.
  struct Case {
    RenderParams p;
    double energy_dn;
    int half;
  };
  RenderParams wide = noisy_params();
  wide.psf_sigma_px = 1.5;
  const Case cases[] = {{default_render_params(), 200.0, 4}, {wide, 3000.0, 15}};
  for (const Case& k : cases) {
    const Renderer r = make_renderer(k.p);
    Rng rng(11, 0, 0);
    std::vector<std::uint8_t> f;
    for (const double frac : {0.0, 0.31, 0.5, 0.77}) {
      const Blob b{200.0 + frac, 150.0 + 0.5 * frac, k.energy_dn};
      double total = 0.0;
      const int frames = 20;
      for (int i = 0; i < frames; ++i) {
        r.render({b}, {}, nullptr, rng, f);
        total += window_sum(f, k.p, 150, 200, k.half);
      }
      EXPECT_NEAR(total / frames, k.energy_dn, 0.03 * k.energy_dn) << "sigma " << k.p.psf_sigma_px << " frac " << frac;
    }
  }
}

TEST(Renderer, CloseLedSaturates) {
  const RenderParams p = default_render_params();
  const Renderer r = make_renderer(p);
  Rng rng(5, 0, 0);
  std::vector<std::uint8_t> f;
  for (const double d_m : {1.0, 2.0}) {
    // Even on a pixel corner (the peak split over four pixels) the LED saturates at 1 and 2 m.
    const Blob b{300.5, 200.5, led_energy_dn(p, d_m, 1.0, 1.0)};
    r.render({b}, {}, nullptr, rng, f);
    EXPECT_EQ(pixel(f, p, 200, 300), 255.0) << d_m;
    EXPECT_EQ(pixel(f, p, 201, 301), 255.0) << d_m;
  }
  // A 5 m LED centred on a pixel: 452 DN expected, clipped to 255; its neighbours are not.
  const Blob b{300.0, 200.0, led_energy_dn(p, 5.0, 1.0, 1.0)};
  r.render({b}, {}, nullptr, rng, f);
  EXPECT_EQ(pixel(f, p, 200, 300), 255.0);
  EXPECT_LT(pixel(f, p, 200, 301), 40.0);
}

TEST(Renderer, DetectorFindsARenderedBlobWithin0p2PxOfItsCentre) {
  // A mid-range LED (6 m, on axis: 333 DN px^2, saturated centre) at several sub-pixel positions,
  // 10 noise draws each, with the default noise (< 0.2 px) and with a noisy background (< 0.3 px).
  // The error is mostly pixel locking: with sigma = 0.23 px a blob puts most of its energy in one
  // pixel (0.13 px at worst in theory for the 7 x 7 centroid). On a noisy background the
  // detector's clipped (pixel - ring mean) weights add positive noise around the peak pixel and
  // pull the centroid further toward it.
  for (const RenderParams& p : {default_render_params(), noisy_params()}) {
    const double bound_px = p.read_noise_dn > 0.0 ? 0.3 : 0.2;
    const Renderer r = make_renderer(p);
    Detector detector;
    Rng rng(17, 0, 0);
    std::vector<std::uint8_t> f;
    const double energy_dn = led_energy_dn(p, 6.0, 1.0, 1.0);
    for (const auto& [fx, fy] : {std::pair{0.0, 0.0}, {0.25, 0.4}, {0.5, 0.5}, {0.7, 0.15}, {0.9, 0.65}}) {
      const Blob b{321.0 + fx, 210.0 + fy, energy_dn};
      double error_sum = 0.0;
      const int draws = 10;
      for (int i = 0; i < draws; ++i) {
        r.render({b}, {}, nullptr, rng, f);
        const auto points = detector.detect(r.view(f));
        ASSERT_EQ(points.size(), 1u) << "background " << p.background_dn << " at " << b.x_px << ", " << b.y_px;
        error_sum += std::hypot(points[0].x_px - b.x_px, points[0].y_px - b.y_px);
      }
      EXPECT_LT(error_sum / draws, bound_px) << "background " << p.background_dn << " at " << b.x_px << ", " << b.y_px;
      std::printf("renderer -> detector: background %.0f DN, blob at (%.2f, %.2f): mean error %.3f px\n", p.background_dn,
                  b.x_px, b.y_px, error_sum / draws);
    }
  }
}

TEST(Renderer, OverlappingBlobsAddUpBeforeTheNoise) {
  // Two half blobs on one spot are one blob: each pixel is drawn once from the summed signal (a
  // second draw would overwrite the first half). No shot noise, so only the sub-0.5 DN tails
  // (stochastic +1) may differ.
  RenderParams p = default_render_params();
  p.gain_dn_per_e = 0.0;
  p.psf_sigma_px = 1.2;
  const Renderer r = make_renderer(p);
  Rng rng_a(9, 0, 0), rng_b(9, 0, 0);
  std::vector<std::uint8_t> one, two;
  r.render({{100.3, 80.6, 900.0}}, {}, nullptr, rng_a, one);
  r.render({{100.3, 80.6, 450.0}, {100.3, 80.6, 450.0}}, {}, nullptr, rng_b, two);
  double max_diff = 0.0;
  for (std::size_t i = 0; i < one.size(); ++i) max_diff = std::max(max_diff, std::abs(double(one[i]) - double(two[i])));
  EXPECT_LE(max_diff, 1.0);
  EXPECT_GT(pixel(two, p, 81, 100), 80.0);  // 900 * 0.105 = 95 DN expected at the centre pixel
}

TEST(Renderer, BlobsAtAndBeyondTheImageEdgeAreClipped) {
  const RenderParams p = default_render_params();
  const Renderer r = make_renderer(p);
  Rng rng(2, 0, 0);
  std::vector<std::uint8_t> f;
  r.render({{0.0, 0.0, 500.0}, {751.0, 479.0, 500.0}, {-50.0, 10.0, 1e6}, {1e12, -1e12, 1e6}, {10.0, 10.0, -5.0}},
           {{-100.0, -100.0, 30.0, 255.0, 3.0}}, nullptr, rng, f);
  EXPECT_EQ(pixel(f, p, 0, 0), 255.0);
  EXPECT_EQ(pixel(f, p, 479, 751), 255.0);
  EXPECT_EQ(pixel(f, p, 10, 10), 0.0);
}

// ---- Sun, body, determinism, memory ------------------------------------------------------------

TEST(Renderer, SunDiskSaturatesAndIsNotAMarker) {
  const RenderParams p = default_render_params();
  const Renderer r = make_renderer(p);
  Rng rng(4, 0, 0);
  std::vector<std::uint8_t> f;
  const Disk sun{400.0, 150.0, 14.0, 400.0, 3.0};  // far brighter than saturation, as a sun is
  const Blob near_sun{420.0, 160.0, led_energy_dn(p, 4.0, 1.0, 1.0)};  // within 25 px: suppressed
  const Blob far_led{150.0, 300.0, led_energy_dn(p, 4.0, 1.0, 1.0)};
  r.render({near_sun, far_led}, {sun}, nullptr, rng, f);
  EXPECT_EQ(pixel(f, p, 150, 400), 255.0);
  EXPECT_EQ(pixel(f, p, 150, 413), 255.0);  // the core reaches 14 px
  EXPECT_GT(pixel(f, p, 150, 417), 40.0);   // the soft edge
  EXPECT_LT(pixel(f, p, 150, 430), 5.0);
  Detector detector;
  const auto points = detector.detect(r.view(f));
  ASSERT_EQ(points.size(), 1u);
  EXPECT_NEAR(points[0].x_px, far_led.x_px, 0.3);
  EXPECT_NEAR(points[0].y_px, far_led.y_px, 0.3);
  // The sun alone: no marker.
  r.render({}, {sun}, nullptr, rng, f);
  EXPECT_TRUE(detector.detect(r.view(f)).empty());
}

TEST(Renderer, OwnBodyHidesEverythingBehindIt) {
  RenderParams p = noisy_params();
  p.background_dn = 40.0;
  p.read_noise_dn = 2.0;
  const Renderer r = make_renderer(p);
  // The bottom 180 rows are the body.
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(p.width_px * p.height_px), 255);
  for (int row = 300; row < p.height_px; ++row)
    for (int col = 0; col < p.width_px; ++col) mask[static_cast<std::size_t>(row * p.width_px + col)] = 0;
  Rng rng(6, 0, 0);
  std::vector<std::uint8_t> f;
  const std::vector<Blob> blobs = {{200.0, 400.0, 5000.0}, {500.0, 299.6, 5000.0}, {300.0, 100.0, 5000.0}};
  const std::vector<Disk> disks = {{600.0, 420.0, 20.0, 255.0, 3.0}};
  r.render(blobs, disks, mask.data(), rng, f);
  const double body_dn = p.background_dn * p.body_level;
  double sum = 0.0, count = 0.0;
  for (int row = 300; row < p.height_px; ++row)
    for (int col = 0; col < p.width_px; ++col) {
      const double v = pixel(f, p, row, col);
      ASSERT_LE(v, body_dn + 6.0 * p.read_noise_dn) << row << ", " << col;
      sum += v;
      count += 1.0;
    }
  EXPECT_NEAR(sum / count, body_dn, 0.05 * body_dn);
  // Above the body the blobs show: the one at row 100 and the upper part of the one at row 299.6
  // (a third of it, 1600 DN, on row 299).
  EXPECT_EQ(pixel(f, p, 100, 300), 255.0);
  EXPECT_EQ(pixel(f, p, 299, 500), 255.0);
  EXPECT_LT(pixel(f, p, 300, 500), body_dn + 6.0 * p.read_noise_dn);
}

TEST(Renderer, EqualRngStatesGiveIdenticalFrames) {
  const RenderParams p = noisy_params();
  const Renderer r = make_renderer(p);
  const std::vector<Blob> blobs = {{100.2, 100.7, 400.0}, {400.0, 250.5, 80.0}, {401.0, 251.0, 80.0}};
  const std::vector<Disk> disks = {{600.0, 100.0, 10.0, 200.0, 2.0}};
  Rng a(42, 1, 2), b(42, 1, 2), c(43, 1, 2);
  std::vector<std::uint8_t> fa, fb, fc;
  for (int frame = 0; frame < 3; ++frame) {
    r.render(blobs, disks, nullptr, a, fa);
    r.render(blobs, disks, nullptr, b, fb);
    r.render(blobs, disks, nullptr, c, fc);
    EXPECT_EQ(fa, fb);
    EXPECT_NE(fa, fc);
  }
  // Another renderer from the same seed gives the same frames too.
  const Renderer r2 = make_renderer(p);
  Rng d(42, 1, 2), e(42, 1, 2);
  r.render(blobs, disks, nullptr, d, fa);
  r2.render(blobs, disks, nullptr, e, fb);
  EXPECT_EQ(fa, fb);
}

TEST(Renderer, RenderingReusesTheFrame) {
  const RenderParams p = noisy_params();
  const Renderer r = make_renderer(p);
  Rng rng(8, 0, 0);
  std::vector<std::uint8_t> f;
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(p.width_px * p.height_px), 255);
  const std::vector<Blob> blobs(20, Blob{300.0, 200.0, 300.0});
  r.render(blobs, {}, nullptr, rng, f);
  const std::uint8_t* data = f.data();
  const std::size_t capacity = f.capacity();
  for (int i = 0; i < 5; ++i) {
    r.render(blobs, {{100.0, 100.0, 10.0, 255.0, 3.0}}, i % 2 ? mask.data() : nullptr, rng, f);
    EXPECT_EQ(f.data(), data);
    EXPECT_EQ(f.capacity(), capacity);
    EXPECT_EQ(f.size(), static_cast<std::size_t>(p.width_px * p.height_px));
  }
}

// A FrameBuffer restores only what its last frame drew: every frame must equal a full redraw, with
// the same draws from the rng, whether blobs move, vanish, meet the body or the mask changes.
TEST(Renderer, AFrameBufferGivesTheFullRedrawsPixels) {
  RenderParams flat_body = default_render_params();
  flat_body.background_dn = 30.0;  // Flat, with a body darker than the background.
  for (const RenderParams& p : {default_render_params(), flat_body, noisy_params()}) {
    const Renderer r = make_renderer(p);
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(p.width_px * p.height_px), 255);
    for (int row = 400; row < p.height_px; ++row)
      for (int col = 0; col < p.width_px; ++col) mask[static_cast<std::size_t>(row * p.width_px + col)] = 0;
    Rng a(5, 1, 2), b(5, 1, 2);
    std::vector<std::uint8_t> full;
    FrameBuffer buffer;
    for (int frame = 0; frame < 12; ++frame) {
      std::vector<Blob> blobs;
      for (int k = 0; k < frame % 4; ++k) blobs.push_back({100.0 + 37.3 * frame + 50.0 * k, 380.0 + 3.1 * frame, 3000.0});
      std::vector<Disk> disks;
      if (frame % 5 == 2) disks.push_back({500.0, 395.0, 12.0, 255.0, 3.0});
      const std::uint8_t* m = frame < 8 ? mask.data() : nullptr;
      r.render(blobs, disks, m, a, full);
      r.render(blobs, disks, m, b, buffer);
      ASSERT_EQ(buffer.pixels(), full) << "frame " << frame;
      ASSERT_EQ(a.next(), b.next()) << "frame " << frame;
    }
  }
}

}  // namespace
}  // namespace uvswarm::uvdar
