#!/usr/bin/python3
"""ctest `tools.decode_by_region`: tools/decode_by_region.py on a hand-made run.

Observer 0 5 m up; UAV 1 2 m from it, UAV 2 10 m (beyond the 3 m range). At 10 s UAV 1 shows two
lit markers in camera 0: one in the upper left, decoded (a kind-0 marker of id 1 a pixel away); one
in the upper right, seen lit but not decoded (id -1). UAV 2's marker does not count, nor does
anything at 20 s, when the observer is 1 m up (landing).
"""
import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
import decode_by_region  # noqa: E402

with tempfile.TemporaryDirectory() as d:
    with open(os.path.join(d, 'trajectories.csv'), 'w') as f:
        f.write('t_s,agent,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad\n')
        for t, z0 in ((10.0, 5.0), (20.0, 1.0)):
            f.write('%.3f,0,0,0,%f,0,0,0,0\n%.3f,1,2,0,%f,0,0,0,0\n%.3f,2,10,0,%f,0,0,0,0\n' % (t, z0, t, z0, t, z0))
    with open(os.path.join(d, 'uv.csv'), 'w') as f:
        f.write('t_s,observer,camera,kind,x_px,y_px,id\n')
        for t in ('10.000', '20.000'):
            f.write(t + ',0,0,1,100.0,100.0,1\n' + t + ',0,0,0,101.0,100.5,1\n')   # decoded
            f.write(t + ',0,0,1,700.0,120.0,1\n' + t + ',0,0,0,700.2,120.1,-1\n')  # lit, not decoded
            f.write(t + ',0,0,1,400.0,250.0,2\n')                                  # too far
    got = {k: tuple(v) for k, v in decode_by_region.regions([d], 3.0).items()}
    want = {(80, 0): (1, 1), (80, 564): (1, 0)}
    if got != want:
        print('decode_by_region: got %s, want %s' % (got, want))
        sys.exit(1)
    # With a 12 m range UAV 2 counts too (undecoded: no kind-0 marker of it).
    got = {k: tuple(v) for k, v in decode_by_region.regions([d], 12.0).items()}
    if got.get((240, 376)) != (1, 0):
        print('decode_by_region: a 12 m range should count UAV 2, got %s' % got)
        sys.exit(1)
print('decode_by_region: ok')
