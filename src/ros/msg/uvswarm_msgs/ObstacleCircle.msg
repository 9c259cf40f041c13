# A circular obstacle cross-section at the observer's altitude (agent::ObstacleCircle).
geometry_msgs/Point c_H    # centre relative to the observer, in H, m
float64 radius_m
