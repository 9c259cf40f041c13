#!/usr/bin/python3
"""Regenerates the paper's simulation and analysis figures and docs/RESULTS.md (issue 6).

    /usr/bin/python3 tools/report/report.py [--bin build/bin/uvswarm] [--docs docs] [--work results/report]
                                            [--jobs 2] [--quick]

`make figures` runs it. Every figure and every number of ours in RESULTS.md comes from runs this
script makes with the built `uvswarm` (run, sweep, figure-data) into --work; the paper's numbers are
written below as PAPER, labelled as the paper's. Runs go in parallel on --jobs cores (each run on one
thread). The figures are rendered into a staging directory first; only when every one of them and
RESULTS.md are done do they replace the files in DOCS/figures/ (one rename each), so an interrupted
run leaves the previous figures and RESULTS.md as they were.

Needs Debian's python3-matplotlib and python3-numpy (`/usr/bin/python3`; the python3 first on PATH
may lack them).
"""

import argparse
import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# The paper's numbers (Petracek et al. 2020; /work/shared/REFERENCE.md §1). References, not ours.
PAPER = {
    "forest3_min_dist_m": 2.18,       # real world, 3 UAVs in an artificial forest: min distance to a UAV or obstacle
    "open4_min_uav_m": 2.04,          # real world, 4 UAVs with UVDAR in the loop: min inter-UAV distance
    "uvdar_rmse_distance_m": 1.16,    # UVDAR in the moving swarm (vs GNSS-fused estimates)
    "uvdar_rmse_azimuth_rad": 0.17,
    "uvdar_rmse_position_m": 1.7,
    "rtk_rmse_3d_m": 1.11,            # single UAV vs RTK, static ground UVDAR camera
    "rtk_median_3d_m": 0.81,
}

# Fidelity: the highest levels that exist, unless the figure is about something else.
FULL = ["perception.neighbors.model=uvdar", "perception.obstacles.model=lidar", "flight.model=full"]
# Figure 11 is about the neighbor noise model: noisy neighbors, with the full flight stack (the paper's
# "simulated dynamics, control and state estimation disturbances") and known obstacles: the laser would
# double the cost of each of the 240 runs (~4 s instead of ~2 s for forest_9) and is not what the figure is about.
SIGMA_LEVELS = ["perception.neighbors.model=noisy", "perception.obstacles.model=known", "flight.model=full"]
# The campaign figure: draws of every family (scenarios/families/), with noisy neighbors (the issue's
# sigma_r 0.3 m, sigma_azimuth 0.05 rad), known obstacles and full flight: a draw of the complete system
# costs 1-2 min of one core (14 UAVs), which `make figures` cannot afford for 60 draws.
CAMPAIGN_FAMILIES = [("forest", "density", "trunks/m²"), ("gap", "gap_width", "m"), ("wall", "wall_angle", "rad"),
                     ("pillars", "pillar_radius", "m"), ("open", "goals", "goals")]
CAMPAIGN_LEVELS = ["perception.neighbors.model=noisy", "perception.neighbors.sigma_r=0.3",
                   "perception.neighbors.sigma_azimuth=0.05", "perception.obstacles.model=known", "flight.model=full"]
CAMPAIGN_DRAWS = 12
SIGMA_R = [0.0, 0.5, 1.0, 2.0, 3.0, 4.0]
SIGMA_AZ = [0.0, 0.04, 0.1, 0.16, 0.22, 0.28]
SIGMA_SEEDS = "1..20"

UAV_COLORS = ["#38337f", "#00853e", "#bc2a00", "#ffc93b", "#1f77b4", "#9467bd", "#8c564b", "#e377c2", "#17becf",
              "#7f7f7f", "#bcbd22", "#ff7f0e"]


# ------------------------------------------------------------------------------------------------
# Progress


class Progress:
    """One overall bar on a terminal (stderr), plain lines otherwise."""

    def __init__(self, total_weight):
        self.total = float(total_weight)
        self.done = 0.0
        self.tty = sys.stderr.isatty()
        self.t0 = time.time()
        self.lock = threading.Lock()
        self.running = []

    def _draw(self, note):
        frac = min(1.0, self.done / self.total) if self.total > 0 else 1.0
        el = time.time() - self.t0
        if self.tty:
            width = 30
            bar = "#" * int(frac * width + 0.5)
            run = ", ".join(self.running[-2:])
            sys.stderr.write("\rreport [%-30s] %3d%% %5.0f s  %s\033[K" % (bar.ljust(width, "."), frac * 100, el,
                                                                         (note or run)[:70]))
        elif note:
            sys.stderr.write("[%3d%%] %6.1f s  %s\n" % (frac * 100, el, note))
        sys.stderr.flush()

    def start(self, name):
        with self.lock:
            self.running.append(name)
            self._draw("")

    def finish(self, name, weight, note=None):
        with self.lock:
            if name in self.running:
                self.running.remove(name)
            self.done += weight
            self._draw(note or ("done: " + name))

    def close(self):
        if self.tty:
            sys.stderr.write("\n")


# ------------------------------------------------------------------------------------------------
# Running the CLI


class Task:
    def __init__(self, name, args, out, weight):
        self.name, self.args, self.out, self.weight = name, args, out, weight
        self.wall_s = None


class Runner:
    def __init__(self, binary, jobs, progress):
        self.binary, self.jobs, self.progress = binary, jobs, progress
        self.procs = set()
        self.lock = threading.Lock()
        self.failed = None
        self.stop = False

    def _run(self, task):
        cmd = [self.binary] + task.args
        self.progress.start(task.name)
        t0 = time.time()
        with self.lock:
            if self.stop:
                return
            p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT, text=True)
            self.procs.add(p)
        out, err = p.communicate()
        with self.lock:
            self.procs.discard(p)
        task.wall_s = time.time() - t0
        if p.returncode != 0:
            with self.lock:
                if self.failed is None and not self.stop:
                    self.failed = (task, p.returncode, err.strip() or out.strip())
                self.stop = True
            return
        self.progress.finish(task.name, task.weight, "done: %s (%.1f s)" % (task.name, task.wall_s))

    def run_all(self, tasks):
        # Longest first, so that the two cores stay busy till the end.
        queue = sorted(tasks, key=lambda t: -t.weight)
        qlock = threading.Lock()

        def worker():
            while True:
                with qlock:
                    if not queue or self.stop:
                        return
                    t = queue.pop(0)
                self._run(t)

        threads = [threading.Thread(target=worker, daemon=True) for _ in range(max(1, self.jobs))]
        for th in threads:
            th.start()
        try:
            while any(th.is_alive() for th in threads):
                for th in threads:
                    th.join(0.2)
        except KeyboardInterrupt:
            self.terminate()
            raise
        if self.failed:
            task, rc, msg = self.failed
            raise RuntimeError("%s failed (exit %d): %s\n  command: %s" % (task.name, rc, msg[-2000:],
                                                                            " ".join([self.binary] + task.args)))

    def terminate(self):
        with self.lock:
            self.stop = True
            for p in list(self.procs):
                try:
                    p.send_signal(signal.SIGTERM)  # uvswarm removes its staging directory
                except OSError:
                    pass


def sets(levels):
    out = []
    for s in levels:
        out += ["--set", s]
    return out


# ------------------------------------------------------------------------------------------------
# Reading run files


def read_json(path):
    with open(path) as f:
        return json.load(f)


def read_csv_columns(path):
    """Dict of numpy float arrays by column (blank cells: nan)."""
    with open(path) as f:
        r = csv.reader(f)
        head = next(r)
        rows = list(r)
    cols = {}
    for k, name in enumerate(head):
        cols[name] = np.array([float(row[k]) if k < len(row) and row[k] != "" else np.nan for row in rows])
    return cols


def read_sweep(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def trajectories(run_dir):
    """(t[T], p[T, N, 3], yaw[T, N]) from trajectories.csv."""
    c = read_csv_columns(os.path.join(run_dir, "trajectories.csv"))
    agents = c["agent"].astype(int)
    n = int(agents.max()) + 1
    T = len(agents) // n
    t = c["t_s"][: T * n].reshape(T, n)[:, 0]
    p = np.stack([c["x_m"], c["y_m"], c["z_m"]], axis=1)[: T * n].reshape(T, n, 3)
    yaw = c["yaw_rad"][: T * n].reshape(T, n)
    return t, p, yaw


def obstacle_distance(p, world):
    """Distance of each point p[..., 3] to the nearest obstacle surface (cylinders, walls), m."""
    shape = p.shape[:-1]
    q = p.reshape(-1, 3)
    best = np.full(len(q), np.inf)
    for c in world.get("cylinders", []):
        cx, cy = c["center"]
        d_xy = np.maximum(0.0, np.hypot(q[:, 0] - cx, q[:, 1] - cy) - c["radius"])
        dz = np.maximum(0.0, q[:, 2] - c["height"])
        best = np.minimum(best, np.hypot(d_xy, dz))
    for w in world.get("walls", []):
        a, b = np.array(w["from"], float), np.array(w["to"], float)
        ab = b - a
        L2 = max(float(ab @ ab), 1e-12)
        s = np.clip(((q[:, :2] - a) @ ab) / L2, 0.0, 1.0)
        foot = a + s[:, None] * ab
        d_xy = np.maximum(0.0, np.linalg.norm(q[:, :2] - foot, axis=1) - 0.5 * w["thickness"])
        dz = np.maximum(0.0, q[:, 2] - w["height"])
        best = np.minimum(best, np.hypot(d_xy, dz))
    return best.reshape(shape)


def per_uav_distances(p):
    """Per UAV and instant: mean and minimum distance to the other UAVs. p[T, N, 3]."""
    d = np.linalg.norm(p[:, :, None, :] - p[:, None, :, :], axis=3)
    n = p.shape[1]
    eye = np.eye(n, dtype=bool)[None]
    dmin = np.where(eye, np.inf, d).min(axis=2)
    dmean = np.where(eye, 0.0, d).sum(axis=2) / max(1, n - 1)
    return dmean, dmin


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def uvdar_errors(run_dir):
    """Errors of the UVDAR estimates in neighbors.csv (rows matched to a UAV): distance, azimuth, 3D."""
    c = read_csv_columns(os.path.join(run_dir, "neighbors.csv"))
    ok = c["agent"] >= 0
    e = np.stack([c["x_H_m"], c["y_H_m"], c["z_H_m"]], axis=1)[ok]
    t = np.stack([c["true_x_H_m"], c["true_y_H_m"], c["true_z_H_m"]], axis=1)[ok]
    d_err = np.linalg.norm(e, axis=1) - np.linalg.norm(t, axis=1)
    az_err = wrap(np.arctan2(e[:, 1], e[:, 0]) - np.arctan2(t[:, 1], t[:, 0]))
    p_err = np.linalg.norm(e - t, axis=1)
    return {"distance": d_err, "azimuth": az_err, "position": p_err, "rows": int(ok.sum()),
            "unmatched": int((~ok).sum())}


def rmse(x):
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x * x))) if len(x) else float("nan")


