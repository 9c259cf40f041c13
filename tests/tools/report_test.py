#!/usr/bin/python3
"""ctest `tools.report_quick`: runs tools/report/report.py --quick into a temporary directory and checks
that every figure and RESULTS.md were written and that the numbers of RESULTS.md are the ones of the run
data it just produced (recomputed here independently from the run files).

    /usr/bin/python3 tests/tools/report_test.py PATH/TO/uvswarm

Exit 77 (ctest: skipped) when /usr/bin/python3 lacks matplotlib or numpy.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

try:
    import matplotlib  # noqa: F401
    import numpy as np
except ImportError as e:
    print("SKIP: %s lacks matplotlib/numpy (%s); install python3-matplotlib" % (sys.executable, e))
    sys.exit(77)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FIGURES = ["fig6_particles.png", "fig7a_narrow_passage.png", "fig7b_wall.png", "fig8a_forest9_views.png",
           "fig8bcd_forest9_distances.png", "fig9c_forest3_lattice.png", "fig9d_forest3_distances.png",
           "fig10b_open4_distances.png", "fig11_sigma.png", "fig12_uvdar_errors.png", "fig13_ground_camera.png",
           "fig2_4_uv_frame.png", "fig_campaign.png", "fig_soak.png"]

failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
        print("FAIL: " + msg)


def cell_number(cell):
    """The first number of a table cell."""
    tok = cell.replace("→", " ").split()
    for t in tok:
        try:
            return float(t)
        except ValueError:
            pass
    return None


def main():
    binary = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(ROOT, "build", "bin", "uvswarm")
    with tempfile.TemporaryDirectory(prefix="uvswarm-report-") as tmp:
        docs, work = os.path.join(tmp, "docs"), os.path.join(tmp, "work")
        r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "report", "report.py"), "--quick", "--bin",
                            binary, "--docs", docs, "--work", work], capture_output=True, text=True)
        print(r.stdout[-2000:])
        print(r.stderr[-3000:])
        if r.returncode != 0:
            print("FAIL: report.py exited with %d" % r.returncode)
            return 1
        figdir = os.path.join(docs, "figures")
        for f in FIGURES:
            p = os.path.join(figdir, f)
            check(os.path.isfile(p) and os.path.getsize(p) > 5000, "figure %s missing or tiny" % f)
            with open(p, "rb") as fh:
                check(fh.read(8) == b"\x89PNG\r\n\x1a\n", "%s is not a PNG" % f)
        check(not os.path.exists(os.path.join(docs, ".figures-staging")), "the staging directory was left behind")
        md_path = os.path.join(docs, "RESULTS.md")
        check(os.path.isfile(md_path), "RESULTS.md missing")
        md = open(md_path).read()
        for f in FIGURES:
            check("(figures/%s)" % f in md, "RESULTS.md does not embed %s" % f)
        check("quick mode" in md.lower(), "RESULTS.md of a quick run does not say so")
        res = json.load(open(os.path.join(figdir, "results.json")))

        # The table of RESULTS.md, row by row: the "ours" column must be what the run data say.
        rows = {}
        for line in md.splitlines():
            if line.startswith("| ") and line.count("|") >= 6:
                cells = [c.strip() for c in line.strip("|").split("|")]
                rows[cells[0]] = cells
        ours = lambda key: cell_number(next(v for k, v in rows.items() if k.startswith(key))[2])  # noqa: E731

        o4 = json.load(open(os.path.join(work, "open_4", "summary.json")))
        check(abs(ours("4 UAVs, UVDAR in the loop") - o4["min_uav_distance_m"]) < 0.006,
              "open_4 min distance in RESULTS.md differs from summary.json")
        f3 = json.load(open(os.path.join(work, "forest_3", "summary.json")))
        f3_min = min(v for v in [f3["min_uav_distance_m"], f3["min_obstacle_distance_m"]] if v is not None)
        check(abs(ours("3 UAVs in a forest") - f3_min) < 0.006, "forest_3 min distance differs from summary.json")

        # UVDAR errors, recomputed from neighbors.csv.
        with open(os.path.join(work, "open_4", "neighbors.csv")) as fh:
            rd = list(csv.DictReader(fh))
        d2 = a2 = p2 = 0.0
        n = 0
        for row in rd:
            if int(row["agent"]) < 0:
                continue
            e = [float(row[k]) for k in ("x_H_m", "y_H_m", "z_H_m")]
            t = [float(row[k]) for k in ("true_x_H_m", "true_y_H_m", "true_z_H_m")]
            d = math.dist(e, [0, 0, 0]) - math.dist(t, [0, 0, 0])
            a = math.atan2(e[1], e[0]) - math.atan2(t[1], t[0])
            a = (a + math.pi) % (2 * math.pi) - math.pi
            d2 += d * d
            a2 += a * a
            p2 += math.dist(e, t) ** 2
            n += 1
        check(n > 0, "open_4 neighbors.csv has no matched UVDAR estimate")
        if n:
            check(abs(ours("UVDAR in a moving swarm: distance RMSE") - math.sqrt(d2 / n)) < 0.0006,
                  "distance RMSE differs from neighbors.csv")
            check(abs(ours("UVDAR in a moving swarm: azimuth RMSE") - math.sqrt(a2 / n)) < 0.0006,
                  "azimuth RMSE differs from neighbors.csv")
            check(abs(ours("UVDAR in a moving swarm: 3D position RMSE") - math.sqrt(p2 / n)) < 0.0006,
                  "3D RMSE differs from neighbors.csv")

        # Figure 13, recomputed from fig13.csv (the track column).
        with open(os.path.join(work, "fig13", "fig13.csv")) as fh:
            errs = [float(r["track_error_m"]) for r in csv.DictReader(fh) if r["track_error_m"] != ""]
        check(len(errs) > 0, "fig13.csv has no tracked sample")
        if errs:
            check(abs(ours("one UAV vs a ground camera: 3D RMSE") - math.sqrt(sum(e * e for e in errs) / len(errs)))
                  < 0.002, "fig13 RMSE differs from fig13.csv")
            check(abs(ours("one UAV vs a ground camera: median") - float(np.median(errs))) < 0.002,
                  "fig13 median differs from fig13.csv")

        # Figure 11: the first σ_r point's mean minimum distance, from its sweep.csv.
        sw = os.path.join(work, "sweep_sigma_r_0", "sweep.csv")
        with open(sw) as fh:
            mins = [float(r["min_uav_distance_m"]) for r in csv.DictReader(fh)]
        check(abs(ours("simulation: min distance against σ_r") - sum(mins) / len(mins)) < 0.006,
              "fig11 sigma_r = 0 point differs from sweep.csv")
        check(abs(res["fig11"]["sigma_r"]["min_uav_distance_m"][0] - sum(mins) / len(mins)) < 1e-9,
              "results.json fig11 differs from sweep.csv")
        # The campaign figure's numbers, from each family's campaign.csv.
        for family in ("forest", "gap", "wall", "pillars", "open"):
            with open(os.path.join(work, "campaign_" + family, "campaign.csv")) as fh:
                rows = list(csv.DictReader(fh))
            check(len(rows) == res["campaigns"][family]["draws"], "campaign %s: draws differ from campaign.csv" % family)
            check(abs(min(float(r["min_uav_distance_m"]) for r in rows) - res["campaigns"][family]["min_m"]) < 1e-9,
                  "campaign %s: lowest minimum differs from campaign.csv" % family)
        # The soak's memory, from its resources.csv.
        with open(os.path.join(work, "soak_forest", "resources.csv")) as fh:
            rss = [float(r["rss_MiB"]) for r in csv.DictReader(fh)]
        check(len(rss) >= 2 and all(v > 1.0 for v in rss), "soak resources.csv has no plausible RSS sample")
        check(rss and ("%.2f MiB at the end" % rss[-1]) in md, "the soak's final RSS differs from resources.csv")
        print("report quick run: %.1f s wall" % res["wall_s"])
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
