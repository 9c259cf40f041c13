// Blink decoding: which UAV does each bright point belong to?
//
// The decoder follows every bright point of one camera from frame to frame and reads its blink
// signal, one bit per frame (a frame with the point = 1, without = 0), then matches the last
// `window_frames` bits against every code of the codebook at every cyclic phase (blink.hpp).
//
// Time-position association (the part that must survive 6 px/frame): each point track keeps a
// constant-velocity prediction in the image, advanced every frame whether the point was seen or not
// (a blinking marker is dark for up to 3 frames in binary mode, 5 at the lowest frequency); points
// are assigned to tracks greedily by distance to the prediction within a gate that grows with the
// dark frames. A new track takes the image velocity of the nearest established track (markers of
// one UAV move together in the image), so its first prediction is already right at high speed.
// Partial blobs (a bit edge inside the exposure): a point dimmer than `off_level_fraction` of the
// track's usual brightness counts as 0, one between that and `on_level_fraction` is an *erasure*
// (unknown bit, left out of every comparison), brighter is 1; each still updates the position.
// Without erasures, an emitter whose LED clock puts its bit edges in the middle of the observer's
// exposure (a fixed phase: both run at 60 Hz) reads every transition as "on" and is never decoded.
//
// Edge-aligned emitters: every UAV's LED clock and camera run at the same rate, so a pair whose
// offsets put the emitter's bit edges in the middle of the observer's exposures stays that way: every
// transition frame shows a half-bright blob, and a code made mostly of transitions leaves too few
// known bits to decode. Such a history is evidence, not noise: when the hard reading above fails
// and the track has half-bright frames, it is matched a second way (classify_edges): half-bright
// frames where the code changes bit, crisp frames reading the code where it does not. A point that
// does not blink has no half-bright frames; one that flickers at random misses the edges.
//
// Siblings: a marker that is faint (missed frames corrupt its history) or was just found gets the ID
// of a decoded marker nearby that blinks in step with it (the other markers of the same UAV).
//
// Classification: best and second-best code by the smallest Hamming distance over all phases; the
// ID is accepted when the best distance is <= max_errors and the second-best is at least
// `min_margin` further; confidence = (second - best) / bits. Non-blinking points (the sun's
// reflections) are far from every balanced code and never get an ID.
//
// Cost: O(points x tracks) association (both <= max_points), and codes x phases popcounts per track.
// No allocation once warm (vectors keep their capacity).
#pragma once

#include <cstdint>
#include <vector>

#include "uvswarm/uvdar/blink.hpp"
#include "uvswarm/uvdar/detector.hpp"

