# What one agent used at a bag sample, for `uvswarm run --sil ros1 --rosbag` (docs/ros.md): the
# messages the in-process recorder writes from the agent itself (bag_recorder.hpp).
nav_msgs/Odometry estimated                       # the own state the agent used
mrs_msgs/PoseWithCovarianceArrayStamped neighbors # the neighbors its model used
visualization_msgs/MarkerArray markers            # neighbors, particles, obstacles, forces
