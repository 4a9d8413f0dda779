# TurtleBot 2 (Kobuki base) with a Kinect on a mast. Loaded by launch files and read by the
# simulator, the floor segmenter (camera height/tilt when tf is missing) and the navigator.
robot:
  base_radius: 0.177        # m, Kobuki footprint radius
  base_height: 0.09         # m, top plate of the base above the floor
  max_linear_speed: 0.7     # m/s, Kobuki limit
  max_angular_speed: 3.0    # rad/s, Kobuki limit
  wheel_separation: 0.23    # m
camera:
  mast_height: 0.45         # m, optical centre above the floor
  tilt_deg: 10.0            # degrees down from horizontal (positive = looking down)
  x_offset: 0.05            # m, camera ahead of the base centre
