#include "uvswarm/uvdar/decoder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::uvdar {

namespace {
// How bright a point is: its window sum when the detector gave one (it grows past saturation),
// else its peak.
double brightness(const Point& p) { return p.sum > 0.0 ? p.sum : static_cast<double>(p.peak); }
}  // namespace

// The code matching below is a few hundred popcounts per track and frame; x86-64's baseline has no
// popcount instruction, so these functions also get a popcnt build, chosen at load time (same results).
#if defined(__x86_64__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define UVSWARM_HAVE_CLONES 1
#endif
#endif
#if defined(UVSWARM_HAVE_CLONES)
#define UVSWARM_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define UVSWARM_POPCNT_CLONES
#endif

BlinkDecoder::BlinkDecoder(Codebook book, DecoderParams params) : book_(std::move(book)), params_(params) {
  UVSWARM_CHECK(book_.size() > 0, "a non-empty codebook");
  UVSWARM_CHECK(params_.window_frames >= 2 && params_.window_frames <= 64, "window of 2..64 frames");
  UVSWARM_CHECK(params_.min_frames >= 1 && params_.min_frames <= params_.window_frames, "min_frames in 1..window");
  UVSWARM_CHECK(params_.min_margin >= 1 && params_.max_errors >= 0 && params_.max_misses >= 0, "decoder limits");
  // Pattern of code k "ending" at phase s: bit i (i frames ago) = code bit (s - i).
  for (int k = 0; k < book_.size(); ++k) {
    offset_.push_back(static_cast<int>(patterns_.size()));
    const long period = static_cast<long>(book_.codes[static_cast<std::size_t>(k)].size());
    for (long s = 0; s < period; ++s) {
      std::uint64_t p = 0;
      std::uint64_t e = 0;
      for (int i = 0; i < 64; ++i) {
        if (book_.bit(k, s - i)) p |= std::uint64_t{1} << i;
        if (book_.bit(k, s - i) != book_.bit(k, s - i - 1)) e |= std::uint64_t{1} << i;
      }
      patterns_.push_back(p);
      edges_.push_back(e);
    }
  }
  offset_.push_back(static_cast<int>(patterns_.size()));
  tracks_.reserve(static_cast<std::size_t>(params_.max_tracks));
  pairs_.reserve(1024);
  // Scratch sized for the busiest frames up front, so no frame allocates (a new maximum of points would).
  track_hit_.reserve(static_cast<std::size_t>(params_.max_tracks));
  point_used_.reserve(1024);
}

UVSWARM_POPCNT_CLONES int BlinkDecoder::classify(std::uint64_t bits, int n, int* best_distance, double* confidence,
                           std::uint64_t known) const {
  n = std::min(n, params_.window_frames);
  const std::uint64_t mask = (n >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1)) & known;
  n = __builtin_popcountll(mask);  // Bits that count.
  int best = std::numeric_limits<int>::max(), second = std::numeric_limits<int>::max(), best_id = -1;
  for (int k = 0; k + 1 < static_cast<int>(offset_.size()); ++k) {
    int d = std::numeric_limits<int>::max();
    for (int j = offset_[static_cast<std::size_t>(k)]; j < offset_[static_cast<std::size_t>(k) + 1]; ++j)
      d = std::min(d, __builtin_popcountll((bits ^ patterns_[static_cast<std::size_t>(j)]) & mask));
    if (d < best) {
      second = best;
      best = d;
      best_id = k;
    } else if (d < second) {
      second = d;
    }
  }
  if (second == std::numeric_limits<int>::max()) second = n;  // One-code book: margin against "no code".
  if (best_distance) *best_distance = best;
  const int margin = second - best;
  if (confidence) *confidence = n > 0 ? std::max(0.0, static_cast<double>(margin) / n) : 0.0;
  if (best > params_.max_errors || margin < params_.min_margin) return -1;
  return best_id;
}