# ------------------------------------------------------------------------------------------------
# Drawing helpers


def draw_obstacles_top(ax, world, color="0.15"):
    for c in world.get("cylinders", []):
        ax.add_patch(Circle(c["center"], c["radius"], color=color, zorder=1))
    for w in world.get("walls", []):
        a, b = np.array(w["from"], float), np.array(w["to"], float)
        d = b - a
        L = np.linalg.norm(d)
        u = d / L if L > 0 else np.array([1.0, 0.0])
        nrm = np.array([-u[1], u[0]]) * w["thickness"] / 2
        ax.add_patch(Polygon([a + nrm, b + nrm, b - nrm, a - nrm], closed=True, color=color, zorder=1))


def draw_obstacles_side(ax, world, axis, color="0.3", alpha=0.5):
    """Obstacles projected on the plane (axis, z): axis 0 = x, 1 = y."""
    for c in world.get("cylinders", []):
        x0 = c["center"][axis] - c["radius"]
        ax.add_patch(Rectangle((x0, 0), 2 * c["radius"], c["height"], color=color, alpha=alpha, lw=0, zorder=1))
    for w in world.get("walls", []):
        lo = min(w["from"][axis], w["to"][axis]) - w["thickness"] / 2
        hi = max(w["from"][axis], w["to"][axis]) + w["thickness"] / 2
        ax.add_patch(Rectangle((lo, 0), hi - lo, w["height"], color=color, alpha=alpha, lw=0, zorder=1))


def plot_tracks(ax, p, i0, i1, label=True):
    for k in range(p.shape[1]):
        ax.plot(p[:, k, i0], p[:, k, i1], color=UAV_COLORS[k % len(UAV_COLORS)], lw=1.2,
                label=("UAV %d" % (k + 1)) if label else None, zorder=3)
        ax.plot(p[0, k, i0], p[0, k, i1], "o", ms=3, color=UAV_COLORS[k % len(UAV_COLORS)], zorder=4)


def levels_text(summary):
    return "neighbors %s, obstacles %s, flight %s" % (summary["perception"]["neighbors"],
                                                        summary["perception"]["obstacles"], summary["flight"])


def save(fig, path):
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


# ------------------------------------------------------------------------------------------------
# Figures


def fig_top_side(run_dir, path, title):
    world, s = read_json(os.path.join(run_dir, "world.json")), read_json(os.path.join(run_dir, "summary.json"))
    t, p, _ = trajectories(run_dir)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 6.2), gridspec_kw={"height_ratios": [2.2, 1]})
    draw_obstacles_top(a1, world)
    plot_tracks(a1, p, 0, 1)
    for g in world.get("goals", []):
        a1.plot(g[0], g[1], "k*", ms=10, zorder=5)
    a1.set_aspect("equal")
    a1.set_xlabel("x (m)")
    a1.set_ylabel("y (m)")
    a1.set_title("%s: top view (%s)" % (title, levels_text(s)), fontsize=9)
    a1.legend(fontsize=7, ncol=3, loc="best")
    a1.grid(alpha=0.3)
    draw_obstacles_side(a2, world, 0)
    plot_tracks(a2, p, 0, 2, label=False)
    a2.set_xlim(a1.get_xlim())
    a2.set_ylim(0, max(8.0, float(np.nanmax(p[:, :, 2])) + 1.5))
    a2.set_xlabel("x (m)")
    a2.set_ylabel("z (m)")
    a2.set_title("side view", fontsize=9)
    a2.grid(alpha=0.3)
    save(fig, path)


def fig8(run_dir, path_views, path_dist):
    world, s = read_json(os.path.join(run_dir, "world.json")), read_json(os.path.join(run_dir, "summary.json"))
    t, p, _ = trajectories(run_dir)
    fig = plt.figure(figsize=(9, 7))
    gs = fig.add_gridspec(2, 2, height_ratios=[2.2, 1], width_ratios=[2.2, 1])
    a_top, a_xz, a_yz = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[0, 1])
    draw_obstacles_top(a_top, world)
    plot_tracks(a_top, p, 0, 1)
    for g in world.get("goals", []):
        a_top.plot(g[0], g[1], "k*", ms=10, zorder=5)
    a_top.set_aspect("equal")
    a_top.set_xlabel("x (m)")
    a_top.set_ylabel("y (m)")
    a_top.legend(fontsize=6, ncol=3)
    a_top.grid(alpha=0.3)
    zmax = max(8.0, float(np.nanmax(p[:, :, 2])) + 1.5)
    draw_obstacles_side(a_xz, world, 0, alpha=0.25)
    plot_tracks(a_xz, p, 0, 2, label=False)
    a_xz.set_xlim(a_top.get_xlim())
    a_xz.set_ylim(0, zmax)
    a_xz.set_xlabel("x (m)")
    a_xz.set_ylabel("z (m)")
    a_xz.grid(alpha=0.3)
    # y-z view, y vertical to share the top view's y axis.
    for c in world.get("cylinders", []):
        a_yz.add_patch(Rectangle((0, c["center"][1] - c["radius"]), c["height"], 2 * c["radius"], color="0.3",
                                 alpha=0.25, lw=0))
    for k in range(p.shape[1]):
        a_yz.plot(p[:, k, 2], p[:, k, 1], color=UAV_COLORS[k % len(UAV_COLORS)], lw=1.2)
    a_yz.set_ylim(a_top.get_ylim())
    a_yz.set_xlim(0, zmax)
    a_yz.set_xlabel("z (m)")
    a_yz.set_ylabel("y (m)")
    a_yz.grid(alpha=0.3)
    fig.suptitle("Figure 8a: forest of %d UAVs, orthogonal views (%s, seed %d)" % (p.shape[1], levels_text(s),
                                                                                   s["seed"]), fontsize=9)
    save(fig, path_views)

    dmean, dmin = per_uav_distances(p)
    dobs = obstacle_distance(p, world)
    m = read_csv_columns(os.path.join(run_dir, "metrics.csv"))
    fig, axs = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for k in range(p.shape[1]):
        col = UAV_COLORS[k % len(UAV_COLORS)]
        axs[0].plot(t, dmean[:, k], color=col, lw=0.9, label="UAV %d" % (k + 1))
        axs[1].plot(t, dmin[:, k], color=col, lw=0.9)
        axs[2].plot(t, dobs[:, k], color=col, lw=0.9)
    axs[0].plot(m["t_s"], m["mean_uav_distance_m"], "k--", lw=1.0, label="swarm mean")
    axs[1].plot(m["t_s"], m["min_uav_distance_m"], "k--", lw=1.0, label="swarm minimum")
    axs[2].plot(m["t_s"], m["min_obstacle_distance_m"], "k--", lw=1.0, label="swarm minimum")
    axs[1].axhline(2 * read_json(os.path.join(run_dir, "world.json"))["body_radius_m"], color="r", lw=0.8, ls=":",
                   label="collision (2 body radii)")
    axs[2].axhline(read_json(os.path.join(run_dir, "world.json"))["body_radius_m"], color="r", lw=0.8, ls=":",
                   label="collision (body radius)")
    axs[0].set_ylabel("mean distance\nto UAVs (m)")
    axs[1].set_ylabel("min distance\nto a UAV (m)")
    axs[2].set_ylabel("distance to the\nnearest obstacle (m)")
    axs[2].set_ylim(0, min(10.0, float(np.nanmax(dobs[np.isfinite(dobs)])) + 0.5) if np.isfinite(dobs).any() else 10)
    axs[2].set_xlabel("time (s)")
    for a in axs:
        a.grid(alpha=0.3)
    axs[0].legend(fontsize=6, ncol=5)
    axs[1].legend(fontsize=7)
    axs[2].legend(fontsize=7)
    fig.suptitle("Figure 8b-d: mutual distances and obstacle distance per UAV (%s)" % levels_text(s), fontsize=9)
    save(fig, path_dist)


