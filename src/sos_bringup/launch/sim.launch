<launch>
  <!-- The simulated TurtleBot 2 + Kinect (sos_py/sim) in a generated arena, its robot
       description and, with gui:=true, rviz. Publishes the Kinect/Kobuki topics relative to the
       launch namespace, /clock (use_sim_time), and ground truth under sim_ground_truth/. -->
  <arg name="seed" default="0" doc="arena seed"/>
  <arg name="n_objects" default="20" doc="objects in the arena (0: an empty room)"/>
  <arg name="queries" default="shampoo_bottle,cookie_pack,tool_pack" doc="comma-separated query classes"/>
  <arg name="furniture" default="true"/>
  <arg name="floor_type" default="" doc="wood, tiles or carpet; empty = chosen by the seed"/>
  <arg name="world_file" default="" doc="arena JSON (from ./sos sim --out DIR) instead of generating one"/>
  <arg name="objects" default="" doc="extra objects 'class x y yaw; ...' in the world (= odom at start) frame"/>
  <arg name="lockstep" default="true" doc="simulated time advances only when a frame is published"/>
  <arg name="rate" default="10.0" doc="frames per simulated second"/>
  <arg name="lockstep_wait_for" default="" doc="in lockstep, wait for a message on this topic before each frame (e.g. cmd_vel)"/>
  <arg name="strict_lockstep" default="false" doc="one control period per lockstep/step request (sos_py/ros/lockstep.py)"/>
  <arg name="lockstep_barrier" default="" doc="strict lockstep: topics that must have a message of a tick before it advances"/>
  <arg name="trial" default="0" doc="trial of the seed: other object yaws and start pose"/>
  <arg name="noise_seed" default="0" doc="seed of the sensor and odometry noise (./sos demo: seed * 1000 + trial)"/>
  <arg name="gui" default="false" doc="start rviz with rviz/sim.rviz"/>
  <arg name="cmd_vel" default="cmd_vel" doc="velocity command topic (e.g. mobile_base/commands/velocity)"/>
  <arg name="ideal_camera" default="" doc="true: the ideal camera, false: the realistic Kinect; empty = catkin_ws_config/kinect.yaml's realism"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find sos_bringup)/urdf/turtlebot2_kinect.urdf"/>

  <node pkg="sos_py" type="simulator" name="simulator" output="screen" required="true">
    <rosparam command="load" file="$(find sos_py)/config/sim.yaml"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="n_objects" value="$(arg n_objects)"/>
    <param name="queries" value="$(arg queries)"/>
    <param name="furniture" value="$(arg furniture)"/>
    <param name="floor_type" value="$(arg floor_type)"/>
    <param name="world_file" value="$(arg world_file)"/>
    <param name="objects" value="$(arg objects)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="lockstep_wait_for" value="$(arg lockstep_wait_for)"/>
    <param name="strict_lockstep" value="$(arg strict_lockstep)"/>
    <param name="lockstep_barrier" value="$(arg lockstep_barrier)"/>
    <param name="trial" value="$(arg trial)"/>
    <param name="noise_seed" value="$(arg noise_seed)"/>
    <param if="$(eval ideal_camera != '')" name="camera/ideal" value="$(arg ideal_camera)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <param name="publish_frequency" value="10.0"/>
  </node>

  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find sos_bringup)/rviz/sim.rviz"/>
</launch>
