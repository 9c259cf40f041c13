# Forests like figure 8's, drawn: up to 14 UAVs through 0.02-0.08 trunks/m^2 of 0.1-0.45 m radius,
# in any direction. Schema: docs/scenarios.md, "Scenario families". Run: uvswarm campaign THIS --draws 40
family: forest
scenario:             # fixed keys of every draw (the shipped defaults: the complete system)
  perception:
    neighbors: {model: uvdar}
    obstacles: {model: lidar}
  flight: {model: full}
draw:                 # a number is fixed, [min, max] is drawn uniformly
  count: [4, 14]
  heading: [-3.1416, 3.1416]     # rad: direction from the start to the goal
  start_radius: [5, 9]           # m
  altitude: [4, 6]               # m
  goal_distance: [32, 45]        # m
  density: [0.02, 0.08]          # trunks/m^2 (at trunk_spacing 3 m the forest saturates near 0.075)
  trunk_radius: [0.1, 0.45]      # m
  trunk_spacing: 3.0             # m between trunk centres
  width: 30                      # m: the forest extends this much across the route
  clearing: 4                    # m kept free of trunks around the start region (each goal keeps its radius free)
