<launch>
  <!-- Record a mission: the report topics ./sos inspect turns back into its report and pictures
       (sos_py/mission/topics.py REPORT_TOPICS, the names ./sos demo's mission.bag uses too), and
       what `rosbag play` needs to drive rviz (VIEW_TOPICS). RGB images at a reduced rate (topic_tools
       throttle). Ground truth (sim only) is recorded for scoring, never read by the pipeline.
       test_record_topics.py keeps this list and topics.py equal. -->
  <arg name="bag" default="$(env HOME)/sos_mission.bag" doc="output bag file"/>
  <arg name="camera" default="camera"/>
  <arg name="image_rate" default="1.0" doc="Hz of the recorded RGB images"/>
  <node pkg="topic_tools" type="throttle" name="record_image_throttle"
        args="messages $(arg camera)/rgb/image_raw $(arg image_rate) record/rgb/image_raw"/>
  <node pkg="rosbag" type="record" name="record_mission" output="screen"
        args="-O $(arg bag) --lz4
              mission/meta mission/status mission/found mission/report recognitions odom map
              record/rgb/image_raw sim_ground_truth/objects
              $(arg camera)/rgb/camera_info detections beliefs viewpoints viewpoint_poses cvops cvop_map
              plan plan_path candidates tf tf_static find_objects/goal find_objects/feedback
              find_objects/result near/clusters navigator/plan"/>
</launch>
