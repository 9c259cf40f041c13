#!/usr/bin/env python3
"""Writes the binary seeds of corpus/{detector,blink_decoder,extraction}/ (the YAML and text seeds are
the project's own files). The targets read their input with clang's FuzzedDataProvider: ConsumeBytes
from the front, every number from the back (the last byte first), so a seed is the image bytes
followed by its numbers in reverse. Run from anywhere: python3 tests/fuzz/make_seeds.py"""
import math
import os
import struct

CORPUS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


class Seed:
    """Builds a FuzzedDataProvider input: `front` bytes, then numbers consumed from the back."""

    def __init__(self):
        self.front = bytearray()
        self.back = []  # bytes in consumption order (the input's last byte first)

    def integral(self, lo, hi, v):  # ConsumeIntegralInRange(lo, hi) returning v
        span, off = hi - lo, v - lo
        n = 0
        while n < 8 and (span >> (8 * n)) > 0:
            n += 1
        self.back += [(off >> (8 * (n - 1 - i))) & 0xFF for i in range(n)]

    def boolean(self, v):
        self.back.append(1 if v else 0)

    def real(self, lo, hi, v):  # ConsumeFloatingPointInRange<double>(lo, hi), hi - lo finite
        p = min(max((v - lo) / (hi - lo), 0.0), 1.0)
        self.integral(0, 2**64 - 1, int(p * (2**64 - 1)))

    def write(self, path):
        with open(path, "wb") as f:
            f.write(bytes(self.front) + bytes(reversed(self.back)))


def detector_seed(path, w, h, pad, blobs):
    s = Seed()
    for lo, hi, v in [(1, 255, 40), (0, 32, 1), (0, 256, 150)]:
        s.integral(lo, hi, v)
    s.real(0.0, 100.0, 25.0)
    s.real(0.0, 20.0, 2.0)
    s.integral(0, 200, 100)
    s.integral(1, 800, w)
    s.integral(1, 500, h)
    s.integral(0, 64, pad)
    s.boolean(False)  # no mask
    s.integral(0, 64, 0)
    stride = w + pad
    img = bytearray(8 for _ in range((h - 1) * stride + w))
    for (bx, by, peak, sigma) in blobs:
        for r in range(h):
            for c in range(w):
                v = peak * math.exp(-((c - bx) ** 2 + (r - by) ** 2) / (2 * sigma**2))
                img[r * stride + c] = min(255, img[r * stride + c] + int(v))
    s.front = img
    s.write(path)


def blink_seed(path, frames):
    s = Seed()
    s.boolean(False)  # frequency codebook
    s.integral(2, 64, 24)
    s.integral(1, 24, 16)
    for k in range(frames):
        pts = []
        if k % 2 == 0:  # period 2
            pts.append((100.0 + 0.5 * k, 200.0))
        if (k // 2) % 2 == 0:  # period 4
            pts.append((300.0, 100.0 + 0.3 * k))
        if k == frames // 2:
            s.integral(-1, 250, -1)  # a lost frame
            continue
        s.integral(-1, 250, len(pts))
        for x, y in pts:
            s.integral(0, 15, 1)  # plausible pixels
            s.integral(0, 7520, int(x * 10))
            s.integral(0, 4800, int(y * 10))
            s.integral(0, 255, 200)
            s.integral(0, 20000, 3000)
    s.write(path)


def extraction_seed(path, beams, ranges):
    s = Seed()
    plausible = [(-math.pi, math.pi, -math.pi), (0.0, 0.1, 2 * math.pi / beams), (0.0, 1.0, 0.15),
                 (1.0, 30.0, 14.0), (-0.5, 0.5, 0.0), (-0.5, 0.5, 0.0), (0.0, 10.0, 5.0)]
    for lo, hi, v in plausible:
        s.integral(0, 7, 1)
        s.real(lo, hi, v)
    s.integral(0, 4, 0)  # no neighbors
    s.integral(0, 4000, beams)
    for r in ranges:
        s.boolean(False)
        s.integral(0, 3000, min(3000, int(round(r * 100))))
    s.write(path)


def ray_circle(theta, cx, cy, radius):
    dx, dy = math.cos(theta), math.sin(theta)
    b = dx * cx + dy * cy
    disc = b * b - (cx * cx + cy * cy - radius * radius)
    if disc < 0:
        return math.inf
    t = b - math.sqrt(disc)
    return t if t > 0 else math.inf


def main():
    for d in ("detector", "blink_decoder", "extraction"):
        os.makedirs(os.path.join(CORPUS, d), exist_ok=True)
    detector_seed(os.path.join(CORPUS, "detector", "blobs_64x48.bin"), 64, 48, 0,
                  [(20, 20, 200, 1.2), (40, 30, 120, 1.0)])
    detector_seed(os.path.join(CORPUS, "detector", "strided_96x64.bin"), 96, 64, 7,
                  [(30, 30, 255, 2.0), (70, 20, 90, 0.8)])
    blink_seed(os.path.join(CORPUS, "blink_decoder", "two_markers.bin"), 60)
    beams = 360
    ranges = []
    for i in range(beams):
        th = -math.pi + i * 2 * math.pi / beams
        r = min(ray_circle(th, 3.0, 1.0, 0.3), ray_circle(th, -2.0, -3.0, 0.2))
        if math.cos(th) < -0.2:  # a wall at x = -4 m
            r = min(r, -4.0 / math.cos(th))
        ranges.append(r if r < 29.0 else 30.0)
    extraction_seed(os.path.join(CORPUS, "extraction", "trunks_and_wall.bin"), beams, ranges)


if __name__ == "__main__":
    main()
