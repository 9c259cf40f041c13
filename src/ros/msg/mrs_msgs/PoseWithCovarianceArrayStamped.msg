std_msgs/Header header
mrs_msgs/PoseWithCovarianceIdentified[] poses
