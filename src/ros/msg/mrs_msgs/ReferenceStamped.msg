# A Positon+Heading reference with a header.

std_msgs/Header header
mrs_msgs/Reference reference
