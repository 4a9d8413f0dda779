"""The ROS side of the adapters: message conversions shared by the nodes, the executive and the bag writer."""
