# Narrow passages like figure 7a's, drawn: a 3-6 m gap between two 10 m walls across the route.
# Schema: docs/scenarios.md, "Scenario families". Run: uvswarm campaign THIS --draws 40
family: gap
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
  gap_width: [3, 6]              # m between the walls' surfaces
  wall_length: 10                # m, each wall
  wall_angle: [-0.3, 0.3]        # rad: the walls' line turned from square-on
  gap_offset: [-2, 2]            # m: the gap's centre to the left (+) of the route
  obstacle_at: [0.4, 0.55]       # the walls' distance from the start, as a fraction of the leg