def lattice_triangles(P, radius):
    """alpha-lattice: edges between UAVs within the interaction radius; triangles of mutually
    connected triples that are Delaunay triangles of the horizontal positions (for 3 UAVs: the triple)."""
    n = len(P)
    xy = P[:, :2]
    edges = [(i, j) for i in range(n) for j in range(i + 1, n) if np.linalg.norm(P[i] - P[j]) <= radius]
    tris = []
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(j + 1, n):
                if not all(e in edges for e in [(i, j), (i, k), (j, k)]):
                    continue
                # Delaunay test: no other UAV inside the circumcircle.
                A, B, C = xy[i], xy[j], xy[k]
                dd = 2 * (A[0] * (B[1] - C[1]) + B[0] * (C[1] - A[1]) + C[0] * (A[1] - B[1]))
                if abs(dd) < 1e-9:
                    continue
                ux = ((A @ A) * (B[1] - C[1]) + (B @ B) * (C[1] - A[1]) + (C @ C) * (A[1] - B[1])) / dd
                uy = ((A @ A) * (C[0] - B[0]) + (B @ B) * (A[0] - C[0]) + (C @ C) * (B[0] - A[0])) / dd
                r2 = (A[0] - ux) ** 2 + (A[1] - uy) ** 2
                if all((xy[m_][0] - ux) ** 2 + (xy[m_][1] - uy) ** 2 >= r2 - 1e-9 for m_ in range(n) if m_ not in (i, j, k)):
                    tris.append((i, j, k))
    return edges, tris


def fig9(run_dir, path_c, path_d):
    world, s = read_json(os.path.join(run_dir, "world.json")), read_json(os.path.join(run_dir, "summary.json"))
    t, p, _ = trajectories(run_dir)
    radius = s["model"]["neighbor_radius_m"]
    fig, ax = plt.subplots(figsize=(8.5, 5.5))
    draw_obstacles_top(ax, world)
    plot_tracks(ax, p, 0, 1)
    moving = np.linalg.norm(p[-1] - p[0], axis=1).max() > 0
    n_inst = 7
    # Instants spread along the way (by path length of the swarm's centroid), not by time.
    cen = p.mean(axis=1)
    sl = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(cen[:, :2], axis=0), axis=1))])
    idx = [int(np.searchsorted(sl, f * sl[-1])) for f in np.linspace(0.02, 0.98, n_inst)] if moving else [0]
    for q, i in enumerate(sorted(set(min(len(t) - 1, i) for i in idx))):
        edges, tris = lattice_triangles(p[i], radius)
        for tri in tris:
            ax.add_patch(Polygon(p[i, list(tri), :2], closed=True, facecolor="0.5", alpha=0.18, edgecolor="none",
                                 zorder=2))
        for a_, b_ in edges:
            ax.plot(p[i, [a_, b_], 0], p[i, [a_, b_], 1], color="0.35", lw=0.8, zorder=2)
        ax.text(cen[i, 0], cen[i, 1], "%.0f s" % t[i], fontsize=6, ha="center", va="center", zorder=6,
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7))
    for g in world.get("goals", []):
        ax.plot(g[0], g[1], "k*", ms=10, zorder=5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("Figure 9c: forest of %d UAVs with the α-lattice (pairs within R_n = %.0f m) at %d instants\n(%s)"
                 % (p.shape[1], radius, n_inst, levels_text(s)), fontsize=9)
    save(fig, path_c)

    _, dmin = per_uav_distances(p)
    dobs = obstacle_distance(p, world)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for k in range(p.shape[1]):
        col = UAV_COLORS[k % len(UAV_COLORS)]
        ax.plot(t, dmin[:, k], color=col, lw=1.1, label="UAV %d: nearest UAV" % (k + 1))
        ax.plot(t, dobs[:, k], color=col, lw=0.8, ls="--", label="UAV %d: nearest obstacle" % (k + 1))
    ax.axhline(PAPER["forest3_min_dist_m"], color="0.4", lw=0.8, ls=":", label="paper's real-world minimum (%.2f m)"
               % PAPER["forest3_min_dist_m"])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance (m)")
    ax.set_ylim(0, min(14, float(np.nanmax(np.where(np.isfinite(dobs), dobs, 0))) + 1))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, ncol=2)
    ax.set_title("Figure 9d: per-UAV distance to the nearest UAV (solid) and obstacle (dashed)", fontsize=9)
    save(fig, path_d)


def fig10b(run_dir, path):
    s = read_json(os.path.join(run_dir, "summary.json"))
    t, p, _ = trajectories(run_dir)
    _, dmin = per_uav_distances(p)
    m = read_csv_columns(os.path.join(run_dir, "metrics.csv"))
    fig, ax = plt.subplots(figsize=(8, 3.8))
    for k in range(p.shape[1]):
        ax.plot(t, dmin[:, k], color=UAV_COLORS[k % len(UAV_COLORS)], lw=0.8, alpha=0.8,
                label="UAV %d: nearest UAV" % (k + 1))
    ax.plot(m["t_s"], m["mean_uav_distance_m"], "k-", lw=1.5, label="mean inter-UAV distance")
    ax.plot(m["t_s"], m["min_uav_distance_m"], "k--", lw=1.5, label="minimum inter-UAV distance")
    ax.axhline(PAPER["open4_min_uav_m"], color="r", lw=0.8, ls=":", label="paper's real-world minimum (%.2f m)"
               % PAPER["open4_min_uav_m"])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance (m)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Figure 10b: open space, %d UAVs, UVDAR in the loop (%s)" % (p.shape[1], levels_text(s)), fontsize=9)
    save(fig, path)


def fig11(sr_rows, sa_rows, path):
    """sr_rows/sa_rows: list of (sigma, [sweep rows])."""
    def stats(rows, key):
        v = np.array([float(r[key]) for r in rows])
        return v.mean(), v.min(), v.max(), v.std()

    out = {}
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for ax, data, label, name in [(axs[0], sr_rows, r"$\sigma_r$ (m)", "sigma_r"),
                                  (axs[1], sa_rows, r"$\sigma_\psi$ (rad)", "sigma_azimuth")]:
        sig = np.array([d[0] for d in data])
        res = {}
        for key, mk, col, lab in [("min_uav_distance_m", "o", "#bc2a00", "minimum"),
                                  ("mean_uav_distance_m", "x", "#38337f", "average")]:
            st = np.array([stats(d[1], key) for d in data])
            ax.errorbar(sig, st[:, 0], yerr=[st[:, 0] - st[:, 1], st[:, 2] - st[:, 0]], fmt=mk + "-", color=col,
                        capsize=3, lw=1, label="%s (mean over seeds, bars: min-max)" % lab)
            res[key] = st[:, 0].tolist()
            res[key + "_worst"] = st[:, 1].tolist()
            res[key + "_sd"] = st[:, 3].tolist()
        coll = [sum(int(r["collisions.uav_uav"]) for r in d[1]) for d in data]
        for x_, y_, c_ in zip(sig, res["min_uav_distance_m_worst"], coll):
            if c_:
                ax.annotate("%d coll." % c_, (x_, y_), textcoords="offset points", xytext=(0, -12), fontsize=6,
                            ha="center", color="r")
        res["sigma"] = sig.tolist()
        res["collisions_uav_uav"] = coll
        res["seeds"] = len(data[0][1])
        out[name] = res
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axs[0].set_ylabel("mutual distance (m)")
    axs[0].legend(fontsize=7)
    axs[0].set_ylim(bottom=0)
    fig.suptitle("Figure 11: minimum and mean inter-UAV distance against the localization noise (forest_9, %d seeds "
                 "per point; noisy neighbors, known obstacles, full flight)" % len(sr_rows[0][1]), fontsize=9)
    save(fig, path)
    return out


