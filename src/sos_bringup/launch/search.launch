<launch>
  <!-- The whole search stack: simulator (sim:=true) or the robot's drivers (robot.launch sets
       sim:=false), floor segmentation, far guess, near recognition, OctoMap mapping, navigation
       and the executive serving the FindObjects action `find_objects`. Perception nodes respawn;
       the executive keeps its mission beliefs across their restarts.
       Send a goal:  rostopic pub -1 /find_objects/goal sos_msgs/FindObjectsActionGoal
                     '{goal: {queries: [shampoo_bottle, cookie_pack, tool_pack], time_budget_s: 900}}' -->
  <arg name="sim" default="true" doc="true: the PyBullet simulator; false: real TurtleBot 2 + Kinect topics"/>
  <arg name="seed" default="1" doc="arena seed (sim only)"/>
  <arg name="trial" default="0" doc="trial of the seed: other object yaws and start pose (sim only)"/>
  <arg name="lockstep" default="false" doc="sim only: strict lockstep, the stack runs step for step what ./sos demo runs (tests, ./sos bench mission --stack ros)"/>
  <arg name="queries" default="shampoo_bottle,cookie_pack,tool_pack" doc="queries placed in the arena (sim) and scored by far_guess, with every enrolled object"/>
  <arg name="strategy" default="full" doc="default strategy of the executive (a goal may name another)"/>
  <arg name="budget_m" default="" doc="path budget of a mission, m (empty: mission.yaml's)"/>
  <arg name="ideal_camera" default="" doc="sim only: true = the ideal camera, false = the realistic Kinect, empty = kinect.yaml's"/>
  <arg name="gui" default="false" doc="rviz with rviz/mission.rviz"/>
  <arg name="record" default="false" doc="record the mission (record.launch) to bag:=..."/>
  <arg name="bag" default="$(env HOME)/sos_mission.bag"/>
  <arg name="map_frame" default="odom" doc="global frame of the detections, map, plans, goals and finds; map: REP-105's (every node reads it once)"/>
  <arg name="static_map_tf" default="true" doc="an identity map -> odom (simulation, or a robot without localization); false when a localization node (amcl, slam_toolbox ...) publishes map -> odom"/>
  <arg name="cmd_vel" default="cmd_vel" doc="robot: mobile_base/commands/velocity"/>
  <arg name="camera" default="camera" doc="camera namespace (Kinect driver or simulator)"/>
  <arg name="cloud" default="$(arg camera)/depth_registered/points" doc="depth cloud of the mapper and the near recognizer (robot.launch: throttled)"/>
  <!-- Models: what ./sos demo runs (sos_py.mission.models.resolve_far/near): the catalogue's when
       objects were enrolled (./sos enroll), else the built-in ones; an explicit arg wins. A broken
       or missing catalogue model stops the launch with the file's name. -->
  <arg name="catalogue" default="$(optenv SOS_CATALOGUE)" doc="enrolled object catalogue folder (default $SOS_CATALOGUE; empty: out/objects)"/>
  <arg name="far_model" default="" doc="far model (.npz); empty: the catalogue's, else far.yaml's"/>
  <arg name="near_model" default="" doc="near recognizer model folder (BoW + SVM); empty: the catalogue's, else $(find sos_cpp)/models/near_library"/>

  <!-- The heavy nodes (near_recognizer, octomap_mapper, far_guess) on another machine (README
       "Heavy nodes on another machine"): roslaunch starts them there over ssh through the
       env-loader; an address of this machine (localhost) runs them here, without ssh. -->
  <arg name="heavy_address" default="" doc="address of the machine for near_recognizer, octomap_mapper and far_guess (empty: this one)"/>
  <arg name="heavy_user" default="$(optenv USER)" doc="ssh user on that machine"/>
  <arg name="heavy_env_loader" default="$(find sos_bringup)/env/remote_env.sh" doc="env-loader script on that machine (the same path there)"/>
  <arg name="heavy" value="$(eval 'heavy' if heavy_address else '')"/>
  <machine if="$(eval heavy_address != '')" name="heavy" address="$(arg heavy_address)" user="$(arg heavy_user)"
           env-loader="$(arg heavy_env_loader)" timeout="30"/>

  <!-- REP-105: map -> odom. Identity here (Debian has no static_transform_publisher: a
       robot_state_publisher of urdf/map_odom.urdf's fixed joint); on the robot a localization
       node publishes it instead (static_map_tf:=false). -->
  <group if="$(arg static_map_tf)" ns="map_odom">
    <param name="robot_description" textfile="$(find sos_bringup)/urdf/map_odom.urdf"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  </group>

  <!-- every node (far_guess, executive) reads the same catalogue: objects, models, VOPs -->
  <env name="SOS_CATALOGUE" value="$(arg catalogue)"/>

  <include if="$(arg sim)" file="$(find sos_bringup)/launch/sim.launch">
    <arg name="seed" value="$(arg seed)"/>
    <arg name="trial" value="$(arg trial)"/>
    <arg name="noise_seed" value="$(eval arg('seed') * 1000 + arg('trial'))"/>
    <arg name="strict_lockstep" value="$(arg lockstep)"/>
    <!-- every perception output of a tick before the next one: what the in-process ports do -->
    <arg if="$(arg lockstep)" name="lockstep_barrier" value="detections,beliefs,map"/>
    <arg name="ideal_camera" value="$(arg ideal_camera)"/>
    <arg name="queries" value="$(arg queries)"/>
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="gui" value="false"/>
  </include>

  <node pkg="sos_py" type="floor_segmenter" name="floor_segmenter" output="screen" respawn="true">
    <param if="$(arg lockstep)" name="first_id" value="1"/>
    <param name="frames/odom" value="$(arg map_frame)"/>
    <remap from="image" to="$(arg camera)/rgb/image_raw"/>
    <remap from="camera_info" to="$(arg camera)/rgb/camera_info"/>
    <remap from="depth" to="$(arg camera)/depth_registered/image_raw"/>
    <remap from="floor_objects" to="detections"/>
  </node>

  <node pkg="sos_py" type="far_guess" name="far_guess" output="screen" respawn="true" machine="$(arg heavy)">
    <rosparam command="load" file="$(find sos_py)/config/far.yaml"/>
    <param name="queries" value="$(arg queries)"/>
    <param name="model" value="$(arg far_model)"/>
    <remap from="image" to="$(arg camera)/rgb/image_raw"/>
    <!-- its D rectifies the image as floor_segmenter rectifies its frames: the blobs' pixels -->
    <remap from="camera_info" to="$(arg camera)/rgb/camera_info"/>
  </node>

  <node pkg="sos_cpp" type="near_recognizer" name="near_recognizer" output="screen" respawn="true"
        machine="$(arg heavy)">
    <!-- the parameters sos_near_classify (the lockstep missions' recognizer) reads too -->
    <rosparam command="load" file="$(find sos_cpp)/config/near_recognizer.yaml"/>
    <param if="$(eval near_model != '')" name="model_dir" value="$(arg near_model)"/>
    <param unless="$(eval near_model != '')" name="model_dir"
           command="python3 -m sos_py.catalogue --path near --catalogue '$(arg catalogue)'"/>
    <param name="fixed_frame" value="$(arg map_frame)"/>
    <remap from="camera/depth_registered/points" to="$(arg cloud)"/>
  </node>

  <include file="$(find sos_bringup)/launch/mapping.launch">
    <arg name="cloud" value="$(arg cloud)"/>
    <arg name="frame_id" value="$(arg map_frame)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="machine" value="$(arg heavy)"/>
  </include>
  <include file="$(find sos_bringup)/launch/navigation.launch">
    <arg name="global_frame" value="$(arg map_frame)"/>
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
  </include>

  <node pkg="sos_py" type="executive" name="executive" output="screen">
    <rosparam command="load" file="$(find sos_py)/config/mission.yaml"/>
    <param name="mission/strategy" value="$(arg strategy)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param if="$(eval budget_m != '')" name="mission/budget_m" value="$(arg budget_m)"/>
    <param if="$(arg sim)" name="mission/seed" value="$(eval arg('seed') * 1000 + arg('trial'))"/>
  </node>

  <include if="$(arg record)" file="$(find sos_bringup)/launch/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>
  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find sos_bringup)/rviz/mission.rviz"/>
</launch>
