// Image synthesis of one UV camera frame; see renderer.hpp for the model and docs/uvdar.md for the
// parameters' origins.
#include "uvswarm/uvdar/renderer.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace uvswarm::uvdar {

namespace {

// The exposure led_energy_1m_dn refers to, s.
constexpr double kReferenceExposure_s = 0.001;
// led_energy_dn() treats closer LEDs as this far, m (the LED's own size).
constexpr double kMinLedDistance_m = 0.01;
// Pool pixels beyond one frame: a frame starts at a random offset in [0, kPoolExtra]
// (65536 px = 87 rows of 752: consecutive frames' read noise is shifted by up to that).
constexpr std::size_t kPoolExtra = std::size_t{1} << 16;
// Largest half-size of a blob's window, px (far beyond any PSF of this camera).
constexpr int kMaxBlobHalf_px = 64;
constexpr std::size_t kMaxBlobWindow = 2 * kMaxBlobHalf_px + 1;
// A pixel whose expected signal is at least this gets a fresh Gaussian draw; a fainter one keeps
// its pool value plus 1 DN with probability = the signal, DN.
constexpr double kFreshNoiseMin_dn = 0.5;
// A blob's window reaches to where its peak density falls below this (at least 4 sigma), DN.
constexpr double kBlobCutoff_dn = 0.5;
// A disk's window reaches to where its fall-off drops below this, DN.
constexpr double kDiskCutoff_dn = 0.05;
// Shot + read noise beyond this many standard deviations is not drawn for a saturated pixel.
constexpr double kSaturationSigmas = 8.0;

/// Rounds to the nearest level and clamps to [0, 255] (the sensor's black clip and saturation).
std::uint8_t quantize(double v_dn) {
  if (!(v_dn > 0.0)) return 0;
  if (v_dn >= 254.5) return 255;
  return static_cast<std::uint8_t>(v_dn + 0.5);
}

using Window = PixelWindow;

/// The pixels within `half` of (x, y), clipped to a w x h image.
Window window_around(double x_px, double y_px, double half_px, int w, int h) {
  Window win;
  if (!std::isfinite(x_px) || !std::isfinite(y_px)) return win;
  // Clamp in double first: a far-away centre must not overflow the int conversion.
  const double c0 = std::max(0.0, std::ceil(x_px - half_px)), c1 = std::min(w - 1.0, std::floor(x_px + half_px));
  const double r0 = std::max(0.0, std::ceil(y_px - half_px)), r1 = std::min(h - 1.0, std::floor(y_px + half_px));
  if (c0 > c1 || r0 > r1) return win;
  win.c0 = static_cast<int>(c0);
  win.c1 = static_cast<int>(c1);
  win.r0 = static_cast<int>(r0);
  win.r1 = static_cast<int>(r1);
  return win;
}

/// Half-size of a blob's window: 4 sigma + 2 px, or farther while the blob is above kBlobCutoff_dn.
double blob_half_px(double sigma_px, double energy_dn) {
  double reach_px = 4.0 * sigma_px;
  const double peak_density_dn = energy_dn / (2.0 * M_PI * sigma_px * sigma_px);
  if (peak_density_dn > kBlobCutoff_dn)
    reach_px = std::max(reach_px, sigma_px * std::sqrt(2.0 * std::log(peak_density_dn / kBlobCutoff_dn)));
  return std::min<double>(kMaxBlobHalf_px, std::ceil(reach_px) + 2.0);
}

/// The fraction of a 1-D Gaussian (centre `centre_px`, std sigma) on each pixel lo..hi (pixel i
/// spans [i - 0.5, i + 0.5]): differences of erf at the pixel edges.
void pixel_fractions(double centre_px, double sigma_px, int lo, int hi, double* out) {
  const double k = 1.0 / (std::sqrt(2.0) * sigma_px);
  double below = std::erf((lo - 0.5 - centre_px) * k);
  for (int i = lo; i <= hi; ++i) {
    const double above = std::erf((i + 0.5 - centre_px) * k);
    out[i - lo] = 0.5 * (above - below);
    below = above;
  }
}

/// The window of a blob, or an empty one for a blob that adds nothing.
Window blob_window(const Blob& b, const RenderParams& p) {
  if (!(b.energy_dn > 0.0) || !std::isfinite(b.energy_dn)) return {};
  const double half_px = std::max(blob_half_px(p.psf_sigma_px, (1.0 - p.halo_fraction) * b.energy_dn),
                                  p.halo_fraction > 0.0 ? blob_half_px(p.halo_sigma_px, p.halo_fraction * b.energy_dn) : 0.0);
  // Centre the window on the blob's pixel so that it is symmetric about the blob.
  return window_around(std::round(b.x_px), std::round(b.y_px), half_px, p.width_px, p.height_px);
}

/// The window of a disk, or an empty one for a disk that adds nothing.
Window disk_window(const Disk& d, const RenderParams& p) {
  if (!(d.level_dn > 0.0) || !std::isfinite(d.level_dn) || !(d.radius_px >= 0.0) || !(d.edge_px >= 0.0) ||
      !std::isfinite(d.radius_px) || !std::isfinite(d.edge_px))
    return {};
  double reach_px = d.radius_px + 1.0;
  if (d.edge_px > 0.0 && d.level_dn > kDiskCutoff_dn)
    reach_px += d.edge_px * std::sqrt(2.0 * std::log(d.level_dn / kDiskCutoff_dn));
  return window_around(d.x_px, d.y_px, reach_px, p.width_px, p.height_px);
}

/// Adds a blob's expected signal (DN above the background) to `acc`.
void add_blob(const Blob& b, const RenderParams& p, float* acc) {
  const Window win = blob_window(b, p);
  if (win.empty()) return;
  std::array<double, kMaxBlobWindow> wx{}, wy{};
  // The sharp core, then the faint wide halo (lens scatter), each integrated over the pixels.
  const double parts[2][2] = {{(1.0 - p.halo_fraction) * b.energy_dn, p.psf_sigma_px},
                              {p.halo_fraction * b.energy_dn, p.halo_sigma_px}};
  for (const auto& part : parts) {
    if (!(part[0] > 0.0)) continue;
    pixel_fractions(b.x_px, part[1], win.c0, win.c1, wx.data());
    pixel_fractions(b.y_px, part[1], win.r0, win.r1, wy.data());
    for (int r = win.r0; r <= win.r1; ++r) {
      const double row_dn = part[0] * wy[static_cast<std::size_t>(r - win.r0)];
      float* line = acc + static_cast<std::ptrdiff_t>(r) * p.width_px;
      for (int c = win.c0; c <= win.c1; ++c) line[c] += static_cast<float>(row_dn * wx[static_cast<std::size_t>(c - win.c0)]);
    }
  }
}

/// Adds a disk's expected signal to `acc`: the flat core, then the Gaussian fall-off.
void add_disk(const Disk& d, const RenderParams& p, float* acc) {
  const Window win = disk_window(d, p);
  if (win.empty()) return;
  const double inv_2e2 = d.edge_px > 0.0 ? 1.0 / (2.0 * d.edge_px * d.edge_px) : 0.0;
  const double core2 = d.radius_px * d.radius_px;
  for (int r = win.r0; r <= win.r1; ++r) {
    float* line = acc + static_cast<std::ptrdiff_t>(r) * p.width_px;
    const double dy = r - d.y_px;
    for (int c = win.c0; c <= win.c1; ++c) {
      const double dx = c - d.x_px;
      const double dist2 = dx * dx + dy * dy;
      double v_dn = d.level_dn;
      if (dist2 > core2) {
        if (d.edge_px <= 0.0) continue;
        const double out_px = std::sqrt(dist2) - d.radius_px;
        v_dn *= std::exp(-out_px * out_px * inv_2e2);
      }
      line[c] += static_cast<float>(v_dn);
    }
  }
}

/// The per-pixel noise model of renderer.hpp, for a pixel with expected signal `s_dn` above the
/// background whose pool value (background + read noise) is `pool_dn`.
struct PixelNoise {
  double background_dn;
  double read_var_dn2;
  double gain_dn_per_e;

