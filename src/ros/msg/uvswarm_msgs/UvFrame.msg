# One UV camera's frame at the uvdar-points level (agent::UvFrame without the image).
bool fresh                 # a new frame this tick
float64 t_s                # mid-exposure time, s
uvswarm_msgs/UvPoint[] points
