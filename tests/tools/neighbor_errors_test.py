#!/usr/bin/python3
"""ctest `tools.neighbor_errors`: tools/neighbor_errors.py on a hand-made run.

Observer 0 at the origin facing +y (yaw pi/2), UAV 1 at (0, 5, 5), UAV 2 at (3, 5, 5), UAV 3 landed at
(-4, 0, 0). Four estimates by 0: of 1, 0.1 m off; of 1 again, lying on UAV 2 (confused: 3 m off);
of 2, 1.5 m off but nowhere near another UAV (not confused); of 3, 2.5 m off (a low neighbor).
"""
import math
import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
import neighbor_errors  # noqa: E402

YAW = math.pi / 2
TRUTH = {0: (0.0, 0.0, 5.0), 1: (0.0, 5.0, 5.0), 2: (3.0, 5.0, 5.0), 3: (-4.0, 0.0, 0.0)}


def to_h(p):  # World offset from the observer into its heading frame (x along +y of W).
    dx, dy, dz = p[0] - TRUTH[0][0], p[1] - TRUTH[0][1], p[2] - TRUTH[0][2]
    return (math.cos(YAW) * dx + math.sin(YAW) * dy, -math.sin(YAW) * dx + math.cos(YAW) * dy, dz)


with tempfile.TemporaryDirectory() as d:
    with open(os.path.join(d, 'trajectories.csv'), 'w') as f:
        f.write('t_s,agent,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad\n')
        for a, p in TRUTH.items():
            f.write('10.000,%d,%f,%f,%f,0,0,0,%f\n' % (a, p[0], p[1], p[2], YAW if a == 0 else 0.0))
    t1, t2, t3 = to_h(TRUTH[1]), to_h(TRUTH[2]), to_h(TRUTH[3])
    est = [(1, (t1[0] + 0.1, t1[1], t1[2]), t1), (1, t2, t1), (2, (t2[0] + 1.5, t2[1], t2[2]), t2),
           (3, (t3[0], t3[1] + 2.5, t3[2]), t3)]
    with open(os.path.join(d, 'neighbors.csv'), 'w') as f:
        f.write('t_s,observer,id,agent,x_H_m,y_H_m,z_H_m,true_x_H_m,true_y_H_m,true_z_H_m\n')
        for a, e, t in est:
            f.write('10.000,0,%d,%d,%f,%f,%f,%f,%f,%f\n' % ((a, a) + e + t))
    rows = neighbor_errors.run_errors(d)
    errors = []
    expect = [(0.1, False, 'flying'), (3.0, True, 'flying'), (1.5, False, 'flying'), (2.5, False, 'low')]
    if len(rows) != len(expect):
        errors.append('%d rows, expected %d' % (len(rows), len(expect)))
    for got, (err, confused, phase) in zip(rows, expect):
        if abs(got[0] - err) > 1e-5 or got[1] != confused or got[2] != phase:
            errors.append('got %r, expected error %.1f, confused %s, phase %s' % (got, err, confused, phase))
    line = neighbor_errors.line('run', rows)
    if 'confused 25.00 %' not in line or '> 2 m 50.00 %' not in line:
        errors.append('summary line: ' + line)
    if errors:
        print('\n'.join(errors))
        sys.exit(1)
print('ok')
