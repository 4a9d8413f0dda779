<?xml version="1.0"?>
<package format="3">
  <name>sos_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, rviz configurations, the robot description and whole-stack
    rostests of sos (small object search) for the simulator and the real TurtleBot 2 + Kinect.</description>
  <maintainer email="sos@example.org">sos developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>sos_msgs</exec_depend>
  <exec_depend>sos_py</exec_depend>
  <exec_depend>sos_cpp</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>topic_tools</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>python3-pil</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rosnode</test_depend>
</package>
