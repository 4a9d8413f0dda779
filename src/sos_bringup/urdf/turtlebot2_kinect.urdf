<?xml version="1.0"?>
<!-- TurtleBot 2 (Kobuki base, three plates on standoffs) with a Kinect on a mast.
     Plain URDF (no xacro). The camera joint must agree with catkin_ws_config/robot.yaml
     (camera/mast_height 0.45 m above the floor, tilt_deg 10 down, x_offset 0.05 m); the
     simulator checks this against robot_description at start-up and warns if they differ.
     Frames: base_footprint (on the floor) -> base_link -> camera_link -> camera_rgb_optical_frame
     (the frame of camera/rgb and camera/depth_registered). -->
<robot name="turtlebot2_kinect">
  <material name="kobuki_black"><color rgba="0.12 0.12 0.12 1"/></material>
  <material name="plate_grey"><color rgba="0.55 0.55 0.55 1"/></material>
  <material name="standoff"><color rgba="0.8 0.8 0.8 1"/></material>
  <material name="kinect_black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="wheel"><color rgba="0.2 0.2 0.2 1"/></material>

  <link name="base_footprint"/>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.0451" rpy="0 0 0"/>
      <geometry><cylinder radius="0.177" length="0.0702"/></geometry>
      <material name="kobuki_black"/>
    </visual>
    <visual>
      <!-- bumper marking the front -->
      <origin xyz="0.165 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.2 0.03"/></geometry>
      <material name="plate_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0451" rpy="0 0 0"/>
      <geometry><cylinder radius="0.178" length="0.0702"/></geometry>
    </collision>
    <inertial>
      <mass value="2.4"/>
      <origin xyz="0 0 0.04"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.035"/>
    </inertial>
  </link>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.0102" rpy="0 0 0"/>
  </joint>

  <link name="wheel_left_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.035" length="0.0206"/></geometry>
      <material name="wheel"/>
    </visual>
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.115 0.0250" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="wheel_right_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.035" length="0.0206"/></geometry>
      <material name="wheel"/>
    </visual>
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.115 0.0250" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <!-- the TurtleBot 2 stack: plates on standoffs -->
  <link name="plate_bottom_link">
    <visual>
      <geometry><cylinder radius="0.16" length="0.006"/></geometry>
      <material name="plate_grey"/>
    </visual>
  </link>
  <joint name="plate_bottom_joint" type="fixed">
    <parent link="base_link"/>
    <child link="plate_bottom_link"/>
    <origin xyz="-0.02 0 0.1285" rpy="0 0 0"/>
  </joint>
  <link name="plate_middle_link">
    <visual>
      <geometry><cylinder radius="0.16" length="0.006"/></geometry>
      <material name="plate_grey"/>
    </visual>
  </link>
  <joint name="plate_middle_joint" type="fixed">
    <parent link="base_link"/>
    <child link="plate_middle_link"/>
    <origin xyz="-0.02 0 0.1831" rpy="0 0 0"/>
  </joint>
  <link name="plate_top_link">
    <visual>
      <geometry><cylinder radius="0.16" length="0.006"/></geometry>
      <material name="plate_grey"/>
    </visual>
  </link>
  <joint name="plate_top_joint" type="fixed">
    <parent link="base_link"/>
    <child link="plate_top_link"/>
    <origin xyz="-0.02 0 0.3871" rpy="0 0 0"/>
  </joint>
  <link name="standoffs_link">
    <visual>
      <origin xyz="0.1 0.1 0.2578" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.259"/></geometry>
      <material name="standoff"/>
    </visual>
    <visual>
      <origin xyz="0.1 -0.1 0.2578" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.259"/></geometry>
      <material name="standoff"/>
    </visual>
    <visual>
      <origin xyz="-0.12 0.1 0.2578" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.259"/></geometry>
      <material name="standoff"/>
    </visual>
    <visual>
      <origin xyz="-0.12 -0.1 0.2578" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.259"/></geometry>
      <material name="standoff"/>
    </visual>
    <visual>
      <!-- the camera mast -->
      <origin xyz="0.05 0 0.4" rpy="0 0 0"/>
      <geometry><box size="0.02 0.04 0.03"/></geometry>
      <material name="standoff"/>
    </visual>
  </link>
  <joint name="standoffs_joint" type="fixed">
    <parent link="base_link"/>
    <child link="standoffs_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- Kinect: camera_link is at the RGB optical centre, x forward, pitched down 10 degrees.
       z = 0.45 (mast_height) - 0.0102 (base_joint) -->
  <link name="camera_link">
    <visual>
      <origin xyz="-0.03 0.0125 0" rpy="0 0 0"/>
      <geometry><box size="0.064 0.28 0.038"/></geometry>
      <material name="kinect_black"/>
    </visual>
    <collision>
      <origin xyz="-0.03 0.0125 0" rpy="0 0 0"/>
      <geometry><box size="0.064 0.28 0.038"/></geometry>
    </collision>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera_link"/>
    <origin xyz="0.05 0 0.4398" rpy="0 0.17453292519943295 0"/>
  </joint>
  <link name="camera_rgb_optical_frame"/>
  <joint name="camera_rgb_optical_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_rgb_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
</robot>
