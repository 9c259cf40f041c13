# Scale test: 1000 UAVs in open space, one goal (kinematic flight, ideal perception).
name: scale_1000
duration: 60          # s
seed: 1
swarm:
  count: 1000
  start: {center: [0.0, 0.0, 15.0], radii: [40.0, 40.0, 8.0], min_spacing: 3.0}
  goal: [100.0, 0.0, 15.0]
perception:
  neighbors: {model: ideal, range: 8.0}   # R_n: farther neighbors are ignored by the model anyway
  obstacles: {model: known}
flight: {model: kinematic}
output: {metrics_rate: 2.0, connectivity_rate: 0.1, trajectory_rate: 1.0}
