<?xml version="1.0"?>
<!-- REP-105's map frame as a fixed joint: an identity map -> odom, published on /tf_static by a
     robot_state_publisher of its own (search.launch static_map_tf:=true; Debian has no
     tf2_ros static_transform_publisher). A localization node (amcl, slam_toolbox ...) publishes
     map -> odom instead on the robot: static_map_tf:=false. -->
<robot name="map_odom">
  <link name="map"/>
  <link name="odom"/>
  <joint name="map_to_odom" type="fixed">
    <parent link="map"/>
    <child link="odom"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
