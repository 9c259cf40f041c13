# Figure 7a of the paper: 5 UAVs through a 4 m wide gap in a wall, goal 30 m ahead.
name: narrow_passage_5
duration: 90          # s
seed: 1
world:
  walls:              # Two 10 m walls at x = 20 m leaving a 4 m gap between their surfaces.
    - {from: [20.0, -12.25], to: [20.0, -2.25], thickness: 0.5, height: 20.0}
    - {from: [20.0, 2.25], to: [20.0, 12.25], thickness: 0.5, height: 20.0}
swarm:
  count: 5
  start: {center: [6.0, 3.0, 5.0], radii: [4.5, 4.5, 1.5], min_spacing: 3.0}
  goal: [30.0, 0.0, 5.0]
perception:
  # The complete system of the paper's figure 5 (docs/scenarios.md): neighbors seen in rendered UV
  # frames, obstacles from the UAV's own 2D laser, the 6-DoF flight stack. The cheaper levels are one
  # --set away: perception.neighbors.model=ideal|noisy|uvdar-points, perception.obstacles.model=known,
  # flight.model=kinematic.
  neighbors: {model: uvdar}
  obstacles: {model: lidar}
flight: {model: full}