  std::uint8_t draw(double s_dn, std::uint8_t pool_dn, world::Rng& rng) const {
    if (s_dn >= kFreshNoiseMin_dn) {
      const double mean_dn = background_dn + s_dn;
      const double sd_dn = std::sqrt(read_var_dn2 + gain_dn_per_e * s_dn);
      if (mean_dn - kSaturationSigmas * sd_dn >= 254.5) return 255;  // Saturated whatever the draw.
      return quantize(mean_dn + sd_dn * rng.normal());
    }
    // A faint tail: +1 DN with probability s keeps the expected value (and the energy).
    return pool_dn < 255 && rng.uniform() < s_dn ? static_cast<std::uint8_t>(pool_dn + 1) : pool_dn;
  }
};

/// Draws every pixel of `win` whose accumulated signal is non-zero, resets it to 0, and skips the
/// own-body pixels (which keep the body).
void draw_window(const Window& win, int width, float* acc, const std::uint8_t* mask, const PixelNoise& noise,
                 world::Rng& rng, std::uint8_t* out) {
  for (int r = win.r0; r <= win.r1; ++r) {
    const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(r) * width;
    for (int c = win.c0; c <= win.c1; ++c) {
      float& a = acc[row + c];
      if (a == 0.0f) continue;  // Nothing here, or drawn already by an overlapping window.
      const double s_dn = a;
      a = 0.0f;
      if (mask != nullptr && mask[row + c] == 0) continue;
      out[row + c] = noise.draw(s_dn, out[row + c], rng);
    }
  }
}

/// out = mask ? pool : body, byte by byte (a select the compiler vectorizes: no aliasing, no branch).
void blend_body(std::uint8_t* __restrict out, const std::uint8_t* __restrict mask, const std::uint8_t* __restrict pool,
                const std::uint8_t* __restrict body, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t keep = mask[i] != 0 ? 0xFF : 0x00;
    out[i] = static_cast<std::uint8_t>((pool[i] & keep) | (body[i] & static_cast<std::uint8_t>(~keep)));
  }
}

