<launch>
  <!-- The search stack on the real TurtleBot 2 with a Kinect: the same nodes as in simulation
       (search.launch sim:=false) on the drivers' topics. The Kobuki and OpenNI driver launch
       files are included when those packages are installed (turtlebot_bringup / openni_launch,
       not in Debian: build them from source into the workspace); otherwise start the drivers
       yourself so that camera/rgb/image_raw, camera/depth_registered/points, odom and tf
       (odom -> base_footprint -> camera_rgb_optical_frame) exist. -->
  <arg name="drivers" default="false" doc="true: include turtlebot_bringup minimal.launch and openni_launch"/>
  <arg name="use_sim_time" default="false" doc="true: the drivers' topics come from a bag (rosbag play --clock)"/>
  <arg name="data_skip" default="2" doc="drivers: the Kinect publishes every (data_skip + 1)-th frame: 2 = 10 Hz, the simulator's rate"/>
  <arg name="cloud_rate" default="0" doc="Hz of the depth cloud to the mapper and near recognizer through a topic_tools throttle (0: none; README: when it pays)"/>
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

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <group if="$(arg drivers)">
    <include file="$(find turtlebot_bringup)/launch/minimal.launch"/>
    <!-- minimal.launch's robot_state_publisher has the camera frames from the URDF: the driver
         must not publish them too (as turtlebot_bringup's 3dsensor.launch does) -->
    <!-- 30 Hz triples every image and cloud the driver, its processing nodelets and our
         nodes handle for frames 3 cm apart; the stack is tuned on 10 Hz -->
    <param name="camera/driver/data_skip" value="$(arg data_skip)"/>
    <include file="$(find openni_launch)/launch/openni.launch">
      <arg name="depth_registration" value="true"/>
      <arg name="publish_tf" value="false"/>
    </include>
  </group>

  <!-- the Kinect's VGA cloud (10 MB) to the two nodes that take it, at cloud_rate: the mapper
       inserts a cloud every 0.3 m, the near recognizer keeps distinct viewpoints. A throttle in
       its own process receives every cloud itself: it pays when the two nodes are on another
       machine (the link), not beside the driver (README, robot_replay figures) -->
  <arg name="throttled" value="$(eval cloud_rate > 0)"/>
  <node if="$(arg throttled)" pkg="topic_tools" type="throttle" name="cloud_throttle"
        args="messages camera/depth_registered/points $(arg cloud_rate) camera/depth_registered/points_throttled"/>

  <include file="$(find sos_bringup)/launch/search.launch">
    <arg name="sim" value="false"/>
    <arg name="strategy" value="$(arg strategy)"/>
    <arg name="cmd_vel" value="mobile_base/commands/velocity"/>
    <arg name="camera" value="camera"/>
    <arg if="$(arg throttled)" name="cloud" value="camera/depth_registered/points_throttled"/>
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
