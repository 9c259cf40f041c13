# Figure 7b of the paper: 6 UAVs around a 10 m wide wall.
name: wall_6
duration: 60          # s
seed: 1
world:
  walls:
    - {from: [0.0, -5.0], to: [0.0, 5.0], thickness: 0.5, height: 20.0}
swarm:
  count: 6
  start: {center: [-8.0, 0.0, 5.0], radii: [5.0, 5.0, 1.5], min_spacing: 3.0}
  goal: [15.0, 0.0, 7.0]
perception:
  neighbors: {model: ideal}
  obstacles: {model: known}
flight: {model: kinematic}
