// Image synthesis of one UV camera frame (used by sim/ only: it needs the truth; target
// uvswarm_uvdar_sim, which the agent does not link).
//
// The simulator decides what is visible (field of view, LED cone, occlusion by obstacles and bodies,
// blink state during the exposure) and hands the renderer a list of blobs; the renderer turns them
// into the 8-bit frame the camera would deliver:
//
//   signal(x, y) = background + sum_blobs E_b * PSF(x - x_b, y - y_b) + sum_disks disk(x, y)   [DN]
//   PSF: circular Gaussian of std psf_sigma_px, normalised (integrates to 1), integrated over each
//        pixel's area (separable: a difference of erf per row and per column), so the pixels of a
//        blob sum to E_b whatever sigma (the measured sigma is 0.23 px: sampling the Gaussian at
//        pixel centres would not conserve energy); pixel (row r, col c) has its centre at (c, r)
//   disk: flat core of level_dn out to radius_px, then level_dn * exp(-(d - radius)^2 / (2 edge^2)),
//         sampled at the pixel centre
//   noise: shot noise (Poisson in electrons, approximated by a Gaussian of variance signal*gain_dn_per_e
//          in DN^2) on the blob signal, plus read noise (Gaussian, read_noise_dn) everywhere
//   output: round, clamp to [0, 255] (saturation and quantization)
//   pixels where the own-body mask is 0 show the dark airframe: background_dn * body_level (+ read
//   noise); the body is in front of everything, so blobs and disks never show on those pixels
//
// E_b, the blob's energy in DN*px^2, comes from led_energy_dn() (the physics of the LED, the
// distance, the exposure and the on-fraction of the blink during the exposure).
//
// Speed: the background with its read noise is not drawn pixel by pixel: a pool of pre-drawn noise
// (a bit more than one frame) is generated once from the renderer's seed, and each frame copies it
// from a random offset (one memcpy). Blob and disk pixels get fresh noise: where their expected
// signal is >= 0.5 DN the pixel is drawn afresh (background + signal + one Gaussian of the read and
// shot variance); below 0.5 DN the pool pixel gets +1 DN with probability = the signal (unbiased, so
// the faint tails keep their energy). Documented in docs/uvdar.md; the read-noise pattern of
// consecutive frames is therefore a shifted copy, which no part of the pipeline can exploit (the
// detector is per-frame and the shift is random).
//
// With a flat background (no read noise, the default: every pool pixel is the same), a frame
// differs from the background only in the windows the blobs and disks drew, so a FrameBuffer keeps
// the windows of its last frame and the next render restores only those: the same pixels as a
// full redraw (tested), at the cost of the blobs instead of the whole frame.
//
// Overlapping blobs and disks add up before the noise is drawn (each pixel is drawn once). The
// expected signal is summed in a per-thread scratch frame (one float per pixel, grown on a thread's
// first call), so render() is const, allocation-free once warm, and safe to call from several
// threads on one Renderer (each with its own rng and output).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "uvswarm/uvdar/detector.hpp"
#include "uvswarm/world/random.hpp"

