# Figure 8 of the paper: 9 UAVs through a dense forest of trunks (~250 s).
name: forest_9
duration: 250         # s
seed: 1
world:
  forest:             # Regenerated from the seed: every seed flies a different forest.
    min: [-9.0, -14.0]
    max: [13.0, 14.0]
    density: 0.06     # trunks per m^2 (about 37 trunks)
    min_spacing: 3.0  # m between trunk centres
    radius_min: 0.15
    radius_max: 0.35
    height: 20.0
swarm:
  count: 9
  start: {center: [-15.5, 0.0, 5.0], radii: [6.0, 10.0, 2.5], min_spacing: 4.0}
  goal: [20.0, 0.0, 5.0]
perception:
  # The complete system of the paper's figure 5 (docs/scenarios.md): neighbors seen in rendered UV
  # frames, obstacles from the UAV's own 2D laser, the 6-DoF flight stack. The cheaper levels are one
  # --set away: perception.neighbors.model=ideal|noisy|uvdar-points, perception.obstacles.model=known,
  # flight.model=kinematic.
  neighbors: {model: uvdar}
  obstacles: {model: lidar}
flight: {model: full}
