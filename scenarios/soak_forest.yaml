# The soak (issue 21): 6 UAVs fly a square loop of goals through a forest for an hour of simulated
# time at the complete system. For memory and numerical drift over a long run: run it with
# `uvswarm run scenarios/soak_forest.yaml --resources` (DIR/resources.csv: RSS over time).
name: soak_forest
duration: 3600        # s
seed: 1
world:
  forest:             # Regenerated from the seed.
    min: [-24.0, -24.0]
    max: [24.0, 24.0]
    density: 0.04     # trunks per m^2 (about 90 trunks)
    min_spacing: 3.0  # m between trunk centres
    radius_min: 0.15
    radius_max: 0.35
    height: 20.0
    clear_goals: true # the swarm gathers at each goal; its disc is kept free of trunks
swarm:
  count: 6
  start: {center: [-15.0, -15.0, 5.0], radii: [4.0, 4.0, 1.0], min_spacing: 3.0}
  goals:              # a 30 m square, flown again and again: the swarm never lands
    - [15.0, -15.0, 5.0]
    - [15.0, 15.0, 5.0]
    - [-15.0, 15.0, 5.0]
    - [-15.0, -15.0, 5.0]
  laps: 50            # more than an hour holds (about 2 min a lap)
perception:
  neighbors: {model: uvdar}
  obstacles: {model: lidar}
flight: {model: full}
