#!/usr/bin/env bash
# Prints the Markdown tables of docs/swarm_model.md: the five paper scenarios, ideal and noisy
# neighbors (sigma_r = 0.3 m, sigma_azimuth = 0.05 rad), seeds 1..N with the tuned model, and the
# printed model with ideal neighbors.   usage: tools/acceptance_table.sh [build/bin/uvswarm] [1..10]
set -euo pipefail
uvswarm=${1:-build/bin/uvswarm}
seeds=${2:-1..10}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scenarios=(narrow_passage_5 wall_6 forest_9 forest_3 open_4)
# The shipped scenarios default to uvdar + lidar + full flight; these tables are of the foundation's levels.
cheap=(--set perception.obstacles.model=known --set flight.model=kinematic)
noisy=(--set perception.neighbors.model=noisy --set perception.neighbors.sigma_r=0.3 --set perception.neighbors.sigma_azimuth=0.05)

summarize() {  # label1 label2 sweep.csv
  /usr/bin/python3 - "$@" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[3])))
coll = sum(int(r["collisions.uav_uav"]) + int(r["collisions.uav_obstacle"]) + int(r["collisions.uav_ground"]) for r in rows)
md = min(float(r["min_uav_distance_m"]) for r in rows)
mo = min(float(r["min_obstacle_distance_m"]) if r["min_obstacle_distance_m"] else float("inf") for r in rows)
goal = sum(float(r["goal_reached_fraction"]) for r in rows) / len(rows)
t = [float(r["time_to_goal_s"]) for r in rows if r["time_to_goal_s"]]
mean = sum(float(r["mean_uav_distance_m"]) for r in rows) / len(rows)
ttg = f"{sum(t) / len(t):.0f} / {max(t):.0f}" if t else "–"
mos = f"{mo:.2f}" if mo != float("inf") else "–"
print(f"| {sys.argv[1]} | {sys.argv[2]} | {coll} | {md:.2f} | {mos} | {goal:.2f} | {ttg} | {mean:.2f} |")
PY
}

echo "| scenario | neighbors | collisions | min UAV distance (m) | min obstacle distance (m) | goals reached | time to goal, mean / max (s) | mean UAV distance (m) |"
echo "|---|---|---|---|---|---|---|---|"
for s in "${scenarios[@]}"; do
  "$uvswarm" sweep "$root/scenarios/$s.yaml" --seeds "$seeds" "${cheap[@]}" --set perception.neighbors.model=ideal --quiet --out "$work/$s-ideal"
  summarize "$s" ideal "$work/$s-ideal/sweep.csv"
  "$uvswarm" sweep "$root/scenarios/$s.yaml" --seeds "$seeds" "${cheap[@]}" "${noisy[@]}" --quiet --out "$work/$s-noisy"
  summarize "$s" noisy "$work/$s-noisy/sweep.csv"
done
echo
echo "The printed model (swarm.model.preset=printed), ideal neighbors:"
echo
echo "| scenario | neighbors | collisions | min UAV distance (m) | min obstacle distance (m) | goals reached | time to goal, mean / max (s) | mean UAV distance (m) |"
echo "|---|---|---|---|---|---|---|---|"
for s in "${scenarios[@]}"; do
  "$uvswarm" sweep "$root/scenarios/$s.yaml" --seeds "$seeds" "${cheap[@]}" --set perception.neighbors.model=ideal \
    --set swarm.model.preset=printed --quiet --out "$work/$s-printed"
  summarize "$s" ideal "$work/$s-printed/sweep.csv"
done
