<?xml version="1.0"?>
<package format="3">
  <name>sos_msgs</name>
  <version>0.1.0</version>
  <description>Messages, services and the FindObjects action of sos (small object search):
    floor detections, existence beliefs, VOP/CVOP grids, viewpoints, search plans,
    recognition results and mission status.</description>
  <maintainer email="sos@example.org">sos developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
