<launch>
  <!-- near_recognizer: recognize the object near a point (service sos_msgs/Recognize "recognize").
       The default model is the committed one for the simulator library; `./sos train near`
       writes a fresh one into out/near/model. -->
  <arg name="model_dir" default="$(find sos_cpp)/models/near_library" />
  <arg name="camera" default="camera" />
  <node pkg="sos_cpp" type="near_recognizer" name="near_recognizer" output="screen">
    <rosparam command="load" file="$(find sos_cpp)/config/near_recognizer.yaml" />
    <param name="model_dir" value="$(arg model_dir)" />
    <remap from="camera/depth_registered/points" to="$(arg camera)/depth_registered/points" />
  </node>
</launch>
