#!/usr/bin/python3
"""Where in the image the blink decoder loses close neighbors: the share of a close neighbor's lit
markers that the observer decoded, by image region.

usage: tools/decode_by_region.py [--range R] RUN_DIR...   (RUN_DIR from `uvswarm run ... --out RUN_DIR`
       at a UVDAR level, or a campaign's DIR/runs/NNN)

From uv.csv (kind 1: a lit marker of the truth's frame with its UAV's code; kind 0: a marker the
observer's decoder saw lit, id -1 when not decoded) and trajectories.csv. A kind-1 marker of a UAV
within R m (default 3) of an airborne observer (above 2 m) counts as decoded when a kind-0 marker
with the same id lies within 3 px of it in the same camera. Prints, per region of 80 rows x 188
columns of the 752 x 480 image, the markers and the share decoded.
"""
import collections
import csv
import math
import sys

ROWS_PX, COLS_PX, MATCH_PX, MIN_OBSERVER_Z_M = 80, 188, 3.0, 2.0


def regions(run_dirs, range_m):
    """{(row0, col0): [markers, decoded]} over the runs."""
    out = collections.defaultdict(lambda: [0, 0])
    for d in run_dirs:
        pos = {}
        with open(d + '/trajectories.csv') as f:
            for r in csv.DictReader(f):
                pos[(round(float(r['t_s']), 1), int(r['agent']))] = (float(r['x_m']), float(r['y_m']), float(r['z_m']))
        frames = collections.defaultdict(list)
        with open(d + '/uv.csv') as f:
            for r in csv.DictReader(f):
                frames[(r['t_s'], r['observer'], r['camera'])].append(
                    (int(r['kind']), float(r['x_px']), float(r['y_px']), int(r['id'])))
        for (t, observer, _), markers in frames.items():
            t_s = round(float(t), 1)
            p_obs = pos.get((t_s, int(observer)))
            if p_obs is None or p_obs[2] < MIN_OBSERVER_Z_M:
                continue
            seen = [(x, y, i) for k, x, y, i in markers if k == 0 and i >= 0]
            for kind, x, y, uav in markers:
                p = pos.get((t_s, uav))
                if kind != 1 or p is None or math.dist(p_obs, p) > range_m:
                    continue
                cell = out[(int(y // ROWS_PX) * ROWS_PX, int(x // COLS_PX) * COLS_PX)]
                cell[0] += 1
                cell[1] += any(i == uav and abs(sx - x) < MATCH_PX and abs(sy - y) < MATCH_PX for sx, sy, i in seen)
    return out


def main(argv):
    range_m = 3.0
    if argv[:1] == ['--range']:
        range_m, argv = float(argv[1]), argv[2:]
    if not argv:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    for (row, col), (n, decoded) in sorted(regions(argv, range_m).items()):
        print('rows %3d-%3d  cols %3d-%3d  markers %6d  decoded %.2f' % (row, row + ROWS_PX - 1, col, col + COLS_PX - 1,
                                                                     n, decoded / n))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