def fig12(err, path):
    fig, axs = plt.subplots(3, 1, figsize=(7.5, 7.5))
    res = {}
    for ax, key, unit, col, rng, lab in [
            (axs[0], "distance", "m", "#38337f", (-3, 3), "distance error (m)"),
            (axs[1], "azimuth", "rad", "#00853e", (-0.8, 0.8), "azimuth error (rad)"),
            (axs[2], "position", "m", "#bc2a00", (0, 5), "localization error (m)")]:
        x = err[key]
        r, mu, sd = rmse(x), float(np.mean(x)), float(np.std(x))
        res[key] = {"rmse": r, "mean": mu, "std": sd, "n": int(len(x))}
        bins = np.linspace(rng[0], rng[1], 61)
        w = np.ones_like(x) / max(1, len(x))
        ax.hist(np.clip(x, rng[0], rng[1]), bins=bins, weights=w, color=col, alpha=0.55,
                label="RMSE = %.3f %s" % (r, unit))
        xs = np.linspace(rng[0], rng[1], 400)
        ax.plot(xs, np.exp(-0.5 * ((xs - mu) / sd) ** 2) / (sd * math.sqrt(2 * math.pi)) * (bins[1] - bins[0]),
                color=col, lw=2, label=r"$\mathcal{N}$(%.3f %s, %.3f %s)" % (mu, unit, sd, unit))
        ax.set_xlim(*rng)
        ax.set_xlabel(lab)
        ax.set_ylabel("meas. density (-)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.subplots_adjust(hspace=0.5)
    fig.suptitle("Figure 12: UVDAR error histograms in the moving swarm (open_4, %d estimates, every UAV's view "
                 "of every neighbor at 10 Hz)" % err["rows"], fontsize=9)
    save(fig, path)
    return res


def fig13(d, path):
    c = read_csv_columns(os.path.join(d, "fig13.csv"))
    j = read_json(os.path.join(d, "fig13.json"))
    fig = plt.figure(figsize=(8, 8.5))
    gs = fig.add_gridspec(4, 1, height_ratios=[1, 1, 1, 1.1])
    axs = [fig.add_subplot(gs[k]) for k in range(4)]
    for ax, key, lab in [(axs[0], "range_m", "range (m)"), (axs[1], "azimuth_rad", "azimuth (rad)"),
                         (axs[2], "elevation_rad", "elevation (rad)")]:
        ax.plot(c["t_s"], c["true_" + key], color="#bc2a00", lw=2.3, label="truth (the paper: RTK)")
        ax.plot(c["t_s"], c["track_" + key], color="k", lw=0.8, label="UVDAR (track)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.set_xlim(0, c["t_s"][-1])
    axs[0].legend(fontsize=7, ncol=2)
    axs[2].set_xlabel("time (s)")
    q = np.array([np.nan if v is None else v for v in j["track_error_quantiles_m"]])
    axs[3].plot(np.linspace(0, 1, len(q)), q, "k-", lw=1.5)
    axs[3].axhline(j["track_rmse_3d_m"], color="#38337f", ls="--", lw=1,
                   label="RMSE %.2f m (paper %.2f m)" % (j["track_rmse_3d_m"], PAPER["rtk_rmse_3d_m"]))
    axs[3].axhline(j["track_median_3d_m"], color="#00853e", ls=":", lw=1.2,
                   label="median %.2f m (paper %.2f m)" % (j["track_median_3d_m"], PAPER["rtk_median_3d_m"]))
    axs[3].set_xlabel("n-th quantile (-)")
    axs[3].set_ylabel("loc. error (m)")
    axs[3].set_xlim(0, 1)
    axs[3].set_ylim(0, max(3.0, float(np.nanmax(q[:-1])) * 1.1) if np.isfinite(q[:-1]).any() else 3)
    axs[3].grid(alpha=0.3)
    axs[3].legend(fontsize=7)
    fig.suptitle("Figure 13: one UAV seen by a static ground UVDAR camera (1 m up), %.0f s; observer frame B\n"
                 "tracked %.0f %% of the 10 Hz samples" % (j["duration_s"], 100 * j["tracked_fraction"]), fontsize=9)
    save(fig, path)
    return j


def fig6(d, path):
    j = read_json(os.path.join(d, "fig6.json"))
    snaps = j["snapshots"]
    # Three instants: the snapshots with the most virtual particles, at least 4 s apart, in time order.
    order = sorted(range(len(snaps)), key=lambda k: (-len(snaps[k]["particles"]), snaps[k]["t_s"]))
    chosen = []
    for k in order:
        if len(snaps[k]["particles"]) == 0:
            break
        if all(abs(snaps[k]["t_s"] - snaps[c]["t_s"]) >= 4.0 for c in chosen):
            chosen.append(k)
        if len(chosen) == 3:
            break
    chosen.sort()
    world = j["world"]
    traj = np.array(j["trajectory"])
    Ro = j["obstacle_radius_m"]
    ncol = max(1, len(chosen))
    fig, axs = plt.subplots(2, ncol, figsize=(4.2 * ncol, 8), squeeze=False)
    for col, k in enumerate(chosen):
        s = snaps[k]
        pw = np.array(s["true"]["p_W"])
        # Window: every particle and 1 m around it, at least 3 R_o, at most 8 m.
        far = max([np.hypot(*prt["x_H"][:2]) for prt in s["particles"]] + [0.0])
        half = min(8.0, max(3.0 * Ro, far + 1.0))
        ax = axs[0, col]
        draw_obstacles_top(ax, world)
        ax.plot(traj[:, 1], traj[:, 2], color="0.6", lw=0.8)
        ax.add_patch(Circle(pw[:2], Ro, color="0.5", alpha=0.15))
        ax.plot(pw[0], pw[1], "o", color=UAV_COLORS[0], ms=6)
        # The laser measures relative to the body: its returns, circles and particles (in H) are placed at the
        # true pose (the estimate differs by the GNSS bias at the full flight level).
        yaw_t, pe = s["true"]["yaw_rad"], pw
        R = np.array([[math.cos(yaw_t), -math.sin(yaw_t)], [math.sin(yaw_t), math.cos(yaw_t)]])
        if s["scan_points_H"]:
            spw = pe[:2] + np.array(s["scan_points_H"]) @ R.T
            ax.plot(spw[:, 0], spw[:, 1], ".", color="#1f9fbf", ms=1.2, zorder=4)
        for prt in s["particles"]:
            xw = pe[:2] + R @ np.array(prt["x_H"][:2])
            ax.plot(xw[0], xw[1], "r.", ms=6, zorder=5)
        f = R @ np.array(s["force_H"]["f"][:2])
        ax.annotate("", xy=pw[:2] + f, xytext=pw[:2], arrowprops=dict(arrowstyle="->", color="r", lw=1.8))
        ax.set_xlim(pw[0] - half, pw[0] + half)
        ax.set_ylim(pw[1] - half, pw[1] + half)
        ax.set_aspect("equal")
        ax.set_title("t = %.1f s: world (truth); grey disc: R_o = %.1f m" % (s["t_s"], Ro), fontsize=8)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(alpha=0.3)
        # Bottom: what the UAV perceives, in its heading frame H.
        ax = axs[1, col]
        ax.add_patch(Circle((0, 0), Ro, color="0.5", alpha=0.15))
        if s["scan_points_H"]:
            sp = np.array(s["scan_points_H"])
            ax.plot(sp[:, 0], sp[:, 1], ".", color="0.55", ms=1.2, label="laser returns")
        for cc in s["circles"]:
            ax.add_patch(Circle(cc["c_H"][:2], cc["radius_m"], fill=False, ec="k", lw=1.2))
        for sg in s["segments"]:
            ax.plot([sg["a_H"][0], sg["b_H"][0]], [sg["a_H"][1], sg["b_H"][1]], "k-", lw=1.6)
        for q_, prt in enumerate(s["particles"]):
            x, v = np.array(prt["x_H"]), np.array(prt["v_H"])
            ax.plot(x[0], x[1], "r.", ms=8, zorder=5, label="particle position $x_{iv}$" if q_ == 0 else None)
            ax.annotate("", xy=x[:2] + v[:2], xytext=x[:2], arrowprops=dict(arrowstyle="->", color="#1f5fbf", lw=1.2))
        if s["particles"]:
            ax.plot([], [], color="#1f5fbf", lw=1.2, label="particle velocity $v_{iv}$ (m/s)")
        f = np.array(s["force_H"]["f"])
        ax.annotate("", xy=f[:2], xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="r", lw=2.2))
        ax.plot([], [], "r-", lw=2.2, label="steering force $f$ (m)")
        ax.plot(0, 0, "o", color=UAV_COLORS[0], ms=6)
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
        ax.set_aspect("equal")
        ax.set_xlabel("x_H (m)")
        ax.set_ylabel("y_H (m)")
        ax.set_title("onboard: %d circles, %d lines, %d particles" % (len(s["circles"]), len(s["segments"]),
                                                                     len(s["particles"])), fontsize=8)
        ax.grid(alpha=0.3)
        if col == 0:
            ax.legend(fontsize=6, loc="lower left")
    fig.suptitle("Figure 6: one UAV among circles and lines seen by its own laser (obstacles %s, flight %s);\n"
                 "top: the world; bottom: its extracted obstacles, virtual particles and steering force in its heading "
                 "frame" % (j["perception"]["obstacles"], j["flight"]), fontsize=9)
    save(fig, path)
    return [snaps[k]["t_s"] for k in chosen]


def fig_uvframe(d, path):
    import matplotlib.image as mpimg
    img = mpimg.imread(os.path.join(d, "frame.png"))
    if img.dtype != np.uint8:
        img = (img * 255).astype(np.uint8) if img.max() <= 1.0 else img.astype(np.uint8)
    j = read_json(os.path.join(d, "frame.json"))
    fig, axs = plt.subplots(2, 1, figsize=(8.5, 9.5))
    axs[0].imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
    axs[0].set_title("Figure 4: the unprocessed UV frame (camera '%s' of UAV %d, t = %.2f s, 752x480, 8 bit)"
                     % (j["camera_name"], j["agent"] + 1, j["t_s"]), fontsize=9)
    axs[0].axis("off")
    ax = axs[1]
    ax.imshow(np.power(img / 255.0, 0.4), cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    for k, pt in enumerate(j["detections"]):
        ax.add_patch(Circle((pt["x_px"], pt["y_px"]), 7, fill=False, ec="#00d0ff", lw=1.0,
                            label="detection" if k == 0 else None))
    by_id = {}
    for tr in j["decoder_tracks"]:
        if tr["id"] >= 0 and tr["seen"]:
            by_id.setdefault(tr["id"], []).append((tr["x_px"], tr["y_px"]))
    for q_, (id_, pts_) in enumerate(sorted(by_id.items())):
        pts_ = np.array(pts_)
        ax.plot(pts_[:, 0], pts_[:, 1], "s", mfc="none", mec="#ffd23b", ms=11, mew=1.0,
                label="decoded marker (blink code)" if q_ == 0 else None)
        ax.text(pts_[:, 0].mean(), pts_[:, 1].min() - 14, "ID %d (%d)" % (id_, len(pts_)), color="#ffd23b",
                fontsize=7, ha="center")
    first_e, first_t = True, True
    for nb in j["neighbors"]:
        if nb.get("estimate_px"):
            x, y = nb["estimate_px"]
            ax.plot(x, y, "+", color="#ff4040", ms=14, mew=2, label="estimated neighbor" if first_e else None)
            ax.text(x + 10, y + 18, "ID %d: %.1f m" % (nb["id"], nb["estimate_range_m"]), color="#ff4040", fontsize=7)
            first_e = False
        if nb.get("true_px"):
            x, y = nb["true_px"]
            ax.plot(x, y, "x", color="#60ff60", ms=8, mew=1.2, label="truth (centre)" if first_t else None)
            if "true_range_m" in nb:
                ax.text(x + 10, y + 32, "true %.1f m" % nb["true_range_m"], color="#60ff60", fontsize=7)
            first_t = False
    # Crop to what there is to see (the markers are 1-6 px blobs in a 752x480 frame).
    xs = [p_["x_px"] for p_ in j["detections"]] + [nb[k][0] for nb in j["neighbors"] for k in ("estimate_px", "true_px")
                                                   if nb.get(k)]
    ys = [p_["y_px"] for p_ in j["detections"]] + [nb[k][1] for nb in j["neighbors"] for k in ("estimate_px", "true_px")
                                                   if nb.get(k)]
    if xs:
        cx, cy = 0.5 * (min(xs) + max(xs)), 0.5 * (min(ys) + max(ys))
        hw = max(160.0, 0.5 * (max(xs) - min(xs)) + 60)
        hh = max(hw * 0.45, 0.5 * (max(ys) - min(ys)) + 60)
        ax.set_xlim(max(0, cx - hw), min(j["width_px"], cx + hw))
        ax.set_ylim(min(j["height_px"], cy + hh), max(0, cy - hh))
        axs[0].add_patch(Rectangle((max(0, cx - hw), max(0, cy - hh)), 2 * hw, 2 * hh, fill=False, ec="#ffd23b",
                                   lw=0.8, ls="--"))
    else:
        ax.set_xlim(0, j["width_px"])
        ax.set_ylim(j["height_px"], 0)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Figure 2: what UAV %d's pipeline made of it (dashed crop, gamma 0.4): %d detections, %d decoded, "
                 "%d neighbors estimated" % (j["agent"] + 1, len(j["detections"]),
                                             sum(1 for t in j["decoder_tracks"] if t["id"] >= 0 and t["seen"]),
                                             len(j["neighbors"])), fontsize=9)
    ax.axis("off")
    save(fig, path)
    return j


# ------------------------------------------------------------------------------------------------
# RESULTS.md


def fig_campaign(camp, path):
    """Minimum inter-UAV distance per draw against the family's main drawn parameter (top) and the swarm
    size (bottom); red crosses: a contact, hollow: a goal missed."""
    fig, axes = plt.subplots(2, len(camp), figsize=(3.3 * len(camp), 6.2), squeeze=False)
    stats = {}
    for col, (family, key, unit, rows) in enumerate(camp):
        d = [float(r["min_uav_distance_m"]) if r["min_uav_distance_m"] else float("nan") for r in rows]
        contact = [int(r["collisions.uav_uav"]) + int(r["collisions.uav_obstacle"]) + int(r["collisions.uav_ground"]) > 0
                   for r in rows]
        goals = [float(r["goal_reached_fraction"]) >= 1.0 for r in rows]
        for row, (k, u) in enumerate([(key, unit), ("count", "UAVs")]):
            ax = axes[row][col]
            x = [float(r["draw." + k]) for r in rows]
            for xi, di, c, g in zip(x, d, contact, goals):
                if c:
                    ax.plot(xi, di, "x", color="#bc2a00", ms=8, mew=2)
                else:
                    ax.plot(xi, di, "o", color="#38337f", mfc="#38337f" if g else "none", ms=6)
            ax.axhline(1.5, color="0.4", ls="--", lw=0.8)
            ax.axhline(1.0, color="#bc2a00", ls=":", lw=0.8)
            ax.set_xlabel("%s (%s)" % (k, u))
            if col == 0:
                ax.set_ylabel("min UAV distance (m)")
            if row == 0:
                ax.set_title("%s: %d draws" % (family, len(rows)))
            ax.set_ylim(0, max(4.0, max([v for v in d if v == v] + [0]) * 1.05))
            ax.grid(alpha=0.3)
        stats[family] = {"draws": len(rows), "contacts": sum(contact), "all_goals": sum(goals),
                         "min_m": min(d), "below_1_5": sum(1 for v in d if v < 1.5)}
    fig.suptitle("Campaigns: minimum distance per draw (filled: every goal reached; hollow: a goal missed; "
                 "x: a contact; dashed 1.5 m, dotted 1.0 m)", fontsize=9)
    fig.tight_layout()
    save(fig, path)
    return stats


def fig_soak(run_dir, path):
    """RSS and the minimum distances over the soak; returns its numbers for the text."""
    s = read_json(os.path.join(run_dir, "summary.json"))
    world = read_json(os.path.join(run_dir, "world.json"))
    r = read_csv_columns(os.path.join(run_dir, "resources.csv"))
    m = read_csv_columns(os.path.join(run_dir, "metrics.csv"))
    non_finite = 0
    for name in ("metrics.csv", "trajectories.csv", "neighbors.csv"):
        with open(os.path.join(run_dir, name)) as f:
            next(f)
            for line in f:
                non_finite += sum(1 for c in line.rstrip("\n").split(",") if c.lower() in ("nan", "-nan", "inf", "-inf"))
    t_r, rss = np.asarray(r["t_s"]), np.asarray(r["rss_MiB"])
    i10 = int(np.argmin(np.abs(t_r - 600.0)))
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(8, 5.2), sharex=True)
    ax0.plot(t_r / 60.0, rss, "k-", lw=1.2)
    ax0.axvline(t_r[i10] / 60.0, color="0.6", lw=0.8, ls=":")
    ax0.set_ylabel("resident memory (MiB)")
    ax0.set_ylim(0, 1.2 * float(np.nanmax(rss)))
    ax0.grid(alpha=0.3)
    ax0.set_title("Soak: %d UAVs, a loop of goals through a forest, %.0f min (%s)" % (
        s["agents"], s["sim_time_s"] / 60.0, levels_text(s)), fontsize=9)
    t_m = np.asarray(m["t_s"]) / 60.0
    ax1.plot(t_m, m["min_uav_distance_m"], "k-", lw=0.6, label="minimum inter-UAV distance")
    ax1.plot(t_m, m["min_obstacle_distance_m"], color="tab:green", lw=0.6, alpha=0.8,
             label="minimum UAV-obstacle distance")
    ax1.axhline(2 * world["body_radius_m"], color="k", lw=0.8, ls="--", label="UAV-UAV contact")
    ax1.axhline(world["body_radius_m"], color="tab:green", lw=0.8, ls="--", label="UAV-obstacle contact")
    ax1.set_xlabel("time (min)")
    ax1.set_ylabel("distance (m)")
    ax1.set_ylim(bottom=0)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7, loc="upper right")
    save(fig, path)
    return {"agents": s["agents"], "sim_time_s": s["sim_time_s"], "wall_time_s": s["wall_time_s"],
            "rss_10min": float(rss[i10]), "rss_end": float(rss[-1]), "rss_max": float(np.nanmax(rss)),
            "rss_growth_pct": 100.0 * (float(rss[-1]) / float(rss[i10]) - 1.0),
            "uav_uav": s["collisions"]["uav_uav"], "uav_obstacle": s["collisions"]["uav_obstacle"],
            "min_uav_m": s["min_uav_distance_m"], "goals_mean": s["goal_reached_fraction"] * len(world["goals"]),
            "goals": len(world["goals"]), "non_finite": non_finite}


