<launch>
  <!-- The skeleton node: where an image pixel lies on the floor. Remap `camera` to the
       camera namespace of the simulator or the Kinect driver. -->
  <arg name="camera" default="camera/rgb"/>
  <node pkg="sos_py" type="pixel_to_ground" name="pixel_to_ground" output="screen">
    <rosparam command="load" file="$(find sos_py)/config/pixel_to_ground.yaml"/>
    <remap from="camera_info" to="$(arg camera)/camera_info"/>
  </node>
</launch>