namespace uvswarm::uvdar {

/// The camera and LED constants of the image synthesis. The member defaults equal
/// default_render_params(), which documents where each value comes from (also docs/uvdar.md).
/// DN: the 8-bit gray levels of the frames the detector sees (the real UVDAR frames' scale).
struct RenderParams {
  int width_px = 752;                 ///< Image width, px (> 0).
  int height_px = 480;                ///< Image height, px (> 0).
  double exposure_s = 0.001;          ///< Exposure time, s (> 0).
  double background_dn = 0.0;         ///< Mean dark/background level, DN, [0, 255] (set from the real frames).
  double read_noise_dn = 0.0;         ///< Std of the read/background noise, DN (>= 0).
  double gain_dn_per_e = 0.23;        ///< Conversion gain (shot noise variance = signal * gain), DN/e- (>= 0).
  double psf_sigma_px = 0.23;         ///< Std of the Gaussian point-spread function, px (> 0).
  double halo_fraction = 0.04;        ///< Share of a blob's energy in a wide halo (lens scatter), [0, 1).
  double halo_sigma_px = 1.2;         ///< Std of the halo, px (> psf_sigma_px).
  double led_energy_1m_dn = 12000.0;  ///< Image energy of one LED on axis at 1 m over a 1 ms exposure, DN*px^2 (>= 0).
  double body_level = 0.5;            ///< Own-body pixels: this fraction of the background, [0, 1].
};

/// Defaults documented in docs/uvdar.md with where each value comes from.
RenderParams default_render_params();

/// One LED's image: a Gaussian blob.
struct Blob {
  double x_px = 0.0;       ///< Column of the centre, px.
  double y_px = 0.0;       ///< Row of the centre, px.
  double energy_dn = 0.0;  ///< Total energy, DN*px^2 (>= 0).
};

/// The sun or one of its reflections: a bright disk with a soft edge that does not blink.
struct Disk {
  double x_px = 0.0;        ///< Column of the centre, px.
  double y_px = 0.0;        ///< Row of the centre, px.
  double radius_px = 10.0;  ///< Radius of the flat core, px.
  double level_dn = 255.0;  ///< Core level above the background, DN (>= 255: saturated).
  double edge_px = 3.0;     ///< Width of the Gaussian fall-off outside the core, px.
};

/// Energy of one LED blob: led_energy_1m_dn * relative_intensity / d^2 * (exposure / 1 ms) * on_fraction.
/// Distances below 1 cm count as 1 cm (the LED's own size; keeps the energy finite).
double led_energy_dn(const RenderParams& p, double distance_m, double relative_intensity, double on_fraction);

/// Peak value (DN above background, before saturation and noise) of a blob of energy E centred on a
/// pixel: E * erf(1 / (2 sqrt(2) sigma))^2, the PSF integrated over the central pixel. It tends to
/// E / (2 pi sigma^2) (the Gaussian's peak density) for sigma >> 1 px and to E for sigma << 1 px; a
/// blob centred on a pixel corner peaks at E * erf(1 / (sqrt(2) sigma))^2 / 4 (E/4 when sharp).
/// So this is the best case: with the default sigma (0.23 px) a blob whose blob_peak_dn is just
/// above the detector's threshold is found only near pixel centres (docs/uvdar.md has the rates).
double blob_peak_dn(const RenderParams& p, double energy_dn);

/// What the detector's window sum (detector.hpp, Point::sum) of a blob of energy E centred on a
/// pixel would be: the 3 x 3 pixels' shares of E, each clipped at saturation (255 - background).
double blob_window_sum_dn(const RenderParams& p, double energy_dn);

/// An inclusive pixel rectangle, clipped to the image; empty when c0 > c1 or r0 > r1.
struct PixelWindow {
  int c0 = 0, c1 = -1, r0 = 0, r1 = -1;
  bool empty() const { return c0 > c1 || r0 > r1; }
};

/// A frame the renderer redraws in place (row-major, stride = width). It remembers what it last
/// drew, so that with a flat background only those pixels are restored (see above). A mask must not
/// change while a renderer uses it: another renderer or another mask pointer redraws the frame whole.
class FrameBuffer {
 public:
  const std::vector<std::uint8_t>& pixels() const { return pixels_; }

 private:
  friend class Renderer;
  std::vector<std::uint8_t> pixels_;
  std::vector<PixelWindow> drawn_;        ///< Windows the last frame drew over its background.
  const std::uint8_t* mask_ = nullptr;    ///< The mask the background was drawn with.
  std::uint64_t renderer_ = 0;            ///< Renderer::id_ of the renderer that drew it (0: none yet).
};

class Renderer {
 public:
  /// `seed_rng` draws the noise pool (once) and is not kept.
  /// @throws std::invalid_argument for a non-positive size, exposure or psf_sigma_px, a background
  ///         outside [0, 255], a negative noise, gain or energy, or a body_level outside [0, 1].
  Renderer(const RenderParams& params, world::Rng& seed_rng);

  const RenderParams& params() const { return params_; }

  /// Renders one frame into `out` (resized to width*height, row-major, stride = width). `mask`
  /// (optional, same size): 0 = own body. `rng` supplies the per-frame randomness.
  /// Allocation-free once `out` has its size.
  void render(const std::vector<Blob>& blobs, const std::vector<Disk>& disks, const std::uint8_t* mask,
              world::Rng& rng, std::vector<std::uint8_t>& out) const;

  /// The same frame into `out`, restoring only what its last frame drew when the background is
  /// flat (identical pixels, same draws from `rng`). Allocation-free once warm.
  void render(const std::vector<Blob>& blobs, const std::vector<Disk>& disks, const std::uint8_t* mask,
              world::Rng& rng, FrameBuffer& out) const;

  /// A view of a buffer filled by render().
  ImageView view(const std::vector<std::uint8_t>& frame) const {
    return {frame.data(), params_.width_px, params_.height_px, params_.width_px};
  }
  ImageView view(const FrameBuffer& frame) const { return view(frame.pixels()); }

 private:
  void fill_background(const std::uint8_t* mask, world::Rng& rng, std::uint8_t* out) const;
  void draw(const std::vector<Blob>& blobs, const std::vector<Disk>& disks, const std::uint8_t* mask, world::Rng& rng,
            std::uint8_t* out, std::vector<PixelWindow>* drawn) const;

  RenderParams params_;
  std::vector<std::uint8_t> noise_pool_;  ///< background + read noise, width*height + pool_extra_ pixels.
  std::vector<std::uint8_t> body_pool_;   ///< background*body_level + the same read noise, same size.
  std::size_t pool_extra_ = 0;            ///< Frames start at a random offset in [0, pool_extra_].
  bool flat_ = false;                     ///< Every pool pixel equal (no read noise): see FrameBuffer.
  std::uint64_t id_ = 0;                  ///< Unique per constructed renderer (FrameBuffer's owner check).
};

}  // namespace uvswarm::uvdar
