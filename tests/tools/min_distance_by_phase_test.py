#!/usr/bin/python3
"""ctest `tools.min_distance_by_phase`: tools/min_distance_by_phase.py on a hand-made trajectories.csv.

Three UAVs: 0 and 1 pass 1.5 m apart at 5 m height (flight); 2 touches down 0.6 m beside 0 after it
landed (low); before 5 s all three are 0.1 m apart (skipped), and two UAVs both on the ground closer
still count for nothing.
"""
import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
import min_distance_by_phase  # noqa: E402

ROWS = [
    # t, agent, x, y, z
    (1.0, 0, 0.0, 0.0, 5.0), (1.0, 1, 0.1, 0.0, 5.0), (1.0, 2, 0.0, 0.1, 5.0),    # before 5 s: skipped
    (10.0, 0, 0.0, 0.0, 5.0), (10.0, 1, 1.5, 0.0, 5.0), (10.0, 2, 9.0, 0.0, 5.0),  # flight: 0-1 at 1.5 m
    (20.0, 0, 0.0, 0.0, 0.0), (20.0, 1, 9.0, 0.0, 5.0), (20.0, 2, 0.6, 0.0, 0.0),  # both on the ground
    (19.0, 0, 0.0, 0.0, 0.0), (19.0, 1, 9.0, 0.0, 5.0), (19.0, 2, 0.0, 0.6, 0.8),  # 2 lands beside 0: 1.0 m
]

with tempfile.TemporaryDirectory() as d:
    with open(os.path.join(d, 'trajectories.csv'), 'w') as f:
        f.write('t_s,agent,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad\n')
        for t, a, x, y, z in ROWS:
            f.write('%.3f,%d,%f,%f,%f,0,0,0,0\n' % (t, a, x, y, z))
    b = min_distance_by_phase.phase_minima(d)
    errors = []
    if abs(b['flight'][0] - 1.5) > 1e-9 or b['flight'][2:] != (0, 1):
        errors.append('flight: %r, expected 1.5 m between 0 and 1' % (b['flight'],))
    if abs(b['low'][0] - 1.0) > 1e-9 or b['low'][2:] != (0, 2) or b['low'][1] != 19.0:
        errors.append('low: %r, expected 1.0 m between 0 and 2 at 19 s' % (b['low'],))
    if errors:
        print('\n'.join(errors))
        sys.exit(1)
print('ok')
