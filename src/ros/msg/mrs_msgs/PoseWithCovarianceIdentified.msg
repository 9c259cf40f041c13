uint64 id
geometry_msgs/Pose pose
float64[36] covariance