UVSWARM_POPCNT_CLONES int BlinkDecoder::classify_edges(std::uint64_t bits, std::uint64_t known, std::uint64_t partial, int n,
                                 int* best_distance, double* confidence) const {
  n = std::min(n, params_.window_frames);
  const std::uint64_t window = n >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1);
  partial &= window & ~known;
  known &= window;
  const std::uint64_t observed = known | partial;
  n = __builtin_popcountll(observed);
  int best = std::numeric_limits<int>::max(), second = std::numeric_limits<int>::max(), best_id = -1;
  for (int k = 0; k + 1 < static_cast<int>(offset_.size()); ++k) {
    int d = std::numeric_limits<int>::max();
    for (int j = offset_[static_cast<std::size_t>(k)]; j < offset_[static_cast<std::size_t>(k) + 1]; ++j) {
      const std::uint64_t e = edges_[static_cast<std::size_t>(j)];
      // Wrong: a crisp frame on an edge, a half-bright one off the edges, a crisp bit off the code.
      const std::uint64_t wrong = (e & known) | (~e & partial) | (~e & known & (bits ^ patterns_[static_cast<std::size_t>(j)]));
      d = std::min(d, __builtin_popcountll(wrong & observed));
    }
    if (d < best) {
      second = best;
      best = d;
      best_id = k;
    } else if (d < second) {
      second = d;
    }
  }
  if (second == std::numeric_limits<int>::max()) second = n;
  if (best_distance) *best_distance = best;
  const int margin = second - best;
  if (confidence) *confidence = n > 0 ? std::max(0.0, static_cast<double>(margin) / n) : 0.0;
  if (best > params_.max_errors || margin < params_.min_margin) return -1;
  return best_id;
}

void BlinkDecoder::classify_track(MarkerTrack& t) const {
  const int n = std::min(t.frames, params_.window_frames);
  const std::uint64_t window = n >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1);
  t.id = -1;
  t.confidence = 0.0;
  if (t.frames < params_.min_frames) return;
  const int quota = params_.min_frames * 3 / 4;
  if (__builtin_popcountll(t.known & window) >= quota)
    t.id = classify(t.bits, t.frames, &t.best_distance, &t.confidence, t.known);
  // The hard reading failed or had too few known bits: an edge-aligned emitter?
  if (t.id < 0 && __builtin_popcountll(t.partial & window) >= 2 &&
      __builtin_popcountll((t.known | t.partial) & window) >= quota)
    t.id = classify_edges(t.bits, t.known, t.partial, t.frames, &t.best_distance, &t.confidence);
}

void BlinkDecoder::mark_unseen(MarkerTrack& t, bool bit_known) {
  t.bits <<= 1;
  t.known = (t.known << 1) | (bit_known ? 1u : 0u);
  t.partial <<= 1;
  ++t.frames;
  ++t.misses;
  t.seen = false;
}

void BlinkDecoder::drop_lost_tracks() {
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const MarkerTrack& t) { return t.misses > params_.max_misses; }),
                tracks_.end());
}

void BlinkDecoder::push_lost_frame() {
  for (auto& t : tracks_) {
    t.x_px += t.vx_px;
    t.y_px += t.vy_px;
    mark_unseen(t, false);  // Unknown: the frame never arrived.
  }
  drop_lost_tracks();
  for (auto& t : tracks_) classify_track(t);
}

