# Open space like figure 10's, drawn: a sequence of 2-5 goals 20-50 m apart, turning up to 2.5 rad.
# Schema: docs/scenarios.md, "Scenario families". Run: uvswarm campaign THIS --draws 40
family: open
scenario:
  perception:
    neighbors: {model: uvdar}
    obstacles: {model: lidar}
  flight: {model: full}
draw:
  count: [4, 14]
  heading: [-3.1416, 3.1416]     # rad: the first leg's direction
  start_radius: [5, 9]           # m
  altitude: [4, 6]               # m
  goals: [2, 5]
  goal_distance: [20, 50]        # m, each leg
  turn: [-2.5, 2.5]              # rad: each leg turned from the one before
