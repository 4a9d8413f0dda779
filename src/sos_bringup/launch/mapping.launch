<launch>
  <!-- OctoMap mapping (sos_cpp octomap_mapper): depth clouds -> OcTree -> projected grid `map`,
       occupied-voxel markers `occupied_cells`, services octomap_mapper/reset and /save.
       Same file for the simulator and the robot (the Kinect driver publishes the same cloud). -->
  <arg name="cloud" default="camera/depth_registered/points" doc="PointCloud2 topic to map"/>
  <arg name="frame_id" default="odom" doc="map frame (odom: no localization on the robot or in the simulator)"/>
  <arg name="publish_period" default="0.5" doc="s between grid publications after inserted clouds (0: after every inserted cloud)"/>
  <arg name="lockstep" default="false" doc="strict lockstep: a grid for every cloud, stamped with it"/>
  <arg name="machine" default="" doc="the machine tag to run on (search.launch heavy_address:=...; empty: this one)"/>
  <node pkg="sos_cpp" type="octomap_mapper" name="octomap_mapper" output="screen" machine="$(arg machine)">
    <rosparam command="load" file="$(find sos_cpp)/config/octomap_mapper.yaml"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="publish_period" value="$(arg publish_period)" unless="$(arg lockstep)"/>
    <param name="publish_period" value="0.0" if="$(arg lockstep)"/>
    <param name="publish_every_cloud" value="$(arg lockstep)"/>
    <remap from="cloud_in" to="$(arg cloud)"/>
  </node>
</launch>
