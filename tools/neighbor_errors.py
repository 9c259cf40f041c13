#!/usr/bin/python3
"""How wrong each UAV's view of its neighbors was: the per-neighbor 3D error and the ID-confusion rate.

usage: tools/neighbor_errors.py [--by-range] RUN_DIR...   (RUN_DIR from `uvswarm run ... --out RUN_DIR`,
       or a campaign's DIR/runs/NNN)

From neighbors.csv (each estimate beside the truth of its UAV, in the observer's heading frame) and
trajectories.csv (every UAV's true position and heading at the same ticks). An estimate is
**confused** when it lies within 1 m of another UAV than the one its ID names and more than 1 m
from that one: the neighbor is believed where another UAV is. Prints per run and over all runs: the
estimates, the 50th/95th/99th percentile of the 3D error, the share of errors above 2 m, and the
confusion rate. With --by-range, over all runs, the same split by phase ("flying": both UAVs above
1 m; "low": the neighbor at or below 1 m, taking off or landed; "observer low": the observer) and by
the true distance in 3 m bins.
"""
import collections
import csv
import math
import sys

CONFUSION_M = 1.0


def percentile(sorted_values, q):
    if not sorted_values:
        return math.nan
    k = (len(sorted_values) - 1) * q
    lo = math.floor(k)
    hi = min(lo + 1, len(sorted_values) - 1)
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * (k - lo)


def run_errors(run_dir):
    """Every matched estimate of one run: (3D error m, confused, phase, true distance m)."""
    truth = collections.defaultdict(dict)  # t -> agent -> (x, y, z, yaw)
    with open(run_dir + '/trajectories.csv') as f:
        for r in csv.DictReader(f):
            truth[r['t_s']][int(r['agent'])] = (float(r['x_m']), float(r['y_m']), float(r['z_m']), float(r['yaw_rad']))
    out = []
    with open(run_dir + '/neighbors.csv') as f:
        for r in csv.DictReader(f):
            if int(r['agent']) < 0:
                continue
            e = (float(r['x_H_m']), float(r['y_H_m']), float(r['z_H_m']))
            t = (float(r['true_x_H_m']), float(r['true_y_H_m']), float(r['true_z_H_m']))
            err = math.dist(e, t)
            agents = truth.get(r['t_s'], {})
            observer, agent = int(r['observer']), int(r['agent'])
            phase = 'flying'
            if observer in agents and agent in agents:
                phase = ('flying' if agents[observer][2] > 1.0 and agents[agent][2] > 1.0
                         else 'observer low' if agents[observer][2] <= 1.0 else 'low')
            confused = False
            if err > CONFUSION_M and observer in agents:
                obs = agents[observer]
                c, s = math.cos(obs[3]), math.sin(obs[3])
                for j, p in agents.items():
                    if j in (observer, agent):
                        continue
                    dx, dy, dz = p[0] - obs[0], p[1] - obs[1], p[2] - obs[2]
                    p_H = (c * dx + s * dy, -s * dx + c * dy, dz)  # The other UAV in the observer's true H.
                    if math.dist(e, p_H) < CONFUSION_M:
                        confused = True
                        break
            out.append((err, confused, phase, math.dist(t, (0.0, 0.0, 0.0))))
    return out


def line(name, rows):
    s = sorted(r[0] for r in rows)
    n = len(s)
    above = sum(1 for v in s if v > 2.0)
    confused = sum(1 for r in rows if r[1])
    return ('%s: %d estimates, 3D error p50 %.2f m, p95 %.2f m, p99 %.2f m, > 2 m %.2f %%, confused %.2f %%'
            % (name, n, percentile(s, 0.5), percentile(s, 0.95), percentile(s, 0.99),
               100.0 * above / n if n else math.nan, 100.0 * confused / n if n else math.nan))


def main(argv):
    by_range = '--by-range' in argv
    dirs = [a for a in argv[1:] if a != '--by-range']
    if not dirs:
        sys.exit(__doc__)
    everything = []
    for run_dir in dirs:
        rows = run_errors(run_dir)
        print(line(run_dir, rows))
        everything += rows
    if len(dirs) > 1:
        print(line('all', everything))
    if by_range:
        groups = collections.defaultdict(list)
        for r in everything:
            groups[(r[2], int(r[3] // 3.0) * 3)].append(r)
        for (phase, lo), rows in sorted(groups.items()):
            print(line('  %s, %d-%d m' % (phase, lo, lo + 3), rows))


if __name__ == '__main__':
    main(sys.argv)