void check_params(const RenderParams& p) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("uvdar renderer: " + what); };
  if (p.width_px <= 0 || p.height_px <= 0 || p.width_px > (1 << 15) || p.height_px > (1 << 15))
    fail("width_px and height_px must be in [1, 32768]");
  if (!(p.exposure_s > 0.0) || !std::isfinite(p.exposure_s)) fail("exposure_s must be > 0");
  if (!(p.background_dn >= 0.0 && p.background_dn <= 255.0)) fail("background_dn must be in [0, 255]");
  if (!(p.read_noise_dn >= 0.0) || !std::isfinite(p.read_noise_dn)) fail("read_noise_dn must be >= 0");
  if (!(p.gain_dn_per_e >= 0.0) || !std::isfinite(p.gain_dn_per_e)) fail("gain_dn_per_e must be >= 0");
  if (!(p.psf_sigma_px > 0.0) || !std::isfinite(p.psf_sigma_px)) fail("psf_sigma_px must be > 0");
  if (!(p.halo_fraction >= 0.0 && p.halo_fraction < 1.0)) fail("halo_fraction must be in [0, 1)");
  if (!(p.halo_sigma_px > 0.0) || !std::isfinite(p.halo_sigma_px)) fail("halo_sigma_px must be > 0");
  if (!(p.led_energy_1m_dn >= 0.0) || !std::isfinite(p.led_energy_1m_dn)) fail("led_energy_1m_dn must be >= 0");
  if (!(p.body_level >= 0.0 && p.body_level <= 1.0)) fail("body_level must be in [0, 1]");
}

}  // namespace

