// Blink signals: how each UAV's markers identify it without communication.
//
// Every LED of one UAV blinks the same cyclic binary sequence, one bit per bit period (the bit rate
// equals the cameras' frame rate, 60 Hz by default, so one frame samples one bit). Two families:
//
//  * frequency mode (the paper's): a square wave of period P bits, on for the first ceil(P/2) bits:
//    at 60 bit/s the periods 2, 3, 4, 5, 6, 8, 10 give 30, 20, 15, 12, 10, 7.5, 6 Hz (7 IDs).
//    Over a 24-frame window any two differ, at the best alignment, in >= 6 of 24 frames
//    (tests/uvdar/blink_test.cpp computes it).
//  * binary mode: 14 sequences of period 15 with
//      - cyclic Hamming distance >= 4 between any two codes at *every* relative shift (a decoder that
//        sees an unknown phase still tells them apart with one wrong bit),
//      - every non-trivial cyclic shift of a code differs from the code in >= 4 bits (good cyclic
//        autocorrelation: the phase is unambiguous, so the decoder can predict the next bit),
//      - balanced (7 or 8 ones of 15) and no run of equal bits longer than 3 (a marker is never
//        dark for more than 3 frames: the image tracker keeps it at 6 px/frame),
//    chosen by a deterministic greedy search over the binary necklaces of length 15
//    (binary_codebook() runs it; the test checks every property above). Why not a classical family:
//    m-sequences have ideal autocorrelation but only 2 exist of period 15 (and Gold families need
//    period 31: half a second per ID at 60 fps, with dark runs of 5 frames); small Kasami sets of
//    period 15 have 4 members. We need >= 12 IDs within a quarter second.
//
// Time: LED bit k of a UAV spans [phase_s + k / bit_rate, phase_s + (k + 1) / bit_rate); phase_s is
// the UAV's own clock offset (unknown to the others).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uvswarm::uvdar {

enum class BlinkMode { kFrequency, kBinary };

std::string to_string(BlinkMode mode);

struct Codebook {
  BlinkMode mode = BlinkMode::kBinary;
  double bit_rate_hz = 60.0;                   ///< Bits per second (= camera frames per second), Hz.
  std::vector<std::vector<std::uint8_t>> codes;  ///< codes[id]: one period of 0/1 bits.

  int size() const { return static_cast<int>(codes.size()); }
  /// Bit of code `id` at bit index k (cyclic; any k).
  bool bit(int id, long k) const;
  /// Blink frequency of code `id` in frequency mode (bit_rate / period), Hz; 0 in binary mode.
  double frequency_hz(int id) const;
  /// Fraction of [t0_s, t1_s] during which an LED blinking code `id` with clock offset `phase_s`
  /// is on (t1_s > t0_s); a bit edge inside the interval gives a value strictly between 0 and 1.
  double on_fraction(int id, double phase_s, double t0_s, double t1_s) const;
};

/// The frequency family: one square wave per period in `periods_bits` (default 2,3,4,5,6,8,10).
Codebook frequency_codebook(double bit_rate_hz = 60.0, const std::vector<int>& periods_bits = {2, 3, 4, 5, 6, 8, 10});

/// The binary family described above (14 codes of period 15).
Codebook binary_codebook(double bit_rate_hz = 60.0);

/// Smallest Hamming distance between code a and code b over all relative cyclic shifts, compared
/// over `window` consecutive bits (a != b), or between a and its non-trivial shifts (a == b).
int cyclic_distance(const Codebook& book, int a, int b, int window);

}  // namespace uvswarm::uvdar
