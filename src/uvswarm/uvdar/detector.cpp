// The UVDAR bright-point detector; see detector.hpp for the algorithm.
#include "uvswarm/uvdar/detector.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace uvswarm::uvdar {
namespace {

constexpr int kMaxRing = 32;

/// Pixel offsets (dx, dy) of a ring: the integer points whose distance from the centre rounds to
/// `radius` (16 points at radius 3, 32 at radius 4).
struct Ring {
  std::array<int, kMaxRing> dx{}, dy{};
  int n = 0;
  int radius = 0;
};

constexpr Ring make_ring(int radius) {
  Ring ring;
  ring.radius = radius;
  const int lo = (2 * radius - 1) * (2 * radius - 1), hi = (2 * radius + 1) * (2 * radius + 1);
  for (int y = -radius; y <= radius; ++y)
    for (int x = -radius; x <= radius; ++x) {
      const int d4 = 4 * (x * x + y * y);  // (2 * distance)^2, against (2r -+ 1)^2.
      if (d4 >= lo && d4 < hi && ring.n < kMaxRing) {
        ring.dx[static_cast<std::size_t>(ring.n)] = x;
        ring.dy[static_cast<std::size_t>(ring.n)] = y;
        ++ring.n;
      }
    }
  return ring;
}

constexpr Ring kRing3 = make_ring(3);
constexpr Ring kRing4 = make_ring(4);
static_assert(kRing3.n == 16 && kRing4.n == 32);

/// The ring's samples as byte offsets for one stride.
struct RingOffsets {
  std::array<std::ptrdiff_t, kMaxRing> off{};
  int n = 0;
  int radius = 0;
};

RingOffsets offsets_of(const Ring& ring, int stride) {
  RingOffsets r;
  r.n = ring.n;
  r.radius = ring.radius;
  for (std::size_t i = 0; i < static_cast<std::size_t>(ring.n); ++i)
    r.off[i] = static_cast<std::ptrdiff_t>(ring.dy[i]) * stride + ring.dx[i];
  return r;
}

/// Local-contrast test: true when at most `allowed` samples are not darker than `v` by
/// >= threshold/2 (2 (v - s) >= threshold). `sum` receives the sum of the samples when true.
bool dark_ring(const std::uint8_t* p, int v, const RingOffsets& ring, int threshold, int allowed, int& sum) {
  int failures = 0;
  int s = 0;
  for (int i = 0; i < ring.n; ++i) {
    const int sample = p[ring.off[static_cast<std::size_t>(i)]];
    s += sample;
    if (2 * (v - sample) < threshold && ++failures > allowed) return false;
  }
  sum = s;
  return true;
}

/// Sun test: true when at most half of the radius-4 ring is dark.
bool mostly_bright_ring(const std::uint8_t* p, int v, const RingOffsets& ring, int threshold) {
  const int half = ring.n / 2;
  int dark = 0, bright = 0;
  for (int i = 0; i < ring.n; ++i) {
    const int sample = p[ring.off[static_cast<std::size_t>(i)]];
    if (2 * (v - sample) >= threshold) {
      if (++dark > half) return false;
    } else if (++bright >= ring.n - half) {
      return true;
    }
  }
  return dark <= half;
}

/// Background-subtracted intensity-weighted centroid of the square window of half-size `half`
/// around (row, col); falls back to the pixel centre when no pixel is above the background.
Point centroid(const ImageView& img, int row, int col, int half, double background, int peak) {
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (int dy = -half; dy <= half; ++dy) {
    const std::uint8_t* line = img.data + static_cast<std::ptrdiff_t>(row + dy) * img.stride_bytes + col;
    for (int dx = -half; dx <= half; ++dx) {
      const double w = static_cast<double>(line[dx]) - background;
      if (w <= 0.0) continue;
      sw += w;
      sx += w * dx;
      sy += w * dy;
    }
  }
  Point pt;
  pt.x_px = col + (sw > 0.0 ? sx / sw : 0.0);
  pt.y_px = row + (sw > 0.0 ? sy / sw : 0.0);
  pt.peak = peak;
  pt.sum = sw;
  return pt;
}

// Bytes scanned at once for "anything bright here?": a coarse block, then its fine blocks.
constexpr int kBlock = 256;
constexpr int kFineBlock = 32;

/// Largest byte of a block of N: a fixed-length max the compiler turns into SIMD (pmaxub) code, so
/// that the dark >99 % of a frame costs about as much as reading it.
template <int N>
inline std::uint8_t block_max(const std::uint8_t* p) {
  std::uint8_t m = 0;
  for (int i = 0; i < N; ++i) m = p[i] > m ? p[i] : m;
  return m;
}

void check_view(const ImageView& v, const char* what) {
  if (v.data == nullptr || v.width_px <= 0 || v.height_px <= 0 || v.stride_bytes < v.width_px)
    throw std::invalid_argument(std::string("uvdar detector: invalid ") + what + " view");
}

}  // namespace

Detector::Detector(DetectorParams params) : params_(params) {
  if (params_.threshold < 1 || params_.threshold > 255)
    throw std::invalid_argument("uvdar detector: threshold must be in 1..255");
  sun_.reserve(1024);
}

std::vector<Point> Detector::detect(const ImageView& img, const ImageView* mask) {
  std::vector<Point> out;
  out.reserve(static_cast<std::size_t>(params_.max_points > 0 ? params_.max_points + 1 : 128));
  detect_into(img, mask, out);
  return out;
}

