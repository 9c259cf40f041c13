# One direct-localization detection (agent::NeighborDetection).
int32 id                   # the neighbor's identity (>= 0)
geometry_msgs/Point p_H    # relative position in the observer's heading frame H at t_s, m
float64 t_s                # measurement time, s
