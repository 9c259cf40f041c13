# Figure 6 of the paper: one UAV among artificial obstacles, circles (poles) and lines (walls),
# that it sees only through its own 2D laser (tools/report/report.py runs it with
# perception.obstacles.model=lidar and flight.model=full). Used by `uvswarm figure-data fig6`.
name: fig6_obstacles
duration: 45          # s
seed: 1
world:
  cylinders:
    - {center: [6.0, 0.9], radius: 0.35, height: 10.0}
    - {center: [9.5, -1.6], radius: 0.25, height: 10.0}
    - {center: [13.0, 1.8], radius: 0.45, height: 10.0}
    - {center: [24.0, -2.2], radius: 0.3, height: 10.0}
  walls:
    - {from: [17.0, -4.0], to: [17.0, 0.8], thickness: 0.3, height: 10.0}
    - {from: [20.5, 2.5], to: [26.0, 2.5], thickness: 0.3, height: 10.0}
swarm:
  count: 1
  start: {positions: [[0.0, 0.0, 2.5]]}
  goal: [32.0, 0.5, 2.5]
perception:
  neighbors: {model: ideal}
  obstacles: {model: lidar}
flight: {model: full}
