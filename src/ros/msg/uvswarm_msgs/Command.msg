# One UAV's answer to a SensorFrame (agent::Command), stamped with that frame's tick.
std_msgs/Header header             # stamp: the frame's; frame_id: world
uint64 tick                        # the frame's tick
geometry_msgs/Vector3 v_ref_W      # m/s
geometry_msgs/Point p_ref_W        # m
float64 yaw_ref_rad
float64[] throttle                 # motor commands in [0, 1] (full flight; empty otherwise)
uvswarm_msgs/AgentStatus status
uvswarm_msgs/Report[] report        # one when the frame asked for it, else none
# Diagnostics, not results: the node's wall time on this frame, s.
float64 node_convert_s             # the message into the agent's frame
float64 node_step_s                # the agent's step (everything onboard)
