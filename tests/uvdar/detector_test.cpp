// The UVDAR bright-point detector: synthetic frames (sub-pixel accuracy on rendered Gaussian blobs,
// sun rejection, the mask) and the real UVDAR images (all 48 LEDs of each of the 11 frames, no false
// point, centroids against an independent connected-component centroid computed here with OpenCV).
#include "uvswarm/uvdar/detector.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace uvswarm::uvdar {
namespace {

// A synthetic 8-bit frame: flat background plus rendered blobs and discs.
struct Frame {
  int width = 0, height = 0;
  std::vector<double> value;
  Frame(int w, int h, double background) : width(w), height(h), value(static_cast<std::size_t>(w * h), background) {}

  // Adds a Gaussian blob centred at (x = column, y = row) with peak `amplitude`, std. dev. `sigma` [px].
  void gaussian(double x, double y, double amplitude, double sigma) {
    for (int r = 0; r < height; ++r)
      for (int c = 0; c < width; ++c) {
        const double d2 = (c - x) * (c - x) + (r - y) * (r - y);
        if (d2 < 100.0) value[idx(r, c)] += amplitude * std::exp(-d2 / (2.0 * sigma * sigma));
      }
  }
  // Sets a saturated disc (the sun).
  void disc(double x, double y, double radius) {
    for (int r = 0; r < height; ++r)
      for (int c = 0; c < width; ++c)
        if ((c - x) * (c - x) + (r - y) * (r - y) <= radius * radius) value[idx(r, c)] = 255.0;
  }
  std::vector<std::uint8_t> bytes() const {
    std::vector<std::uint8_t> b(value.size());
    for (std::size_t i = 0; i < value.size(); ++i) b[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value[i]), 0L, 255L));
    return b;
  }
  std::size_t idx(int r, int c) const { return static_cast<std::size_t>(r * width + c); }
};

ImageView view(const std::vector<std::uint8_t>& b, int w, int h) { return ImageView{b.data(), w, h, w}; }

struct Truth {
  double x, y;
};

// The detected point nearest to (x, y), or nullptr.
const Point* nearest(const std::vector<Point>& pts, double x, double y) {
  const Point* best = nullptr;
  double bd = 1e300;
  for (const Point& p : pts) {
    const double d = std::hypot(p.x_px - x, p.y_px - y);
    if (d < bd) {
      bd = d;
      best = &p;
    }
  }
  return best;
}

TEST(Detector, FindsGaussianBlobsWithSubPixelAccuracy) {
  const int w = 160, h = 120;
  Frame f(w, h, 12.0);
  std::vector<Truth> truth;
  const double offsets[] = {0.0, 0.13, 0.27, 0.5, 0.71, 0.88};
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 4; ++j) {
      const Truth t{15.0 + 22.0 * i + offsets[(i + j) % 6], 15.0 + 26.0 * j + offsets[(i + 2 * j + 3) % 6]};
      truth.push_back(t);
      f.gaussian(t.x, t.y, 120.0 + 20.0 * ((i + j) % 4), 0.8 + 0.1 * ((i * 3 + j) % 5));  // sigma 0.8..1.2 px
    }
  const auto b = f.bytes();
  const auto pts = detect_points(view(b, w, h));
  ASSERT_EQ(pts.size(), truth.size());
  double worst = 0.0;
  for (const Truth& t : truth) {
    const Point* p = nearest(pts, t.x, t.y);
    ASSERT_NE(p, nullptr);
    const double e = std::hypot(p->x_px - t.x, p->y_px - t.y);
    worst = std::max(worst, e);
    EXPECT_LT(e, 0.1) << "blob at (" << t.x << ", " << t.y << ")";
  }
  std::printf("synthetic: %zu blobs, worst centroid error %.4f px\n", truth.size(), worst);
}

TEST(Detector, RejectsTheSunAndMarkersNearIt) {
  const int w = 200, h = 120;
  Frame f(w, h, 10.0);
  f.disc(60.0, 60.0, 20.0);
  f.gaussian(60.0, 91.0, 150.0, 1.0);   // 11 px from the disc's edge: suppressed.
  f.gaussian(150.0, 60.0, 150.0, 1.0);  // 70 px from the edge: kept.
  const auto b = f.bytes();
  const auto pts = detect_points(view(b, w, h));
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR(pts[0].x_px, 150.0, 0.1);
  EXPECT_NEAR(pts[0].y_px, 60.0, 0.1);

  Frame only_sun(w, h, 10.0);
  only_sun.disc(100.0, 60.0, 30.0);
  const auto bs = only_sun.bytes();
  EXPECT_TRUE(detect_points(view(bs, w, h)).empty());
}

