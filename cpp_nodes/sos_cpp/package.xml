<?xml version="1.0"?>
<package format="3">
  <name>sos_cpp</name>
  <version>0.1.0</version>
  <description>C++ nodes of sos (small object search): the ROS-free PCL library sos_near
    (floor plane, Euclidean clusters, PFHRGB/SHOTCOLOR bag-of-words + SVM, multi-frame ICP) with
    its command-line tools and the thin roscpp node near_recognizer; the OctoMap library
    sos_map and node octomap_mapper (cmake/map.cmake).</description>
  <maintainer email="sos@example.org">sos developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>std_srvs</depend>
  <depend>pcl_conversions</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>sos_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>libpcl-all-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>eigen</depend>
  <depend>octomap</depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rospy</test_depend>
</package>
