# simulator: PyBullet TurtleBot 2 + Kinect (sos_py/sim). Robot size, speed limits and the camera
# pose come from catkin_ws_config/robot.yaml, the Kinect model from kinect.yaml; these are the
# simulator's own values. Loaded into the node's private namespace by launch/sim.launch; room is
# read by sos_py/sim/lighting.py. Made from nodes/simulator's PARAMS and sim/lighting.py ROOM_SPEC
# by ./sos params --write.
rate: 10.0                  # Hz, of simulated time: one rendered frame (and one /clock tick) per 1/rate s
                            #   [1, 30]
lockstep: true              # true: simulated time advances only when a frame is rendered and published (runs
                            #   as fast as rendering allows); false: paced to real time
real_time_factor: 1.0       # with lockstep false: simulated seconds per wall second [0.05, 10]
lockstep_wait_for: ""       # optional topic (any type): before each frame, wait for one message on it
lockstep_timeout: 5.0       # s, (wall) to wait on lockstep_wait_for before rendering anyway [0.01, 600]
cmd_vel_timeout: 0.6        # s, (simulated): the base stops when no cmd_vel came for this long [0.05, 10]
publish_points: true        # publish camera/depth_registered/points (costs ~10 ms a frame)
ground_truth_segmentation: true # publish sim_ground_truth/segmentation (object ids, 32SC1)
noise_seed: 0               # seed of depth and odometry noise [0, 2147483647]
odom:                       # odometry error (fixed biases and random walks); the Kobuki's heading is the
                            #   gyro's
  linear_scale: 0.01        # fractional bias of travelled distance [-0.2, 0.2]
  angular_scale: 0.003      # fractional bias of turned angle (gyro scale) [-0.2, 0.2]
  linear_sigma: 0.01        # m/sqrt(m), odometry distance noise per sqrt(m) travelled [0, 0.5]
  angular_sigma: 0.003      # rad/sqrt(rad), odometry turn noise per sqrt(rad) turned [0, 0.5]
  yaw_drift: 0.001          # rad/m, odometry yaw drift per m travelled [-0.1, 0.1]
frames:
  odom: odom                # odometry frame
  base: base_footprint      # robot base frame
  camera: camera_rgb_optical_frame # Kinect RGB optical frame
  world: world              # frame of the ground truth (= odom at start); not in tf
room:                       # rooms lit like rooms, with kinect.yaml realism on (sos_py/sim/lighting.py)
  lamp_spacing_m: 3.5       # m, ceiling lamps on a grid about this far apart (6 in a 12 x 7 m room) [0.5, 20]
  lamp_jitter: 0.25         # relative spread of the lamps' brightness [0, 1]
  ambient: 0.45             # share of the floor's light that is indirect: no pools, contact shadows only
                            #   [0, 1]
  lamp_radius_m: 0.15       # m, a lamp's size: the penumbra of tall things' shadows (> 0) [0, 2]
  shadow_strength: 0.7      # share of a lamp's light that an object's shadow takes away [0, 1]
  peak: 1.2                 # brightest floor point relative to the texture [0.5, 1.27]
  gloss:                    # lamps' highlights on the floor, by floor type: [strength, Blinn-Phong shininess]
    wood: [0.25, 40.0]      # varnished planks: broad, faint lamp reflections
    tiles: [0.45, 80.0]     # glazed tiles: tighter, brighter ones
    carpet: [0.0, 1.0]      # none
