# Everything one UAV's sensors delivered in one simulator tick (agent::SensorFrame), for
# software-in-the-loop: one message per tick, so a tick is complete when it arrives, and every
# double a float64, so the onboard node computes exactly what the in-process agent does.
std_msgs/Header header             # stamp: the tick's time (rounded to ns); frame_id: world
uint64 tick                        # the simulator's base tick
float64 t_s                        # tick * dt, s (exact)
bool report                        # answer with the agent's Report (a bag samples this tick)
geometry_msgs/Point own_p_W        # self-localization (kinematic level; unset at full flight), m
geometry_msgs/Vector3 own_v_W      # m/s
float64 own_yaw_rad
float64[9] own_R_HB                # tilt, row-major
bool neighbors_updated
uvswarm_msgs/NeighborDetection[] neighbors
bool obstacles_updated
uvswarm_msgs/ObstacleCircle[] circles
uvswarm_msgs/ObstacleLine[] lines
uvswarm_msgs/UvFrame[] uv          # one per UV camera (uvdar-points; empty otherwise)
uvswarm_msgs/LaserScan scan
uvswarm_msgs/FlightSensors flight
