# Simulator ground truth, for evaluation only: no node of the search pipeline subscribes to it.
uint32 id
string class_name
geometry_msgs/Pose pose            # in the world (odom at start) frame
geometry_msgs/Vector3 size
