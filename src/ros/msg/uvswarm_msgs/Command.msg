# One UAV's answer to a SensorFrame (agent::Command), stamped with that frame's tick.
std_msgs/Header header             # stamp: the frame's; frame_id: world
uint64 tick                        # the frame's tick
geometry_msgs/Vector3 v_ref_W      # m/s
geometry_msgs/Point p_ref_W        # m
float64 yaw_ref_rad
float64[] throttle                 # motor commands in [0, 1] (full flight; empty otherwise)
uvswarm_msgs/AgentStatus status
