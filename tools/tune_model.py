#!/usr/bin/python3
"""Random search over the swarming model's weights with `uvswarm sweep`.

Every candidate runs the five paper scenarios with ideal and with noisy neighbors
(sigma_r = 0.3 m, sigma_azimuth = 0.05 rad), seeds 1..N, and is scored by its failed runs
(any collision, a goal not reached, min_uav_distance_m < 1.5). Results go to a CSV, best first.

  /usr/bin/python3 tools/tune_model.py --uvswarm build/bin/uvswarm --candidates 60 --out /tmp/tune.csv
"""
import argparse, csv, itertools, os, random, subprocess, sys, tempfile

SCENARIOS = ["narrow_passage_5", "wall_6", "forest_9", "forest_3", "open_4"]
NOISY = ["perception.neighbors.model=noisy", "perception.neighbors.sigma_r=0.3",
         "perception.neighbors.sigma_azimuth=0.05"]
SPACE = {
    "swarm.model.obstacle_radius": [1.5, 2.0, 2.5, 3.0],
    "swarm.model.obstacle_weight": [10, 20, 30, 40, 60],
    "swarm.model.goal_weight": [5, 8, 12, 16, 24],
    "swarm.model.obstacle_circulation_weight": [0.0, 0.1, 0.25, 0.5],
    "swarm.model.cohesion_weight": [0.5, 1.0],
    "swarm.model.desired_spacing": [3.0, 3.5, 4.0],
    "swarm.model.obstacle_aggregation": ["sum", "nearest"],
    "swarm.model.obstacle_velocity_weight": [1, 3],
}


def evaluate(uvswarm, root, sets, seeds, workdir):
    failed, details = 0, []
    for scenario, noisy in itertools.product(SCENARIOS, [False, True]):
        out = os.path.join(workdir, f"{scenario}-{int(noisy)}")
        cmd = [uvswarm, "sweep", os.path.join(root, "scenarios", scenario + ".yaml"), "--seeds", seeds,
               "--out", out, "--quiet"]
        for s in sets + (NOISY if noisy else []):
            cmd += ["--set", s]
        subprocess.run(cmd, check=True)
        rows = list(csv.DictReader(open(os.path.join(out, "sweep.csv"))))
        bad = [r for r in rows if int(r["collisions.uav_uav"]) + int(r["collisions.uav_obstacle"]) + int(r["collisions.uav_ground"]) > 0
               or float(r["goal_reached_fraction"]) < 1.0 or float(r["min_uav_distance_m"] or 0) < 1.5]
        failed += len(bad)
        details.append(f"{scenario}{'~' if noisy else ''}:{len(bad)}")
    return failed, " ".join(details)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--uvswarm", default="build/bin/uvswarm")
    ap.add_argument("--candidates", type=int, default=40)
    ap.add_argument("--seeds", default="1..10")
    ap.add_argument("--rng", type=int, default=1, help="seed of the random search")
    ap.add_argument("--fixed", action="append", default=[], help="key=value held fixed (repeatable)")
    ap.add_argument("--out", default="tune.csv")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    rng = random.Random(a.rng)
    fixed = dict(kv.split("=", 1) for kv in a.fixed)
    results = []
    with tempfile.TemporaryDirectory() as work:
        for k in range(a.candidates):
            cand = {key: rng.choice(vals) for key, vals in SPACE.items() if key not in fixed}
            cand.update(fixed)
            sets = [f"{key}={v}" for key, v in cand.items()]
            failed, details = evaluate(a.uvswarm, root, sets, a.seeds, work)
            results.append((failed, details, cand))
            print(f"[{k + 1}/{a.candidates}] failed {failed:3d}  {details}  {' '.join(sets)}", flush=True)
    results.sort(key=lambda r: r[0])
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["failed", "details"] + list(results[0][2].keys()))
        for failed, details, cand in results:
            w.writerow([failed, details] + list(cand.values()))
    print("best:", results[0][0], "failed;", " ".join(f"--set {k}={v}" for k, v in results[0][2].items()))


if __name__ == "__main__":
    sys.exit(main())
