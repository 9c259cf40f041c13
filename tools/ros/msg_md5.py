#!/usr/bin/python3
"""Prints the ROS 1 MD5 sum of every message in MSG_ROOT/<package>/*.msg, as genmsg computes it.

Usage: /usr/bin/python3 tools/ros/msg_md5.py MSG_ROOT
Dependencies (std_msgs, geometry_msgs) come from Debian's /usr/share/<pkg>/msg (ros-std-msgs,
ros-geometry-msgs). Debian's genmsg: run with /usr/bin/python3, not the first python3 on PATH.
tests/ros/msg_md5_test.cpp holds this script's output for the original definitions.
"""
import os
import sys

import genmsg
import genmsg.msg_loader

root = sys.argv[1]
search = {p: [os.path.join(root, p)] for p in sorted(os.listdir(root)) if os.path.isdir(os.path.join(root, p))}
for dep in ("std_msgs", "geometry_msgs"):
    search.setdefault(dep, [f"/usr/share/{dep}/msg"])
ctx = genmsg.msg_loader.MsgContext.create_default()
for pkg in sorted(p for p in search if search[p][0].startswith(root)):
    for f in sorted(os.listdir(search[pkg][0])):
        if not f.endswith(".msg"):
            continue
        spec = genmsg.msg_loader.load_msg_from_file(ctx, os.path.join(search[pkg][0], f), f"{pkg}/{f[:-4]}")
        genmsg.msg_loader.load_depends(ctx, spec, search)
        print(f"{pkg}/{f[:-4]} {genmsg.compute_md5(ctx, spec)}")