TEST(Detector, MaskHidesABlob) {
  const int w = 100, h = 60;
  Frame f(w, h, 5.0);
  f.gaussian(20.0, 30.0, 200.0, 1.0);
  f.gaussian(70.0, 30.0, 200.0, 1.0);
  const auto b = f.bytes();
  std::vector<std::uint8_t> mask(b.size(), 255);
  for (int r = 20; r < 40; ++r)
    for (int c = 60; c < 80; ++c) mask[static_cast<std::size_t>(r * w + c)] = 0;
  const ImageView mv = view(mask, w, h);
  EXPECT_EQ(detect_points(view(b, w, h)).size(), 2u);
  const auto pts = detect_points(view(b, w, h), {}, &mv);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR(pts[0].x_px, 20.0, 0.1);

  const std::vector<std::uint8_t> small(10, 255);
  const ImageView bad = view(small, 5, 2);
  EXPECT_THROW(detect_points(view(b, w, h), {}, &bad), std::invalid_argument);
}

TEST(Detector, DimBlobsBelowThresholdAndFlatPlateausGiveOnePoint) {
  const int w = 60, h = 40;
  Frame f(w, h, 0.0);
  f.gaussian(15.0, 20.0, 30.0, 1.0);  // peak 30 < 40
  for (int r = 19; r <= 20; ++r)
    for (int c = 44; c <= 45; ++c) f.value[f.idx(r, c)] = 255.0;  // a 2x2 saturated LED
  const auto b = f.bytes();
  const auto pts = detect_points(view(b, w, h));
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR(pts[0].x_px, 44.5, 1e-9);
  EXPECT_NEAR(pts[0].y_px, 19.5, 1e-9);
}

// --- Real data ---------------------------------------------------------------------------------

const std::string kRealDir = UVSWARM_SOURCE_DIR "/../shared/data/uvdar-real/bluefox_fisheye_uv_markers_test";

// Independent reference: connected components (8-connected) of pixels >= threshold, each one's
// intensity-weighted centroid (raw intensities).
std::vector<Truth> component_centroids(const cv::Mat& gray, int threshold) {
  cv::Mat bin, labels, stats, cents;
  cv::threshold(gray, bin, threshold - 1, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(bin, labels, stats, cents, 8, CV_32S);
  std::vector<double> sw(static_cast<std::size_t>(n), 0.0), sx(sw), sy(sw);
  for (int r = 0; r < gray.rows; ++r)
    for (int c = 0; c < gray.cols; ++c) {
      const int l = labels.at<int>(r, c);
      if (l == 0) continue;
      const double v = gray.at<std::uint8_t>(r, c);
      sw[static_cast<std::size_t>(l)] += v;
      sx[static_cast<std::size_t>(l)] += v * c;
      sy[static_cast<std::size_t>(l)] += v * r;
    }
  std::vector<Truth> out;
  for (std::size_t l = 1; l < sw.size(); ++l) out.push_back({sx[l] / sw[l], sy[l] / sw[l]});
  return out;
}

TEST(DetectorRealData, FindsAll48LedsInEachFrame) {
  if (!std::filesystem::exists(kRealDir + "/image_01.jpg"))
    GTEST_SKIP() << "real UVDAR images not found in " << kRealDir << " (../shared absent)";
  const DetectorParams params;
  Detector detector(params);
  double worst_all = 0.0;
  double total_ms = 0.0;
  int frames = 0;
  for (int i = 1; i <= 11; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/image_%02d.jpg", i);
    const std::string path = kRealDir + name;
    const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << path;
    const ImageView v{gray.data, gray.cols, gray.rows, static_cast<int>(gray.step[0])};

    std::vector<Point> pts;
    constexpr int kRepeats = 50;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kRepeats; ++k) pts = detector.detect(v);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / kRepeats;
    total_ms += ms;
    ++frames;

    const auto ref = component_centroids(gray, params.threshold);
    double worst = 0.0, sum = 0.0;
    std::vector<int> matched(ref.size(), 0);
    for (const Point& p : pts) {
      double best = 1e300;
      std::size_t best_j = 0;
      for (std::size_t j = 0; j < ref.size(); ++j) {
        const double d = std::hypot(p.x_px - ref[j].x, p.y_px - ref[j].y);
        if (d < best) {
          best = d;
          best_j = j;
        }
      }
      if (!ref.empty()) {
        EXPECT_EQ(++matched[best_j], 1) << path << ": two points on one component";
      }
      worst = std::max(worst, best);
      sum += best;
      EXPECT_LT(best, 1.0) << path << ": point (" << p.x_px << ", " << p.y_px << ")";
    }
    worst_all = std::max(worst_all, worst);
    std::printf("%s: %zu points (%zu components >= %d), centroid vs reference: mean %.3f px, max %.3f px, %.3f ms/frame\n",
                name + 1, pts.size(), ref.size(), params.threshold, pts.empty() ? 0.0 : sum / static_cast<double>(pts.size()),
                worst, ms);
    EXPECT_EQ(pts.size(), 48u) << path;
  }
  std::printf("real data: worst centroid difference %.3f px, mean detection time %.3f ms/frame (%dx%d)\n",
              worst_all, total_ms / frames, 752, 480);
}

}  // namespace
}  // namespace uvswarm::uvdar
