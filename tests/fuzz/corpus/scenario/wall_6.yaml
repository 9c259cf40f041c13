# Figure 7b of the paper: 6 UAVs around a 10 m wide wall.
name: wall_6
duration: 120         # s (the full flight level needs ~75 s: take-off, the queue round the wall's ends)
seed: 1
world:
  walls:
    - {from: [0.0, -5.0], to: [0.0, 5.0], thickness: 0.5, height: 20.0}
swarm:
  count: 6
  start: {center: [-8.0, 0.0, 5.0], radii: [5.0, 5.0, 1.5], min_spacing: 3.0}
  goal: [15.0, 0.0, 7.0]
perception:
  # The complete system of the paper's figure 5 (docs/scenarios.md): neighbors seen in rendered UV
  # frames, obstacles from the UAV's own 2D laser, the 6-DoF flight stack. The cheaper levels are one
  # --set away: perception.neighbors.model=ideal|noisy|uvdar-points, perception.obstacles.model=known,
  # flight.model=kinematic.
  neighbors: {model: uvdar}
  obstacles: {model: lidar}
flight: {model: full}
