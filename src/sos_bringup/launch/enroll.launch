<launch>
  <!-- Record an enrollment capture on the robot: drive (or carry) the Kinect around the object on
       the floor, a circle at 0.8-1.5 m facing it, then a pass from 5 to 3 m, as
       `./sos sim capture` does in simulation. The bag has the layout `./sos enroll` reads
       (sos_py.enroll.bag, the same topics as a simulated capture): RGB, registered depth, both
       camera_infos, /odom, /tf and /tf_static. Then, off the robot or on it, `./sos enroll NAME`
       with the bag (and every 15th frame of a 30 Hz Kinect): sos_py/src/sos_py/enroll/README.md.
       The drivers are included as in robot.launch (drivers:=true); otherwise start them so that
       /camera/rgb/image_raw, /camera/depth_registered/image_raw (depth_registration:=true),
       /odom and tf (odom -> base_footprint, /tf_static base_footprint -> camera_rgb_optical_frame)
       exist. The RGB and depth images of a frame must carry one stamp (the OpenNI driver's
       depth registration does; the simulator does). -->
  <arg name="bag" default="$(env HOME)/sos_capture.bag" doc="output bag file"/>
  <arg name="duration" default="90" doc="s of recording, then rosbag stops (60-90 s: circle and pass)"/>
  <arg name="exit_when_done" default="true" doc="stop the launch when the recording ends"/>
  <arg name="drivers" default="false" doc="true: include turtlebot_bringup minimal.launch and openni_launch"/>

  <group if="$(arg drivers)">
    <param name="/use_sim_time" value="false"/>
    <include file="$(find turtlebot_bringup)/launch/minimal.launch"/>
    <include file="$(find openni_launch)/launch/openni.launch">
      <arg name="depth_registration" value="true"/>
    </include>
  </group>

  <!-- topic names as sos_py.sim.record_bag.TOPICS (what ./sos sim capture writes) -->
  <node pkg="rosbag" type="record" name="record_capture" output="screen" required="$(arg exit_when_done)"
        args="-O $(arg bag) --lz4 --duration=$(arg duration)
              /camera/rgb/image_raw /camera/rgb/camera_info
              /camera/depth_registered/image_raw /camera/depth_registered/camera_info
              /odom /tf /tf_static"/>
</launch>
