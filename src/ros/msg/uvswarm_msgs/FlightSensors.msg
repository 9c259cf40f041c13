# The flight controller's own sensors of one tick (flight::FlightSensors), the full flight level.
float64 t_s
float64 imu_t_s
geometry_msgs/Vector3 imu_accel_B  # specific force in B (FLU), m/s^2
geometry_msgs/Vector3 imu_gyro_B   # angular velocity in B, rad/s
float64 attitude_t_s
float64[9] attitude_R_WB           # the AHRS attitude, row-major (not a quaternion: exact)
bool gnss_fresh
float64 gnss_t_s
geometry_msgs/Point gnss_p_W       # the fix in W (ENU), m
bool range_fresh
float64 range_t_s
bool range_valid
float64 range_m                    # along -z_B to the ground, m
