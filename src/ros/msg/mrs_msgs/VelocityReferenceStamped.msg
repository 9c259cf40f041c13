# contains the frame_id = your reference frame of choice
std_msgs/Header header

mrs_msgs/VelocityReference reference
