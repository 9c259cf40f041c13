# Figure 9 of the paper: 3 UAVs through an artificial forest, from (12.8, 7.0) to (-50, 25).
name: forest_3
duration: 150         # s
seed: 1
world:
  forest:
    min: [-40.0, -2.0]
    max: [4.0, 34.0]
    density: 0.03
    min_spacing: 4.0
    radius_min: 0.1
    radius_max: 0.25
    height: 10.0      # artificial obstacles, well above the flight altitude
swarm:
  count: 3
  start: {center: [12.8, 7.0, 3.0], radii: [3.0, 3.0, 1.0], min_spacing: 3.0}
  goal: [-50.0, 25.0, 3.0]
perception:
  # The complete system of the paper's figure 5 (docs/scenarios.md): neighbors seen in rendered UV
  # frames, obstacles from the UAV's own 2D laser, the 6-DoF flight stack. The cheaper levels are one
  # --set away: perception.neighbors.model=ideal|noisy|uvdar-points, perception.obstacles.model=known,
  # flight.model=kinematic.
  neighbors: {model: uvdar}
  obstacles: {model: lidar}
flight: {model: full}
