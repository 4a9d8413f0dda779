<launch>
  <!-- Record what ./sos inspect needs to turn a mission back into its report and pictures, and
       what `rosbag play` needs to drive rviz: images at a reduced rate (topic_tools throttle),
       detections, beliefs, CVOPs, viewpoints, plans, map, odometry, results and mission status.
       Ground truth (sim only) is recorded for scoring, never read by the pipeline. -->
  <arg name="bag" default="$(env HOME)/sos_mission.bag" doc="output bag file"/>
  <arg name="camera" default="camera"/>
  <arg name="image_rate" default="1.0" doc="Hz of the recorded RGB images"/>
  <node pkg="topic_tools" type="throttle" name="record_image_throttle"
        args="messages $(arg camera)/rgb/image_raw $(arg image_rate) record/rgb/image_raw"/>
  <node pkg="rosbag" type="record" name="record_mission" output="screen"
        args="-O $(arg bag) --lz4
              record/rgb/image_raw $(arg camera)/rgb/camera_info
              detections beliefs viewpoints viewpoint_poses cvops cvop_map plan plan_path candidates
              map odom tf tf_static
              mission_status find_objects/goal find_objects/feedback find_objects/result
              near/clusters navigator/plan
              sim_ground_truth/objects"/>
</launch>
