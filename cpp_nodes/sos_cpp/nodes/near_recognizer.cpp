#include "sos_cpp/near_recognizer_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "near_recognizer");
  sos::NearRecognizerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  ros::AsyncSpinner spinner(2);  // the service runs while clouds keep arriving
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