def diff_sentence(ours, paper, unit, cause_lower, cause_higher, tol=0.05):
    if ours is None or not np.isfinite(ours):
        return "We have no value: the run produced none."
    d = ours - paper
    rel = d / paper if paper else float("inf")
    if abs(rel) <= tol:
        return "Ours is within %.0f %% of the paper's (%+.2f %s)." % (100 * tol, d, unit)
    if d < 0:
        return "Ours is lower by %.2f %s (%.0f %%): %s" % (-d, unit, -100 * rel, cause_lower)
    return "Ours is higher by %.2f %s (%.0f %%): %s" % (d, unit, 100 * rel, cause_higher)


def trend(sig, vals):
    """Least-squares slope and the Spearman rank correlation."""
    sig, vals = np.asarray(sig, float), np.asarray(vals, float)
    slope = float(np.polyfit(sig, vals, 1)[0]) if len(sig) > 1 else float("nan")
    rs = np.argsort(np.argsort(sig)).astype(float)
    rv = np.argsort(np.argsort(vals)).astype(float)
    rho = float(np.corrcoef(rs, rv)[0, 1]) if len(sig) > 2 and rv.std() > 0 else float("nan")
    return slope, rho


def f2(x, nd=2):
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else ("%.*f" % (nd, x))


def write_results(path, ctx):
    S = ctx["summaries"]
    L = []
    a = L.append
    a("# Results: the paper's figures, regenerated")
    a("")
    a("Generated by `%s` on %s in **%.1f min** wall time on this machine (%d cores, %d parallel runs)%s. "
      "Every number of ours below was computed by that command from the runs it made (in `%s/`); the paper's "
      "numbers (Petráček et al. 2020, REFERENCE §1) are written in `tools/report/report.py` as references. "
      "Do not edit this file by hand: run the command again."
      % (ctx["command"], ctx["date"], ctx["wall_s"] / 60.0, os.cpu_count() or 0, ctx["jobs"],
         " (**quick mode**: shortened runs, not the real results)" if ctx["quick"] else "", ctx["work_rel"]))
    a("")
    a("Fidelity: `uvdar` neighbors (rendered 752×480 UV frames through the onboard detection, blink decoding, "
      "ranging and tracking), `lidar` obstacles (each UAV's own 2D scan, segmented onboard) and `full` flight "
      "(6-DoF dynamics, estimator, MPC, SO(3) and rate control), except figure 11 (about the noise model: %s) "
      "and figure 13 (one static observer on a tripod, the target on a prescribed path, no flight stack)."
      % ", ".join("`%s`" % x for x in SIGMA_LEVELS))
    a("")
    a("## Ours beside the paper")
    a("")
    a("| quantity | paper | ours | source of ours | difference |")
    a("|---|---|---|---|---|")
    for row in ctx["table"]:
        a("| %s | %s | %s | %s | %s |" % row)
    a("")
    a("Simulation runs behind the figures (collisions count contacts: UAVs closer than 2 body radii, a UAV "
      "closer than its body radius to an obstacle):")
    a("")
    a("| figure | scenario | seed | UAVs | collisions UAV-UAV / obstacle | min UAV distance (m) | min obstacle "
      "distance (m) | goals reached | run wall time (s) |")
    a("|---|---|---|---|---|---|---|---|---|")
    for fig, key in [("7a", "narrow_passage_5"), ("7b", "wall_6"), ("8", "forest_9"), ("9", "forest_3"),
                     ("10b, 12", "open_4")]:
        s = S[key]
        a("| %s | `%s` | %d | %d | %d / %d | %s | %s | %.0f %% | %.1f |" % (
            fig, key, s["seed"], s["agents"], s["collisions"]["uav_uav"], s["collisions"]["uav_obstacle"],
            f2(s["min_uav_distance_m"]), f2(s["min_obstacle_distance_m"]), 100 * s["goal_reached_fraction"],
            s["wall_time_s"]))
    a("")
    for line in ctx["run_notes"]:
        a(line)
        a("")
    for fig in ctx["figures"]:
        a("## %s" % fig["title"])
        a("")
        for img in fig["images"]:
            a("![%s](figures/%s)" % (fig["title"], img))
            a("")
        a("```")
        for cmd in fig["commands"]:
            a(cmd)
        a("```")
        a("")
        if fig.get("text"):
            a(fig["text"])
            a("")
    a("## What is not reproduced faithfully")
    a("")
    for g in ctx["gaps"]:
        a("- " + g)
    a("")
    with open(path, "w") as f:
        f.write("\n".join(L))


