# What the simulator reads of an agent besides its command (sim::AgentStatus): the full flight
# level's estimate and the counters of the run's report.
bool estimate_valid
float64 estimate_t_s
geometry_msgs/Point estimate_p_W
geometry_msgs/Vector3 estimate_v_W
bool took_off
float64 takeoff_done_s
bool landed
float64 landed_s
bool landing
int64 mpc_solves
int64 mpc_iterations
int32 mpc_max_iterations
int64 mpc_inexact
int64 mpc_failures
int64 mpc_skipped
int64 mpc_softened
int64 avoidance_manoeuvres
int64 lidar_scans
int64 lidar_garbage_scans
int64 lidar_invalid_returns
int64 lidar_neighbor_groups
int64 lidar_circles
int64 lidar_lines
uint8 failsafe
float64 failsafe_t_s