RenderParams default_render_params() {
  RenderParams p;
  // The mvBlueFOX MLC200wG image (REFERENCE §2: 752 x 480 mono8).
  p.width_px = 752;
  p.height_px = 480;
  // The reference exposure of led_energy_1m_dn (a choice: energies scale linearly with it).
  p.exposure_s = 0.001;
  // Measured on the 11 real frames (../shared/data/uvdar-real/bluefox_fisheye_uv_markers_test):
  // every one of the 3.77 M pixels farther than 15 px from any pixel >= 20 DN is exactly 0, so the
  // median is 0 and MAD * 1.4826 is 0. The frames' black level clips the dark signal at 0.
  p.background_dn = 0.0;
  // Same measurement: with a mean at 0 DN any read noise above 0.1 DN would have put some of those
  // 3.77 M pixels at >= 1 DN (P(n >= 0.5 DN) < 1 / 3.77e6 needs sigma < 0.1 DN); in the frames' DN
  // the background noise is invisible, so 0. (Set it, with a background above ~4x it, for studies
  // of noisy backgrounds.)
  p.read_noise_dn = 0.0;
  // An assumption, not a datasheet value: the MT9V034's full well taken as ~3e4 e- over its 10-bit
  // range, i.e. ~120 e- per 8-bit level at unity analog gain, times the x255/9 = x28.3 digital scale
  // of the real frames (their levels are multiples of 28.33 DN, see docs/uvdar.md):
  // 28.3 / 120 = 0.23 DN/e-. A 143 DN pixel then has a shot noise of 5.7 DN.
  p.gain_dn_per_e = 0.23;
  // Measured: the real LED blobs are nearly points (median 2 lit pixels of 1..6). A forward model
  // (pixel-integrated Gaussian, uniform sub-pixel position, the frames' 28.3 DN quantization)
  // matches their mean lit-pixel count at sigma 0.215 px, their second-moment radius (0.319 px) at
  // 0.22 px and their peak/energy ratio (0.636) at 0.27 px: 0.23 px.
  p.psf_sigma_px = 0.23;
  // A choice, not a fit: 4 % of the energy in a halo of std 1.2 px (lens scatter and blooming). The
  // core alone keeps every LED within 1-2 px whatever its brightness, but the real frames show blobs
  // of 1..6 px (REFERENCE §2), the larger ones the brighter; with this halo a blob widens past one
  // gray level of the real frames (28 DN) beyond E ~ 6e3 DN px^2 (LEDs nearer than ~1.4 m), and the
  // detector's window sum keeps growing after the core saturates (the decoder needs that to tell a
  // full blob from one whose LED switched during the exposure).
  p.halo_fraction = 0.04;
  p.halo_sigma_px = 1.2;
  // A choice matched to the detection range: an on-axis LED at 15 m (1 ms, on_fraction 1) has
  // E = 12000 / 225 = 53 DN px^2, peak 50 DN when centred on a pixel (threshold 40), so it is found
  // at 15 m when it falls near a pixel centre (35 % of sub-pixel positions), at 12 m in 85 %, and
  // always within ~10 m (REFERENCE §2: range 15 m, 10 m recommended, one marker beyond ~12 m).
  // Saturated (>= 255 DN) radius: 0.72 px at 1 m, 0.61 px at 2 m (the reference plugin's blob
  // radius sqrt(I / pi): 3.2 px and 1.7 px; see docs/uvdar.md).
  p.led_energy_1m_dn = 12000.0;
  // An assumption: the airframe is darker than the scene (irrelevant while the background is 0).
  p.body_level = 0.5;
  return p;
}

double led_energy_dn(const RenderParams& p, double distance_m, double relative_intensity, double on_fraction) {
  const double d_m = std::max(distance_m, kMinLedDistance_m);
  return p.led_energy_1m_dn * relative_intensity / (d_m * d_m) * (p.exposure_s / kReferenceExposure_s) * on_fraction;
}

double blob_peak_dn(const RenderParams& p, double energy_dn) {
  const double f = std::erf(1.0 / (2.0 * std::sqrt(2.0) * p.psf_sigma_px));
  const double g = std::erf(1.0 / (2.0 * std::sqrt(2.0) * p.halo_sigma_px));
  return energy_dn * ((1.0 - p.halo_fraction) * f * f + p.halo_fraction * g * g);
}

double blob_window_sum_dn(const RenderParams& p, double energy_dn) {
  // Fractions of a centred Gaussian's energy on the centre pixel's axis interval and beside it.
  const double s = std::sqrt(2.0) * p.psf_sigma_px;
  const double centre = std::erf(0.5 / s);                       // [-0.5, 0.5]
  const double side = 0.5 * (std::erf(1.5 / s) - std::erf(0.5 / s));  // [0.5, 1.5]
  const double top = std::max(0.0, 255.0 - p.background_dn);
  const double shares[3] = {centre, side, side};
  double sum = 0.0;
  for (double a : shares)
    for (double b : shares) sum += std::min(top, (1.0 - p.halo_fraction) * energy_dn * a * b);
  // The halo is faint and wide: nearly all of it lands in the detector's 7 x 7 window, unsaturated.
  return sum + p.halo_fraction * energy_dn;
}

