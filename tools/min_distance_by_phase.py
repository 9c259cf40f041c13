#!/usr/bin/python3
"""Closest UAV pair of a run, split by phase: "flight" when both UAVs are above 1 m, "low" otherwise
(a take-off or a touch-down; pairs both on the ground are skipped, as is the first 5 s).

usage: tools/min_distance_by_phase.py RUN_DIR...   (RUN_DIR from `uvswarm run ... --out RUN_DIR`)
Prints, per run, the minimum distance of each phase with its time and pair (from trajectories.csv).
"""
import collections
import csv
import math
import sys


def phase_minima(run_dir):
    rows = collections.defaultdict(dict)
    with open(run_dir + '/trajectories.csv') as f:
        for r in csv.DictReader(f):
            rows[float(r['t_s'])][int(r['agent'])] = (float(r['x_m']), float(r['y_m']), float(r['z_m']))
    best = {'flight': (math.inf, 0.0, -1, -1), 'low': (math.inf, 0.0, -1, -1)}
    for t, agents in rows.items():
        if t < 5.0:
            continue
        ids = sorted(agents)
        for a, i in enumerate(ids):
            for j in ids[a + 1:]:
                p, q = agents[i], agents[j]
                if p[2] < 0.05 and q[2] < 0.05:
                    continue
                phase = 'flight' if p[2] > 1.0 and q[2] > 1.0 else 'low'
                d = math.dist(p, q)
                if d < best[phase][0]:
                    best[phase] = (d, t, i, j)
    return best


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    for run_dir in argv[1:]:
        b = phase_minima(run_dir)
        print('%s  flight %.2f m (t %.1f s, UAVs %d-%d)  low %.2f m (t %.1f s, UAVs %d-%d)'
              % ((run_dir,) + b['flight'] + b['low']))


if __name__ == '__main__':
    main(sys.argv)
