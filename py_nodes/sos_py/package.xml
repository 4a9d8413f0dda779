<?xml version="1.0"?>
<package format="3">
  <name>sos_py</name>
  <version>0.1.0</version>
  <description>The Python side of sos (small object search): ROS-free core modules (simulator,
    floor segmentation, far guess, VOPs, decision planner, navigation, mission) and thin rospy
    nodes around them.</description>
  <maintainer email="sos@example.org">sos developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>move_base_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_ros</depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>tf2_geometry_msgs</exec_depend>
  <depend>sos_msgs</depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-sklearn</exec_depend>
  <exec_depend>python3-threadpoolctl</exec_depend>
  <exec_depend>python3-skimage</exec_depend>
  <exec_depend>python3-networkx</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-psutil</exec_depend>
  <!-- from PyPI (rosdep pip keys; catkin_ws_config/rosdep.yaml defines those rosdistro lacks) -->
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>python3-pymaxflow-pip</exec_depend>
  <exec_depend>python3-pomdp-py-pip</exec_depend>
  <exec_depend>graphviz</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
