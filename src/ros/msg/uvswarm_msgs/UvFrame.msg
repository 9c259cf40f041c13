# One UV camera's frame (agent::UvFrame): the image at the uvdar level, marker points at the
# uvdar-points level.
bool fresh                 # a new frame this tick
float64 t_s                # mid-exposure time, s
sensor_msgs/Image image    # uvdar level, when fresh: the 8-bit frame (mono8; stamp t_s); empty otherwise
uvswarm_msgs/UvPoint[] points
