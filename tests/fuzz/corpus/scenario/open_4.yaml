# Figure 10 of the paper: 4 UAVs in open space, a sequence of goals (UVDAR in the loop in the
# paper; here the neighbor model is chosen by perception.neighbors.model).
name: open_4
duration: 180         # s
seed: 1
swarm:
  count: 4
  start: {center: [0.0, 0.0, 5.0], radii: [3.5, 3.5, 1.5], min_spacing: 3.0}
  goals:
    - [30.0, 0.0, 5.0]
    - [30.0, 30.0, 6.0]
    - [0.0, 30.0, 5.0]
    - [0.0, 0.0, 5.0]
perception:
  # The complete system of the paper's figure 5 (docs/scenarios.md): neighbors seen in rendered UV
  # frames, obstacles from the UAV's own 2D laser, the 6-DoF flight stack. The cheaper levels are one
  # --set away: perception.neighbors.model=ideal|noisy|uvdar-points, perception.obstacles.model=known,
  # flight.model=kinematic.
  neighbors: {model: uvdar}
  obstacles: {model: lidar}
flight: {model: full}
