#include "sos_cpp/near_recognizer_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "near_recognizer");
  // Held across the try: when the node's constructor throws, its handles go and the last one
  // would shut ROS down, console included, and the FATAL line below would never be printed.
  ros::NodeHandle keep;
  try {
    sos::NearRecognizerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::AsyncSpinner spinner(2);  // the services run while clouds keep arriving
    spinner.start();
    ros::waitForShutdown();
  } catch (const sos::ParamError& e) {
    ROS_FATAL("near_recognizer: %s", e.what());
    return 1;
  }
  return 0;
}
