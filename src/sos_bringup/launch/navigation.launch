<launch>
  <!-- Navigation on the projected grid: sos_py's navigator (move_base_msgs/MoveBase action
       `move_base`, cmd_vel out), or with use_move_base:=true an installed move_base (e.g. on
       the real TurtleBot) with the same action name, topics and frames. -->
  <arg name="use_move_base" default="false" doc="true: start ROS move_base instead of the sos navigator"/>
  <arg name="move_base_params" default="" doc="YAML with move_base/costmap parameters (use_move_base only)"/>
  <arg name="global_frame" default="odom" doc="frame of the map and the goals"/>
  <arg name="robot_frame" default="base_footprint"/>
  <arg name="map" default="map" doc="nav_msgs/OccupancyGrid topic (octomap_mapper's projection)"/>
  <arg name="cmd_vel" default="cmd_vel" doc="velocity topic (robot: mobile_base/commands/velocity)"/>
  <arg name="lockstep" default="false" doc="one control step per simulator tick (strict lockstep)"/>

  <node unless="$(arg use_move_base)" pkg="sos_py" type="navigator" name="navigator" output="screen">
    <rosparam command="load" file="$(find sos_py)/config/nav.yaml"/>
    <param name="global_frame" value="$(arg global_frame)"/>
    <param name="robot_frame" value="$(arg robot_frame)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <remap from="map" to="$(arg map)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>

  <node if="$(arg use_move_base)" pkg="move_base" type="move_base" name="move_base" output="screen">
    <rosparam if="$(eval move_base_params != '')" command="load" file="$(arg move_base_params)"/>
    <param name="global_costmap/global_frame" value="$(arg global_frame)"/>
    <param name="global_costmap/robot_base_frame" value="$(arg robot_frame)"/>
    <param name="global_costmap/static_map" value="true"/>
    <param name="local_costmap/global_frame" value="$(arg global_frame)"/>
    <param name="local_costmap/robot_base_frame" value="$(arg robot_frame)"/>
    <param name="local_costmap/rolling_window" value="true"/>
    <param name="global_costmap/robot_radius" value="0.18"/>
    <param name="local_costmap/robot_radius" value="0.18"/>
    <remap from="map" to="$(arg map)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