Renderer::Renderer(const RenderParams& params, world::Rng& seed_rng) : params_(params) {
  check_params(params_);
  static std::atomic<std::uint64_t> renderers{0};
  id_ = ++renderers;
  // The background pool: background + read noise, and the body's version of the same draws.
  const std::size_t n = static_cast<std::size_t>(params_.width_px) * static_cast<std::size_t>(params_.height_px);
  pool_extra_ = kPoolExtra;
  noise_pool_.resize(n + pool_extra_);
  body_pool_.resize(n + pool_extra_);
  const double body_dn = params_.background_dn * params_.body_level;
  for (std::size_t i = 0; i < noise_pool_.size(); ++i) {
    const double noise_dn = params_.read_noise_dn > 0.0 ? params_.read_noise_dn * seed_rng.normal() : 0.0;
    noise_pool_[i] = quantize(params_.background_dn + noise_dn);
    body_pool_[i] = quantize(body_dn + noise_dn);
  }
  flat_ = std::all_of(noise_pool_.begin(), noise_pool_.end(), [&](std::uint8_t v) { return v == noise_pool_[0]; }) &&
          std::all_of(body_pool_.begin(), body_pool_.end(), [&](std::uint8_t v) { return v == body_pool_[0]; });
}

void Renderer::render(const std::vector<Blob>& blobs, const std::vector<Disk>& disks, const std::uint8_t* mask,
                      world::Rng& rng, std::vector<std::uint8_t>& out) const {
  const std::size_t n = static_cast<std::size_t>(params_.width_px) * static_cast<std::size_t>(params_.height_px);
  if (out.size() != n) out.resize(n);
  fill_background(mask, rng, out.data());
  draw(blobs, disks, mask, rng, out.data(), nullptr);
}

void Renderer::render(const std::vector<Blob>& blobs, const std::vector<Disk>& disks, const std::uint8_t* mask,
                      world::Rng& rng, FrameBuffer& out) const {
  const int w = params_.width_px;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(params_.height_px);
  std::uint8_t* o = nullptr;
  if (flat_ && out.renderer_ == id_ && out.mask_ == mask && out.pixels_.size() == n) {
    // Only the last frame's windows differ from the background; the offset is drawn all the same.
    rng.next();
    o = out.pixels_.data();
    const std::uint8_t bg = noise_pool_[0], body = body_pool_[0];
    for (const Window& win : out.drawn_)
      for (int r = win.r0; r <= win.r1; ++r) {
        const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(r) * w;
        for (int c = win.c0; c <= win.c1; ++c) o[row + c] = mask == nullptr || mask[row + c] != 0 ? bg : body;
      }
  } else {
    if (out.pixels_.size() != n) out.pixels_.resize(n);
    o = out.pixels_.data();
    fill_background(mask, rng, o);
  }
  out.drawn_.clear();
  out.mask_ = mask;
  out.renderer_ = id_;
  draw(blobs, disks, mask, rng, o, &out.drawn_);
}

void Renderer::fill_background(const std::uint8_t* mask, world::Rng& rng, std::uint8_t* o) const {
  // The pool from a random offset; the own body where the mask is 0.
  const std::size_t n = static_cast<std::size_t>(params_.width_px) * static_cast<std::size_t>(params_.height_px);
  const std::size_t offset = static_cast<std::size_t>(rng.next() % (pool_extra_ + 1));
  const std::uint8_t* pool = noise_pool_.data() + offset;
  if (mask == nullptr) {
    std::memcpy(o, pool, n);
  } else {
    blend_body(o, mask, pool, body_pool_.data() + offset, n);
  }
}

void Renderer::draw(const std::vector<Blob>& blobs, const std::vector<Disk>& disks, const std::uint8_t* mask,
                    world::Rng& rng, std::uint8_t* o, std::vector<PixelWindow>* drawn) const {
  if (blobs.empty() && disks.empty()) return;
  const int w = params_.width_px;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(params_.height_px);
  // 1. The expected signal of every blob and disk, summed in the thread's scratch frame (all zero
  //    between calls: step 2 resets every pixel it touches, and it touches every pixel step 1 did).
  thread_local std::vector<float> acc;
  if (acc.size() < n) acc.resize(n, 0.0f);
  float* a = acc.data();
  for (const Blob& b : blobs) add_blob(b, params_, a);
  for (const Disk& d : disks) add_disk(d, params_, a);

  // 2. Noise and quantization, once per touched pixel, in a fixed order (blobs, then disks).
  const PixelNoise noise{params_.background_dn, params_.read_noise_dn * params_.read_noise_dn, params_.gain_dn_per_e};
  auto draw_one = [&](const Window& win) {
    if (win.empty()) return;
    draw_window(win, w, a, mask, noise, rng, o);
    if (drawn != nullptr) drawn->push_back(win);
  };
  for (const Blob& b : blobs) draw_one(blob_window(b, params_));
  for (const Disk& d : disks) draw_one(disk_window(d, params_));
}

}  // namespace uvswarm::uvdar
