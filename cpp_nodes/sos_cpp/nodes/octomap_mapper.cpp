#include "octomap_mapper_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "octomap_mapper");
  // Held across the try: when the node's constructor throws, its handles go and the last one
  // would shut ROS down, console included, and the FATAL line below would never be printed.
  ros::NodeHandle keep;
  try {
    sos_cpp::OctomapMapperNode node{ros::NodeHandle(), ros::NodeHandle("~")};
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("octomap_mapper: %s", e.what());
    return 1;
  }
  return 0;
}