void Detector::detect_into(const ImageView& img, const ImageView* mask, std::vector<Point>& out) {
  out.clear();
  check_view(img, "image");
  if (mask != nullptr) {
    check_view(*mask, "mask");
    if (mask->width_px != img.width_px || mask->height_px != img.height_px)
      throw std::invalid_argument("uvdar detector: the mask's size differs from the image's");
  }
  const int thr = params_.threshold;
  const int sun_thr = params_.sun_threshold;
  const int allowed = params_.ring_allowed_failures;
  const RingOffsets ring3 = offsets_of(kRing3, img.stride_bytes);
  const RingOffsets ring4 = offsets_of(kRing4, img.stride_bytes);
  const double merge2 = params_.merge_radius_px * params_.merge_radius_px;

  sun_.clear();

  const int w = img.width_px, h = img.height_px;
  constexpr int m3 = 3, m4 = 4;
  // Everything a candidate pixel (row r, column c, value v >= thr) goes through.
  auto examine = [&](int r, int c, int v) {
    if (r < m3 || r >= h - m3 || c < m3 || c >= w - m3) return;  // No room for a ring.
    if (mask && mask->data[static_cast<std::ptrdiff_t>(r) * mask->stride_bytes + c] == 0) return;
    const std::uint8_t* row = img.data + static_cast<std::ptrdiff_t>(r) * img.stride_bytes;
    const std::uint8_t* up = row - img.stride_bytes;
    const std::uint8_t* dn = row + img.stride_bytes;
    const bool ok4 = r >= m4 && r < h - m4 && c >= m4 && c < w - m4;
    const std::uint8_t* p = row + c;
    // Local maximum; ties broken in raster order (strictly above the earlier neighbours).
    const bool is_max = v > row[c - 1] && v > up[c - 1] && v > up[c] && v > up[c + 1] && v >= row[c + 1] &&
                        v >= dn[c - 1] && v >= dn[c] && v >= dn[c + 1];
    if (is_max) {
      int sum = 0;
      const RingOffsets* used = nullptr;
      if (dark_ring(p, v, ring3, thr, allowed, sum))
        used = &ring3;
      else if (ok4 && dark_ring(p, v, ring4, thr, allowed, sum))
        used = &ring4;
      if (used != nullptr) {
        const double background = static_cast<double>(sum) / used->n;
        const Point pt = centroid(img, r, c, used->radius, background, v);
        for (Point& q : out) {
          const double ex = q.x_px - pt.x_px, ey = q.y_px - pt.y_px;
          if (ex * ex + ey * ey < merge2) {
            if (pt.peak > q.peak) q = pt;
            return;
          }
        }
        out.push_back(pt);
        return;
      }
    }
    if (v >= sun_thr && ok4 && mostly_bright_ring(p, v, ring4, thr)) {
      // One stored pixel per 4 px of a row keeps the list short; suppression radius >> 4 px.
      if (sun_.empty() || sun_.back().y_px != r || c - sun_.back().x_px >= 4.0) {
        Point sp;
        sp.x_px = c;
        sp.y_px = r;
        sp.peak = v;
        sun_.push_back(sp);
      }
    }
  };
  // The cheap test first, a block of 256 bytes at a time: almost every block of a UV frame is dark
  // and costs one vectorised max. A contiguous frame is scanned as one array (raster order either way).
  auto scan = [&](const std::uint8_t* base, std::size_t n, int r0) {
    std::size_t i = 0;
    for (; i + kBlock <= n; i += kBlock) {
      if (block_max<kBlock>(base + i) < thr) continue;
      for (std::size_t j = i; j < i + kBlock; j += kFineBlock) {
        if (block_max<kFineBlock>(base + j) < thr) continue;
        for (std::size_t k = j; k < j + kFineBlock; ++k)
          if (base[k] >= thr) examine(r0 + static_cast<int>(k / static_cast<std::size_t>(w)), static_cast<int>(k % static_cast<std::size_t>(w)), base[k]);
      }
    }
    for (; i < n; ++i)
      if (base[i] >= thr) examine(r0 + static_cast<int>(i / static_cast<std::size_t>(w)), static_cast<int>(i % static_cast<std::size_t>(w)), base[i]);
  };
  if (img.stride_bytes == w) {
    scan(img.data, static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  } else {
    for (int r = m3; r < h - m3; ++r) scan(img.data + static_cast<std::ptrdiff_t>(r) * img.stride_bytes, static_cast<std::size_t>(w), r);
  }

  if (!sun_.empty()) {
    const double rad2 = params_.sun_suppress_radius_px * params_.sun_suppress_radius_px;
    std::size_t kept = 0;
    for (const Point& pt : out) {
      bool near_sun = false;
      for (const Point& s : sun_) {
        const double ex = s.x_px - pt.x_px, ey = s.y_px - pt.y_px;
        if (ex * ex + ey * ey < rad2) {
          near_sun = true;
          break;
        }
      }
      if (!near_sun) out[kept++] = pt;
    }
    out.resize(kept);
  }
  if (params_.max_points > 0 && static_cast<int>(out.size()) > params_.max_points) out.clear();
}

std::vector<Point> detect_points(const ImageView& image, const DetectorParams& params, const ImageView* mask) {
  Detector d(params);
  return d.detect(image, mask);
}

}  // namespace uvswarm::uvdar