void BlinkDecoder::push(const std::vector<Point>& points) {
  const int np = std::min(static_cast<int>(points.size()), params_.max_tracks);
  // 1. Predict every track to this frame.
  for (auto& t : tracks_) {
    t.x_px += t.vx_px;
    t.y_px += t.vy_px;
  }
  // 2. Candidate (track, point) pairs within each track's gate, nearest first.
  pairs_.clear();
  for (int ti = 0; ti < static_cast<int>(tracks_.size()); ++ti) {
    const MarkerTrack& t = tracks_[static_cast<std::size_t>(ti)];
    const double gate = (t.velocity_known ? params_.gate_px : params_.gate_new_px) + params_.gate_growth_px * t.misses;
    const double g2 = gate * gate;
    for (int j = 0; j < np; ++j) {
      const double dx = points[static_cast<std::size_t>(j)].x_px - t.x_px, dy = points[static_cast<std::size_t>(j)].y_px - t.y_px;
      const double d2 = dx * dx + dy * dy;
      if (d2 <= g2) pairs_.push_back({d2, ti, j});
    }
  }
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) {
    return a.d2 != b.d2 ? a.d2 < b.d2 : (a.track != b.track ? a.track < b.track : a.point < b.point);
  });
  point_used_.assign(static_cast<std::size_t>(np), 0);
  track_hit_.assign(tracks_.size(), 0);
  const double a = params_.position_gain, b = params_.velocity_gain;
  for (const Pair& pr : pairs_) {
    if (point_used_[static_cast<std::size_t>(pr.point)] || track_hit_[static_cast<std::size_t>(pr.track)]) continue;
    point_used_[static_cast<std::size_t>(pr.point)] = 1;
    track_hit_[static_cast<std::size_t>(pr.track)] = 1;
    MarkerTrack& t = tracks_[static_cast<std::size_t>(pr.track)];
    const Point& z = points[static_cast<std::size_t>(pr.point)];
    const double rx = z.x_px - t.x_px, ry = z.y_px - t.y_px;
    if (!t.velocity_known) {
      // Second sighting: the velocity is the displacement over the frames since the first one.
      const double frames = static_cast<double>(t.misses + 1);
      t.vx_px += rx / frames;
      t.vy_px += ry / frames;
      t.x_px = z.x_px;
      t.y_px = z.y_px;
      t.velocity_known = true;
    } else {
      const double frames = static_cast<double>(t.misses + 1);
      t.x_px += a * rx;
      t.y_px += a * ry;
      t.vx_px += b * rx / frames;
      t.vy_px += b * ry / frames;
    }
    const double level = brightness(z);
    const bool on = t.on_level <= 0.0 || level >= params_.on_level_fraction * t.on_level;
    const bool off = !on && level < params_.off_level_fraction * t.on_level;
    // Fast up, slow down: a track that began on a half-bright frame must not learn that as "on".
    if (level > t.on_level) t.on_level = t.on_level <= 0.0 ? level : 0.5 * (t.on_level + level);
    else if (on) t.on_level = 0.8 * t.on_level + 0.2 * level;
    t.bits = (t.bits << 1) | (on ? 1u : 0u);
    t.known = (t.known << 1) | ((on || off) ? 1u : 0u);
    t.partial = (t.partial << 1) | ((on || off) ? 0u : 1u);
    ++t.frames;
    ++t.hits;
    t.misses = 0;
    t.seen = true;
  }
  // 3. Tracks without a point this frame: a 0 bit; drop the long-lost ones.
  for (std::size_t ti = 0; ti < tracks_.size(); ++ti)
    if (!track_hit_[ti]) mark_unseen(tracks_[ti], true);  // A dark frame: a known 0.
  drop_lost_tracks();
  // 4. New tracks for the points nobody claimed.
  const std::size_t established = tracks_.size();
  for (int j = 0; j < np; ++j) {
    if (point_used_[static_cast<std::size_t>(j)] || static_cast<int>(tracks_.size()) >= params_.max_tracks) continue;
    const Point& z = points[static_cast<std::size_t>(j)];
    MarkerTrack t;
    t.x_px = z.x_px;
    t.y_px = z.y_px;
    t.bits = 1;
    t.known = 1;
    t.frames = 1;
    t.hits = 1;
    t.seen = true;
    t.on_level = brightness(z);
    double best = params_.borrow_radius_px * params_.borrow_radius_px;
    for (std::size_t k = 0; k < established; ++k) {
      const MarkerTrack& o = tracks_[k];
      if (!o.velocity_known || o.hits < 3) continue;
      const double dx = o.x_px - z.x_px, dy = o.y_px - z.y_px, d2 = dx * dx + dy * dy;
      if (d2 < best) {
        best = d2;
        t.vx_px = o.vx_px;
        t.vy_px = o.vy_px;
        t.velocity_known = true;
      }
    }
    tracks_.push_back(t);
  }
  for (auto& t : tracks_) classify_track(t);
  // 5. Siblings: undecoded tracks blinking in step with a decoded one nearby take its ID.
  const double r2 = params_.sibling_radius_px * params_.sibling_radius_px;
  for (auto& t : tracks_) {
    if (t.id >= 0 || t.frames < params_.sibling_min_overlap) continue;
    int best_id = -1, best_d = params_.sibling_max_distance + 1, best_n = 0;
    for (const auto& o : tracks_) {
      if (o.id < 0 || &o == &t) continue;
      const double dx = o.x_px - t.x_px, dy = o.y_px - t.y_px;
      if (dx * dx + dy * dy > r2) continue;
      const int n = std::min({t.frames, o.frames, params_.window_frames});
      const std::uint64_t mask = (n >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << n) - 1)) & t.known & o.known;
      const int ones = __builtin_popcountll(t.bits & mask);
      if (__builtin_popcountll(mask) < params_.sibling_min_overlap || ones < params_.sibling_min_each ||
          __builtin_popcountll(mask) - ones < params_.sibling_min_each)
        continue;
      const int d = __builtin_popcountll((t.bits ^ o.bits) & mask);
      if (d > params_.sibling_max_distance) continue;
      if (d < best_d || (d == best_d && n > best_n)) {
        // Two decoded neighbors with different IDs that both fit: ambiguous, take none.
        if (d == best_d && best_id >= 0 && best_id != o.id) {
          best_id = -2;
          continue;
        }
        best_d = d;
        best_n = n;
        best_id = o.id;
      }
    }
    if (best_id >= 0) {
      t.id = best_id;
      t.confidence = 0.0;
      t.best_distance = best_d;
    }
  }
}

}  // namespace uvswarm::uvdar
