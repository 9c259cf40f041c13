// The UVDAR bright-point detector: finds the UV LEDs of other UAVs in one 8-bit grayscale frame.
//
// The idea follows the UVDAR reference (REFERENCE §2 "Detector"), the code is ours:
//   1. one raster pass; a pixel is a candidate when it is >= `threshold` (the cheap test, done
//      first) and a local maximum of its 3x3 neighbourhood (ties broken in raster order, so a flat
//      plateau gives one candidate) and the mask, if any, is non-zero there;
//   2. local contrast: the candidate is a marker when (nearly) every pixel on a ring of radius 3
//      around it is darker than it by >= threshold/2; if the radius-3 ring fails (a blob a little
//      wider than 5 px) the radius-4 ring is tried;
//   3. a pixel >= `sun_threshold` that is not a marker and whose radius-4 ring is mostly bright (at
//      most half of its samples dark) is inside a large bright region (the sun, a reflection):
//      markers within `sun_suppress_radius_px` of it are dropped. ("Mostly bright", not "not all
//      dark": the edge pixels of a 6 px LED blob have a partly bright ring and must not count);
//   4. the position of a marker is the intensity-weighted centroid of the square window of
//      half-size = ring radius around it, background-subtracted (the background is the mean of the
//      ring samples; pixels at or below it weigh 0);
//   5. markers closer than `merge_radius_px` are merged (the brighter one is kept);
//   6. a frame with more than `max_points` markers is treated as unusable: no points are returned.
//
// Pixels closer than 3 px to the image border cannot carry a ring and are never candidates.
// Image coordinates: x = column, y = row, in pixels, pixel centres at integers ((0, 0) is the
// centre of the top-left pixel).
//
// No image library here: the detector works on a raw view of the caller's buffer. A `Detector`
// keeps its scratch buffer between frames, so that, once warm, a frame allocates only its output.
#pragma once

#include <cstdint>
#include <vector>

namespace uvswarm::uvdar {

/// A read-only view of an 8-bit single-channel image, row-major; pixel (row r, column c) is
/// `data[r * stride_bytes + c]`.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width_px = 0;
  int height_px = 0;
  int stride_bytes = 0;  ///< Bytes from one row to the next (>= width_px).

  std::uint8_t at(int row, int col) const { return data[static_cast<std::ptrdiff_t>(row) * stride_bytes + col]; }
};

/// One detected bright point.
struct Point {
  double x_px = 0.0;   ///< Column of the sub-pixel centroid [px].
  double y_px = 0.0;   ///< Row of the sub-pixel centroid [px].
  int peak = 0;        ///< Intensity of the brightest pixel of the blob [0..255].
  /// Background-subtracted sum of the centroid window [gray levels]: keeps growing after the peak
  /// saturates (a saturated blob spreads), so that it tells a full blob from a partial one.
  double sum = 0.0;
};

struct DetectorParams {
  /// Minimum intensity of a marker's brightest pixel [gray levels 0..255]. The ring must be darker
  /// than the candidate by >= threshold/2. The real UVDAR images find all LEDs at 30..50.
  int threshold = 40;
  /// Ring samples allowed to fail the contrast test (out of 16 at radius 3, 32 at radius 4) [count].
  int ring_allowed_failures = 1;
  /// A pixel at least this bright with no dark ring marks a sun/reflection region [gray levels].
  int sun_threshold = 150;
  /// Markers closer than this to a sun/reflection pixel are dropped [px].
  double sun_suppress_radius_px = 25.0;
  /// Markers closer than this to each other are merged into the brighter one [px].
  double merge_radius_px = 2.0;
  /// More markers than this in one frame: the frame is unusable and nothing is returned [count];
  /// 0 disables the limit.
  int max_points = 100;
};

/// The detector, with its scratch buffer kept between frames. Not thread-safe: one per thread.
class Detector {
 public:
  explicit Detector(DetectorParams params = {});

  const DetectorParams& params() const { return params_; }

  /// Detects the markers of `image`. `mask`, if given, must have the same size: pixels where it is 0
  /// are ignored (never candidates; e.g. the own body). Throws std::invalid_argument for a view with
  /// no data, a stride < width or a mask of another size.
  std::vector<Point> detect(const ImageView& image, const ImageView* mask = nullptr);

  /// The same, into `out` (cleared first; no allocation once its capacity suffices).
  void detect_into(const ImageView& image, const ImageView* mask, std::vector<Point>& out);

 private:
  DetectorParams params_;
  std::vector<Point> sun_;  ///< Sun/reflection pixels of the current frame (only x_px, y_px used).
};

/// One-shot convenience: `Detector(params).detect(image, mask)`.
std::vector<Point> detect_points(const ImageView& image, const DetectorParams& params = {},
                                 const ImageView* mask = nullptr);

}  // namespace uvswarm::uvdar
