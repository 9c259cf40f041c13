# The 2D laser's revolution (lidar::LaserScan). Not sensor_msgs/LaserScan: its geometry is float32,
# which would not round-trip the simulator's doubles.
bool fresh
float64 t_s
float64 angle_min_rad
float64 angle_increment_rad
float64 range_min_m
float64 range_max_m
float64 roll_rad
float64 pitch_rad
float32[] ranges_m         # REP 117 specials