namespace uvswarm::uvdar {

struct DecoderParams {
  int window_frames = 24;          ///< Bits compared with the codebook, frames (2..64).
  int min_frames = 16;             ///< No ID before a track has this many frames, frames (<= window).
  int max_errors = 2;              ///< Largest accepted Hamming distance to the best code, bits.
  int min_margin = 2;              ///< Second-best code must be this much further, bits (>= 1).
  int max_misses = 6;              ///< A track not seen for more frames than this is dropped.
  double gate_px = 3.0;            ///< Association gate of a track with a velocity estimate, px.
  double gate_new_px = 9.0;        ///< Gate of a track seen once and with no borrowed velocity, px.
  double gate_growth_px = 1.0;     ///< Added to the gate per dark frame, px.
  double borrow_radius_px = 40.0;  ///< New tracks borrow the velocity of an established track this near, px.
  double off_level_fraction = 0.25;  ///< Hits dimmer than this fraction of the track's on-level read as 0.
  double on_level_fraction = 0.75;   ///< Hits at least this bright read as 1; in between: erasure.
  double position_gain = 0.8;      ///< Weight of the measurement in the position update, (0, 1].
  double velocity_gain = 0.4;      ///< Weight of the innovation in the velocity update, (0, 1].
  int max_tracks = 200;            ///< More points than this are ignored, count.
  /// Sibling rule: the markers of one UAV blink in step. A track without an ID takes the ID of a
  /// decoded track within this distance whose blink history agrees with its own over the last
  /// `sibling_min_overlap` or more frames with at most `sibling_max_distance` differing bits, px.
  double sibling_radius_px = 80.0;
  int sibling_min_overlap = 8;     ///< Frames, (<= window).
  int sibling_max_distance = 0;    ///< Bits.
  int sibling_min_each = 3;        ///< The overlap must hold at least this many ones and this many zeros, bits.
};

/// One followed bright point.
struct MarkerTrack {
  double x_px = 0.0, y_px = 0.0;    ///< Position estimate at the latest frame, px.
  double vx_px = 0.0, vy_px = 0.0;  ///< Image velocity, px/frame.
  std::uint64_t bits = 0;           ///< Blink history, bit 0 = latest frame.
  std::uint64_t known = 0;          ///< Which bits of `bits` are known (0: erasure or before the track).
  std::uint64_t partial = 0;        ///< Frames whose point was half-bright (the erasures among the hits).
  int frames = 0;                   ///< Frames since the track began (history length).
  int hits = 0;                     ///< Frames with a point.
  int misses = 0;                   ///< Consecutive frames without a point.
  bool seen = false;                ///< A point was assigned in the latest frame.
  bool velocity_known = false;      ///< Velocity measured or borrowed.
  double on_level = 0.0;            ///< Typical brightness when on (Point::sum, else peak).
  int id = -1;                      ///< Decoded ID (-1: none yet / rejected).
  double confidence = 0.0;          ///< (second-best - best distance) / bits, [0, 1].
  int best_distance = 0;            ///< Hamming distance to the decoded code.
};

class BlinkDecoder {
 public:
  BlinkDecoder(Codebook book, DecoderParams params = {});

  /// Processes one camera frame's detected points (in any order).
  void push(const std::vector<Point>& points);

  /// A frame that was taken but lost (a gap in the camera's timestamps): every track advances its
  /// prediction and records an unknown bit, so that the blink histories stay aligned with time.
  void push_lost_frame();

  /// Current tracks (those alive after the latest push).
  const std::vector<MarkerTrack>& tracks() const { return tracks_; }

  const Codebook& codebook() const { return book_; }
  const DecoderParams& params() const { return params_; }
  void reset() { tracks_.clear(); }

  /// Classifies a blink history of `n` bits (bit 0 latest). Returns the ID or -1; fills the
  /// distances and confidence. Exposed for tests and benchmarks.
  /// `known` marks the bits that count (default: all n).
  int classify(std::uint64_t bits, int n, int* best_distance, double* confidence,
               std::uint64_t known = ~std::uint64_t{0}) const;

  /// Classifies a history read with every bit edge inside the exposure (see "Edge-aligned
  /// emitters" above): `partial` frames are expected exactly where the code changes bit, and the
  /// crisp frames (`known`) elsewhere must read the code. Same outputs as classify().
  int classify_edges(std::uint64_t bits, std::uint64_t known, std::uint64_t partial, int n, int* best_distance,
                     double* confidence) const;

 private:
  void classify_track(MarkerTrack& t) const;
  void mark_unseen(MarkerTrack& t, bool bit_known);  // No point this frame: a 0 (known) or an erasure.
  void drop_lost_tracks();                            // Tracks unseen for more than max_misses frames.

  Codebook book_;
  DecoderParams params_;
  std::vector<std::uint64_t> patterns_;  // patterns_[offset_[k] + phase]: code k ending at phase.
  std::vector<std::uint64_t> edges_;     // edges_[j]: frames of patterns_[j] whose bit differs from the previous.
  std::vector<int> offset_;
  std::vector<MarkerTrack> tracks_;
  struct Pair { double d2; int track; int point; };
  std::vector<Pair> pairs_;
  std::vector<char> point_used_, track_hit_;
};

}  // namespace uvswarm::uvdar
