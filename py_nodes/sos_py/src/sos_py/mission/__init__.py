"""The ROS-free search mission core and its strategies."""
