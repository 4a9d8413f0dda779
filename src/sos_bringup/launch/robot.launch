<launch>
  <!-- The search stack on the real TurtleBot 2 with a Kinect: the same nodes as in simulation
       (search.launch sim:=false) on the drivers' topics. The Kobuki and OpenNI driver launch
       files are included when those packages are installed (turtlebot_bringup / openni_launch,
       not in Debian: build them from source into the workspace); otherwise start the drivers
       yourself so that camera/rgb/image_raw, camera/depth_registered/points, odom and tf
       (odom -> base_footprint -> camera_rgb_optical_frame) exist. -->
  <arg name="drivers" default="false" doc="true: include turtlebot_bringup minimal.launch and openni_launch"/>
  <arg name="strategy" default="full"/>
  <arg name="gui" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env HOME)/sos_mission.bag"/>
  <arg name="catalogue" default="$(optenv SOS_CATALOGUE)" doc="enrolled objects (./sos enroll): their models are used"/>
  <arg name="far_model" default="" doc="empty: the catalogue's, else the built-in one"/>
  <arg name="near_model" default="" doc="empty: the catalogue's, else the built-in one"/>
  <arg name="queries" default="shampoo_bottle,cookie_pack,tool_pack" doc="far_guess scores these and every enrolled object"/>
  <arg name="heavy_address" default="" doc="a workstation for near_recognizer, octomap_mapper, far_guess (README: Heavy nodes on another machine)"/>
  <arg name="heavy_user" default="$(optenv USER)"/>
  <arg name="map_frame" default="odom" doc="global frame (map: REP-105, with a localization node or static_map_tf)"/>
  <arg name="static_map_tf" default="true" doc="identity map -> odom; false when amcl (or another localization node) publishes it"/>

  <param name="/use_sim_time" value="false"/>
  <group if="$(arg drivers)">
    <include file="$(find turtlebot_bringup)/launch/minimal.launch"/>
    <include file="$(find openni_launch)/launch/openni.launch">
      <arg name="depth_registration" value="true"/>
    </include>
  </group>

  <include file="$(find sos_bringup)/launch/search.launch">
    <arg name="sim" value="false"/>
    <arg name="strategy" value="$(arg strategy)"/>
    <arg name="cmd_vel" value="mobile_base/commands/velocity"/>
    <arg name="camera" value="camera"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="catalogue" value="$(arg catalogue)"/>
    <arg name="far_model" value="$(arg far_model)"/>
    <arg name="near_model" value="$(arg near_model)"/>
    <arg name="queries" value="$(arg queries)"/>
    <arg name="heavy_address" value="$(arg heavy_address)"/>
    <arg name="heavy_user" value="$(arg heavy_user)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="static_map_tf" value="$(arg static_map_tf)"/>
  </include>
</launch>
