# Thick pillars across the route: 3-8 of 0.3-0.8 m radius, at least 3 m apart (surface to surface).
# Schema: docs/scenarios.md, "Scenario families". Run: uvswarm campaign THIS --draws 40
family: pillars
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
  goal_distance: [30, 45]        # m
  pillars: [3, 8]
  pillar_radius: [0.3, 0.8]      # m
  pillar_gap: 3                  # m free between two pillars' surfaces
  band_length: 14                # m along the route ...
  band_width: 16                 # m ... and across it: where the pillars stand
  obstacle_at: [0.4, 0.55]