# ------------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin", "uvswarm"), help="the uvswarm binary")
    ap.add_argument("--docs", default=os.path.join(ROOT, "docs"), help="where RESULTS.md and figures/ go")
    ap.add_argument("--work", default=os.path.join(ROOT, "results", "report"), help="run data (replaced)")
    ap.add_argument("--jobs", type=int, default=2, help="parallel runs (default 2)")
    ap.add_argument("--quick", action="store_true", help="short runs, 1 seed, a subset of the sweeps (for tests)")
    args = ap.parse_args()
    binary = os.path.abspath(args.bin)
    if not os.access(binary, os.X_OK):
        sys.exit("report.py: %s is not an executable (build first: make build, or pass --bin)" % binary)
    t_start = time.time()
    work = os.path.abspath(args.work)
    docs = os.path.abspath(args.docs)
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    quick = args.quick
    scen = lambda n: os.path.join(ROOT, "scenarios", n + ".yaml")  # noqa: E731

    # ---- the runs
    dur = {"narrow_passage_5": None, "wall_6": None, "forest_9": None, "forest_3": None, "open_4": None}
    # Estimated cost (s on one core, measured on the shared machine); the longest start first.
    weights = {"narrow_passage_5": 14, "wall_6": 17, "forest_9": 60, "forest_3": 11, "open_4": 15}
    if quick:
        dur = {"narrow_passage_5": 12, "wall_6": 12, "forest_9": 12, "forest_3": 12, "open_4": 40}
    tasks, cmds = [], {}
    for name in dur:
        extra = FULL + (["duration=%g" % dur[name]] if dur[name] else [])
        out = os.path.join(work, name)
        argv = ["run", scen(name), "--out", out, "--seed", "1", "--threads", "1", "--quiet"] + sets(extra)
        tasks.append(Task("run " + name, argv, out, weights[name]))
        cmds[name] = "uvswarm " + " ".join(argv).replace(ROOT + "/", "").replace(work, "$WORK")
    sig_r = [0.0, 2.0] if quick else SIGMA_R
    sig_a = [0.0, 0.28] if quick else SIGMA_AZ
    seeds = "1" if quick else SIGMA_SEEDS
    sig_extra = SIGMA_LEVELS + (["duration=20"] if quick else [])
    n_seeds = 1 if quick else int(SIGMA_SEEDS.split("..")[1]) - int(SIGMA_SEEDS.split("..")[0]) + 1
    sweeps = []
    for key, other, values in [("perception.neighbors.sigma_r", "perception.neighbors.sigma_azimuth=0", sig_r),
                               ("perception.neighbors.sigma_azimuth", "perception.neighbors.sigma_r=0", sig_a)]:
        for v in values:
            out = os.path.join(work, "sweep_%s_%g" % (key.split(".")[-1], v))
            argv = ["sweep", scen("forest_9"), "--grid", "%s=%g" % (key, v), "--seeds", seeds, "--jobs", "1",
                    "--out", out, "--quiet"] + sets(sig_extra + [other])
            tasks.append(Task("sweep %s=%g" % (key.split(".")[-1], v), argv, out, 2.2 * n_seeds * (0.3 if quick else 1)))
            sweeps.append((key, v, out))
    sweep_cmd = ("uvswarm sweep scenarios/forest_9.yaml --grid perception.neighbors.sigma_r=V --seeds %s --jobs 1 "
                 "--set perception.neighbors.sigma_azimuth=0 %s   # V = %s; likewise sigma_azimuth=V with sigma_r=0, "
                 "V = %s" % (seeds, " ".join("--set " + s for s in sig_extra),
                             ", ".join("%g" % v for v in sig_r), ", ".join("%g" % v for v in sig_a)))
    fig6_out = os.path.join(work, "fig6")
    fig6_argv = ["figure-data", "fig6", os.path.join(HERE, "scenarios", "fig6_obstacles.yaml"), "--out", fig6_out,
                 "--quiet"] + sets(FULL + (["duration=15"] if quick else []))
    tasks.append(Task("figure-data fig6", fig6_argv, fig6_out, 3))
    fig13_out = os.path.join(work, "fig13")
    fig13_dur = 20 if quick else 300
    fig13_argv = ["figure-data", "fig13", "--out", fig13_out, "--duration", str(fig13_dur), "--quiet"]
    tasks.append(Task("figure-data fig13", fig13_argv, fig13_out, 10 if not quick else 2))
    uv_out = os.path.join(work, "uvframe")
    uv_argv = ["figure-data", "uvframe", scen("open_4"), "--time", "6" if quick else "30", "--out", uv_out,
               "--quiet"] + sets(FULL)
    tasks.append(Task("figure-data uvframe", uv_argv, uv_out, 2))
    camp_tasks = []
    for family, key, unit in CAMPAIGN_FAMILIES:
        out = os.path.join(work, "campaign_" + family)
        argv = ["campaign", os.path.join(ROOT, "scenarios", "families", family + ".yaml"), "--draws",
                "1" if quick else str(CAMPAIGN_DRAWS), "--seed", "1", "--jobs", "1", "--out", out, "--quiet"] + \
            sets(CAMPAIGN_LEVELS + (["duration=8"] if quick else []))
        tasks.append(Task("campaign " + family, argv, out, 1 if quick else 2.5 * (CAMPAIGN_DRAWS + 3)))
        camp_tasks.append((family, key, unit, out, argv))
    soak_out = os.path.join(work, "soak_forest")
    soak_argv = ["run", scen("soak_forest"), "--out", soak_out, "--seed", "1", "--threads", "1", "--resources",
                 "--quiet"] + (sets(["duration=60"]) if quick else [])
    tasks.insert(0, Task("run soak_forest", soak_argv, soak_out, 2 if quick else 130))  # the longest: first
    rel = lambda argv: "uvswarm " + " ".join(argv).replace(ROOT + "/", "").replace(work, "$WORK")  # noqa: E731

    n_fig = 12
    progress = Progress(sum(t.weight for t in tasks) + n_fig)
    runner = Runner(binary, args.jobs, progress)
    try:
        runner.run_all(tasks)
    except KeyboardInterrupt:
        progress.close()
        sys.exit("report.py: interrupted; figures and RESULTS.md left as they were")
    except RuntimeError as e:
        progress.close()
        sys.exit("report.py: %s" % e)
    runs_wall = time.time() - t_start

    # ---- the figures, into a staging directory
    stage = os.path.join(docs, ".figures-staging")
    if os.path.isdir(stage):
        shutil.rmtree(stage)
    os.makedirs(stage)
    try:
        S = {n: read_json(os.path.join(work, n, "summary.json")) for n in dur}
        figures = []
        fig6_times = fig6(fig6_out, os.path.join(stage, "fig6_particles.png"))
        progress.finish("fig6", 1)
        figures.append({"title": "Figure 6: virtual particles and the steering force",
                        "images": ["fig6_particles.png"], "commands": [rel(fig6_argv)],
                        "text": "One UAV (scenario `tools/report/scenarios/fig6_obstacles.yaml`: four poles and two "
                                "walls) at the %d instants with the most virtual particles (t = %s s). Bottom row: its "
                                "laser returns, the circles and segments it extracted, the particles' positions x_iv "
                                "(red) and velocities v_iv (blue), the steering force f (red arrow), in its heading "
                                "frame; grey disc: R_o." % (len(fig6_times), ", ".join("%.1f" % t for t in fig6_times))})
        fig_top_side(os.path.join(work, "narrow_passage_5"), os.path.join(stage, "fig7a_narrow_passage.png"),
                     "Figure 7a: narrow passage, 5 UAVs")
        progress.finish("fig7a", 1)
        fig_top_side(os.path.join(work, "wall_6"), os.path.join(stage, "fig7b_wall.png"), "Figure 7b: wall, 6 UAVs")
        progress.finish("fig7b", 1)
        figures.append({"title": "Figure 7: narrow passage (a) and wall (b)",
                        "images": ["fig7a_narrow_passage.png", "fig7b_wall.png"],
                        "commands": [cmds["narrow_passage_5"], cmds["wall_6"]]})
        fig8(os.path.join(work, "forest_9"), os.path.join(stage, "fig8a_forest9_views.png"),
             os.path.join(stage, "fig8bcd_forest9_distances.png"))
        progress.finish("fig8", 1)
        figures.append({"title": "Figure 8: forest of 9",
                        "images": ["fig8a_forest9_views.png", "fig8bcd_forest9_distances.png"],
                        "commands": [cmds["forest_9"]],
                        "text": "Per-UAV curves computed from `trajectories.csv` and `world.json`; the black dashed "
                                "lines are the swarm-wide values of `metrics.csv`."})
        fig9(os.path.join(work, "forest_3"), os.path.join(stage, "fig9c_forest3_lattice.png"),
             os.path.join(stage, "fig9d_forest3_distances.png"))
        progress.finish("fig9", 1)
        figures.append({"title": "Figure 9: forest of 3 with the α-lattice",
                        "images": ["fig9c_forest3_lattice.png", "fig9d_forest3_distances.png"],
                        "commands": [cmds["forest_3"]],
                        "text": "The α-lattice at an instant: an edge between two UAVs closer than the model's "
                                "interaction radius R_n, and the triangles of mutually connected triples that are "
                                "Delaunay triangles of the horizontal positions."})
        fig10b(os.path.join(work, "open_4"), os.path.join(stage, "fig10b_open4_distances.png"))
        progress.finish("fig10b", 1)
        figures.append({"title": "Figure 10b: open space, UVDAR in the loop",
                        "images": ["fig10b_open4_distances.png"], "commands": [cmds["open_4"]]})

        def sweep_rows(key):
            out = []
            for k, v, d in sweeps:
                if k == key:
                    out.append((v, read_sweep(os.path.join(d, "sweep.csv"))))
            return out

        f11 = fig11(sweep_rows("perception.neighbors.sigma_r"), sweep_rows("perception.neighbors.sigma_azimuth"),
                    os.path.join(stage, "fig11_sigma.png"))
        progress.finish("fig11", 1)
        figures.append({"title": "Figure 11: minimum and mean distance against σ_r and σ_ψ",
                        "images": ["fig11_sigma.png"], "commands": [sweep_cmd],
                        "text": "Each point: %d seeds of forest_9 (a new forest per seed); marker = mean over the "
                                "seeds, bars = min–max; red labels count UAV-UAV contacts. Levels: noisy neighbors "
                                "(the figure is about this noise model), full flight, and known obstacles (the laser "
                                "would double the cost of these runs and is not what the figure is about)." % n_seeds})
        err = uvdar_errors(os.path.join(work, "open_4"))
        f12 = fig12(err, os.path.join(stage, "fig12_uvdar_errors.png"))
        progress.finish("fig12", 1)
        figures.append({"title": "Figure 12: UVDAR errors in the moving swarm",
                        "images": ["fig12_uvdar_errors.png"], "commands": [cmds["open_4"]],
                        "text": "From `neighbors.csv` of the open_4 run: every UAV's estimate of every neighbor it "
                                "tracked (the model's input, in its estimated heading frame) against the truth of the "
                                "same instant in its true heading frame; %d rows matched to a UAV, %d not (an ID "
                                "no UAV near the estimate carries)." % (err["rows"], err["unmatched"])})
        f13 = fig13(fig13_out, os.path.join(stage, "fig13_ground_camera.png"))
        progress.finish("fig13", 1)
        figures.append({"title": "Figure 13: one UAV against a static ground UVDAR camera",
                        "images": ["fig13_ground_camera.png"], "commands": [rel(fig13_argv)],
                        "text": "The observer: the paper's two cameras on a static body 1 m above the ground; the "
                                "target flies %s. Its frames go through the onboard pipeline and the neighbor filter "
                                "(10 Hz fixes); the UVDAR curve is the confirmed track. Fix-level 3D RMSE (before the "
                                "filter) %s m over %d fixes." % (f13["path"], f2(f13["fix_rmse_3d_m"]), f13["fixes"])})
        uvj = fig_uvframe(uv_out, os.path.join(stage, "fig2_4_uv_frame.png"))
        progress.finish("fig2/4", 1)
        figures.append({"title": "Figures 2 and 4: a UV frame from a swarm member",
                        "images": ["fig2_4_uv_frame.png"], "commands": [rel(uv_argv)],
                        "text": "Camera '%s' of UAV %d at t = %.2f s of the open_4 run (the camera with the most "
                                "decoded markers within 0.3 s after the requested time). Estimated neighbors are "
                                "the agent's confirmed tracks projected with its own position and yaw estimate; truth "
                                "centres are projected with the true position and yaw (the UV sensor renders every "
                                "UAV level, as `sim::UvTruth` carries no attitude)." % (uvj["camera_name"], uvj["agent"] + 1,
                                                                           uvj["t_s"])})

        camp = [(f, k, u, read_sweep(os.path.join(out, "campaign.csv"))) for f, k, u, out, _ in camp_tasks]
        camp_stats = fig_campaign(camp, os.path.join(stage, "fig_campaign.png"))
        progress.finish("campaign figure", 1)
        figures.append({"title": "Campaigns: scenarios drawn from the families",
                        "images": ["fig_campaign.png"], "commands": [rel(a_) for *_, a_ in camp_tasks],
                        "text": "Each point is one draw of `scenarios/families/<family>.yaml` (docs/scenarios.md, "
                                "\"Scenario families and campaigns\"), at noisy neighbors (σ_r 0.3 m, σ_ψ 0.05 rad), "
                                "known obstacles and full flight: a draw at the complete system costs 1–2 min of "
                                "one core, too much for this command. Per family (draws, contacts, draws with every "
                                "goal, lowest minimum, draws below 1.5 m): %s." % "; ".join(
                                    "%s %d, %d, %d, %s m, %d" % (f, st["draws"], st["contacts"], st["all_goals"],
                                                                  f2(st["min_m"]), st["below_1_5"])
                                    for f, st in camp_stats.items())})

        soak = fig_soak(soak_out, os.path.join(stage, "fig_soak.png"))
        progress.finish("soak figure", 1)
        figures.append({"title": "The soak: an hour of flight through a forest",
                        "images": ["fig_soak.png"], "commands": [rel(soak_argv)],
                        "text": "`scenarios/soak_forest.yaml`: %d UAVs fly a 30 m square of goals through a forest "
                                "at the complete system for %.0f s of simulated time (%.0f s of wall time, one "
                                "thread). The process's resident memory (`resources.csv`, every 10 s): %s MiB at "
                                "10 min, %s MiB at the end (%+.2f %%), at most %s MiB. Contacts: %d UAV-UAV, %d "
                                "UAV-obstacle; the lowest UAV distance %s m; goals reached %.1f of the %d listed, per "
                                "UAV on average; non-finite values in the run's CSV files: %d." % (
                                    soak["agents"], soak["sim_time_s"], soak["wall_time_s"], f2(soak["rss_10min"]),
                                    f2(soak["rss_end"]), soak["rss_growth_pct"], f2(soak["rss_max"]), soak["uav_uav"],
                                    soak["uav_obstacle"], f2(soak["min_uav_m"]), soak["goals_mean"], soak["goals"],
                                    soak["non_finite"])})

        # ---- the table
        f3 = S["forest_3"]
        f3_min = min(v for v in [f3["min_uav_distance_m"], f3["min_obstacle_distance_m"]] if v is not None)
        o4 = S["open_4"]
        spacing = o4["model"]["pair_spacing_m"]
        table = []
        table.append(("3 UAVs in a forest: min distance to a UAV or obstacle (m)", f2(PAPER["forest3_min_dist_m"]),
                      f2(f3_min), "forest_3 run: min(min UAV %s, min obstacle %s)" % (
                          f2(f3["min_uav_distance_m"]), f2(f3["min_obstacle_distance_m"])),
                      diff_sentence(f3_min, PAPER["forest3_min_dist_m"], "m",
                                    "our minimum is the distance to a trunk's surface (truth), and the model (R_o = %.1f m, "
                                    "obstacles inflated by `swarm.obstacle_margin`) passes trunks closer than it keeps "
                                    "to UAVs; the paper measured on real GNSS positions." % f3["model"]["obstacle_radius_m"],
                                    "our tuned pair spacing is %.2f m (summary `model.pair_spacing_m`), wider than "
                                    "the paper's flights kept." % f3["model"]["pair_spacing_m"])))
        table.append(("4 UAVs, UVDAR in the loop: min inter-UAV distance (m)", f2(PAPER["open4_min_uav_m"]),
                      f2(o4["min_uav_distance_m"]), "open_4 run, `min_uav_distance_m`",
                      diff_sentence(o4["min_uav_distance_m"], PAPER["open4_min_uav_m"], "m",
                                    "the minimum is one instant of a %.0f s run; our tuned pair spacing is %.2f m." %
                                    (o4["sim_time_s"], spacing),
                                    "our tuned pair spacing is %.2f m (`model.pair_spacing_m`) and our simulated UVDAR "
                                    "errs less than the real one (next rows)." % spacing)))
        cause_uv = ("our truth is exact while the paper's reference was GNSS-fused estimates (metre-level error of its "
                    "own), and our renderer has no motion blur, lens dirt or calibration error.")
        table.append(("UVDAR in a moving swarm: distance RMSE (m)", f2(PAPER["uvdar_rmse_distance_m"]),
                      f2(f12["distance"]["rmse"], 3), "open_4 `neighbors.csv` (%d estimates)" % err["rows"],
                      diff_sentence(f12["distance"]["rmse"], PAPER["uvdar_rmse_distance_m"], "m", cause_uv, cause_uv)))
        table.append(("UVDAR in a moving swarm: azimuth RMSE (rad)", f2(PAPER["uvdar_rmse_azimuth_rad"]),
                      f2(f12["azimuth"]["rmse"], 3), "same",
                      diff_sentence(f12["azimuth"]["rmse"], PAPER["uvdar_rmse_azimuth_rad"], "rad",
                                    "bearing comes from sub-pixel marker centroids in images without blur or lens "
                                    "error, and the full flight level's heading estimate (AHRS and estimator) adds "
                                    "little yaw error.",
                                    cause_uv)))
        table.append(("UVDAR in a moving swarm: 3D position RMSE (m)", f2(PAPER["uvdar_rmse_position_m"]),
                      f2(f12["position"]["rmse"], 3), "same",
                      diff_sentence(f12["position"]["rmse"], PAPER["uvdar_rmse_position_m"], "m", cause_uv, cause_uv)))
        cause_rtk = ("our target flies a smooth prescribed path (%s) and the images are simulated; the paper's RTK "
                     "reference is good to 2 cm (the paper's figure), so there the difference is UVDAR's own error in "
                     "real images." % f13["path"])
        table.append(("one UAV vs a ground camera: 3D RMSE (m)", f2(PAPER["rtk_rmse_3d_m"]),
                      f2(f13["track_rmse_3d_m"], 3), "`figure-data fig13`, %.0f s, track" % f13["duration_s"],
                      diff_sentence(f13["track_rmse_3d_m"], PAPER["rtk_rmse_3d_m"], "m", cause_rtk, cause_rtk)))
        table.append(("one UAV vs a ground camera: median 3D error (m)", f2(PAPER["rtk_median_3d_m"]),
                      f2(f13["track_median_3d_m"], 3), "same",
                      diff_sentence(f13["track_median_3d_m"], PAPER["rtk_median_3d_m"], "m", cause_rtk, cause_rtk)))
        for name, lab, unit in [("sigma_r", "σ_r", "m"), ("sigma_azimuth", "σ_ψ", "rad")]:
            r = f11[name]
            slope, rho = trend(r["sigma"], r["min_uav_distance_m"])
            first, last = r["min_uav_distance_m"][0], r["min_uav_distance_m"][-1]
            w_first, w_last = r["min_uav_distance_m_worst"][0], r["min_uav_distance_m_worst"][-1]
            # Is the change of the mean beyond its noise? Twice the standard error of the difference.
            se = math.sqrt((r["min_uav_distance_m_sd"][0] ** 2 + r["min_uav_distance_m_sd"][-1] ** 2) / r["seeds"])
            ours = ("mean %s → %s m from %s = %g to %g %s (slope %+.3f m/%s, Spearman ρ %+.2f); worst seed %s → %s m; "
                    "%d seeds" % (f2(first), f2(last), lab, r["sigma"][0], r["sigma"][-1], unit, slope, unit, rho,
                                  f2(w_first), f2(w_last), r["seeds"]))
            change = last - first
            if change < -2 * se and slope < 0:
                sent = "Same direction as the paper: the mean minimum falls by %.2f m (more than twice its standard " \
                       "error, %.2f m)" % (-change, se)
            elif abs(change) <= 2 * se:
                sent = "Unlike the paper, the mean minimum does not change beyond its noise (%+.2f m, twice the " \
                       "standard error %.2f m)" % (change, 2 * se)
            else:
                sent = "Unlike the paper, the mean minimum rises by %.2f m (beyond twice its standard error, %.2f m)" \
                       % (change, 2 * se)
            sent += "; the worst seed's minimum %s (%s → %s m). " % (
                "falls" if w_last < w_first else "does not fall", f2(w_first), f2(w_last))
            if not (change < -2 * se and slope < 0):
                sent += ("Our UAVs smooth the noisy detections with an alpha-beta filter per neighbor (docs/scenarios.md, "
                         "swarm.tracker), the MPC smooths the commands and the approach-speed cap (flight.approach_decel) "
                         "slows closing on a neighbor that looks near, so zero-mean noise does not bring UAVs closer on "
                         "average%s; not investigated further." % (
                             "; it shows in the worst case" if w_last < w_first else ""))
            table.append(("simulation: min distance against %s" % lab, "declines (exponentially)", ours,
                          "`sweep` forest_9, per-run minimum over %d seeds" % r["seeds"], sent))

        # Runs with contacts or missed goals, said plainly.
        run_notes = []
        for fig_, key in [("7a", "narrow_passage_5"), ("7b", "wall_6"), ("8", "forest_9"), ("9", "forest_3"),
                          ("10b", "open_4")]:
            s_ = S[key]
            c_ = s_["collisions"]
            if quick:
                continue  # the runs were cut short: nothing to say
            if c_["uav_uav"] or c_["uav_obstacle"] or c_["uav_ground"] or s_["goal_reached_fraction"] < 1.0:
                run_notes.append(
                    "**%s** (figure %s): %d UAV-UAV, %d UAV-obstacle and %d UAV-ground contacts, %.0f %% of the goals reached in %.0f s. "
                    "The README and docs/flight.md (\"Integration\") list these as known limits of the `full` flight "
                    "level (obstacle contacts in a few runs, wall_6 missing goals within its 60 s)."
                    % (key, fig_, c_["uav_uav"], c_["uav_obstacle"], c_["uav_ground"], 100 * s_["goal_reached_fraction"],
                       s_["sim_time_s"]))

        gaps = [
            "Figure 13's flight is a prescribed smooth path (no flight stack, no wind), not a piloted UAV; the truth is "
            "exact where the paper had RTK (2 cm).",
            "Figure 12's reference is our exact truth; the paper compared with GNSS-fused estimates, whose own error is "
            "part of its histograms.",
            "Figure 11: the paper's scenario for the σ analysis is not given; we use forest_9 with %d seeds per point "
            "(README: the trend needs ~40 seeds to show clearly over seed-to-seed spread)." % n_seeds,
            "Figure 9c's lattice is drawn from the true positions, not from what each UAV perceived.",
            "Figure 6 is drawn from one run's snapshots in 2D (the paper's upper row is a Gazebo render).",
        ]
        if quick:
            gaps.insert(0, "QUICK MODE: runs shortened to a few seconds, one seed, two σ values; the numbers are "
                           "not results.")
        wall_s = time.time() - t_start
        ctx = {"summaries": S, "table": table, "run_notes": run_notes, "figures": figures, "gaps": gaps, "quick": quick, "jobs": args.jobs,
               "wall_s": wall_s, "date": time.strftime("%Y-%m-%d %H:%M"),
               "command": "make figures" if not quick else "tools/report/report.py --quick",
               "work_rel": os.path.relpath(work, ROOT)}
        write_results(os.path.join(stage, "RESULTS.md"), ctx)
        # Numbers for tests and tools: every value of the table, machine-readable.
        with open(os.path.join(stage, "results.json"), "w") as f:
            json.dump({"table": [list(r) for r in table], "fig11": f11, "fig12": f12,
                       "fig13": {k: f13[k] for k in ["track_rmse_3d_m", "track_median_3d_m", "fix_rmse_3d_m",
                                                     "tracked_fraction"]},
                       "forest3_min_m": f3_min, "open4_min_uav_m": o4["min_uav_distance_m"], "campaigns": camp_stats,
                       "soak": soak,
                       "runs_wall_s": runs_wall, "wall_s": wall_s, "quick": quick,
                       "task_wall_s": {t.name: t.wall_s for t in tasks}}, f, indent=1)
        progress.finish("RESULTS.md", 0)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        progress.close()
        raise

    # ---- commit: one rename per file
    figdir = os.path.join(docs, "figures")
    os.makedirs(figdir, exist_ok=True)
    for name in sorted(os.listdir(stage)):
        if name.endswith(".png"):
            os.replace(os.path.join(stage, name), os.path.join(figdir, name))
    os.replace(os.path.join(stage, "results.json"), os.path.join(figdir, "results.json"))
    os.replace(os.path.join(stage, "RESULTS.md"), os.path.join(docs, "RESULTS.md"))
    shutil.rmtree(stage, ignore_errors=True)
    progress.close()
    n_png = len([f for f in os.listdir(figdir) if f.startswith("fig") and f.endswith(".png")])
    print("report: %d figures in %s, %s (%.1f min)" % (n_png, os.path.relpath(figdir, ROOT),
                                                       os.path.relpath(os.path.join(docs, "RESULTS.md"), ROOT),
                                                       (time.time() - t_start) / 60.0))


if __name__ == "__main__":
    main()
