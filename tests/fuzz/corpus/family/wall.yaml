# Walls like figure 7b's, drawn: 6-20 m long, at -60..60 degrees, across the route.
# Schema: docs/scenarios.md, "Scenario families". Run: uvswarm campaign THIS --draws 40
family: wall
scenario:
  perception:
    neighbors: {model: uvdar}
    obstacles: {model: lidar}
  flight: {model: full}
draw:
  count: [4, 14]
  heading: [-3.1416, 3.1416]     # rad
  start_radius: [5, 9]           # m
  altitude: [4, 6]               # m
  goal_distance: [30, 40]        # m
  wall_length: [6, 20]           # m
  wall_angle: [-1.0472, 1.0472]  # rad (-60..60 degrees) from square-on to the route
  wall_offset: [-3, 3]           # m: the wall's centre to the left (+) of the route
  obstacle_at: [0.4, 0.55]
