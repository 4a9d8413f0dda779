# Parameters of near recognition: the near_recognizer node (loaded into its private namespace by
# launch/near_recognizer.launch and search.launch) and sos_near_classify (the lockstep missions'
# recognizer, --params; this file by default) read the same names. Each line: meaning, unit,
# range; a value outside its range stops the node or the tool, naming it.

# --- the node only ---
model_dir: ""                 # directory made by `./sos train near` (vocabulary.yaml + classifier.yaml); "" = none
fixed_frame: odom             # frame in which frames are registered and answers are given
expected_frame: ""            # if set, clouds in any other frame are refused (e.g. camera_rgb_optical_frame)
n_frames: 1                   # frames from the buffer when the request says 0 and nothing was captured, 1-6
frame_spacing_deg: 5.0        # deg, minimum bearing change between buffered frames registered together, 0-30
frame_timeout: 2.0            # s, refuse when the newest cloud is older (0 = no limit), 0-60
buffer_size: 12               # distinct viewpoints kept for multi-frame registration (~10 MB each), 1-30
keep_distance: 0.01           # m, a cloud from a camera that moved less than this (and keep_angle_deg)
keep_angle_deg: 1.0           #   replaces the previous one instead of adding a viewpoint, 0-1 m, 0-30 deg
capture_wait: 1.0             # s, ~capture waits this long for a cloud stamped after the call, 0-10
capture_max_age: 120.0        # s, captured frames older than this at a recognition are dropped, 1-3600
max_captures: 8               # approach frames kept by ~capture (the oldest dropped), 1-30

# --- the recognition (sos::near::NearPipeline; the node and the tool) ---
roi_radius: 0.45              # m, the object cluster's centroid within this of the target (far positions are 20-40 cm off), 0.05-1.0
min_points: 200               # returns within the crop a frame needs, else it did not see the place, 0-100000
crop:
  radius: 0.7                 # m, returns within this of the target (horizontally, fixed frame) are segmented, floor included; 0 = whole cloud, 0-5
  max_z: 0.8                  # m, fixed-frame height: higher returns are dropped (table tops, walls), 0.1-5
  floor_z: 0.015              # m, fixed-frame height: returns above it within roi_radius count as "something there", 0-0.2
segmentation:                 # the segmentation the model was trained on (sos::near::datasetSegmentation)
  voxel_leaf: 0.005           # m, downsampling before RANSAC (0 = off), 0-0.02
  plane_distance: 0.015       # m, RANSAC inlier band of the floor, 0.005-0.05
  plane_iterations: 300       # RANSAC iterations, 50-5000
  max_tilt_deg: 15.0          # deg, floor normal vs the fixed frame's z, 1-45
  min_height: 0.008           # m, object points are higher above the floor than max(this, noise band), 0.003-0.03
  depth_noise_k: 0.0012       # 1/m, Kinect depth noise sigma_z = k z^2 (catkin_ws_config/kinect.yaml), 0-0.01
  noise_sigmas: 3.0           # noise band in sigmas, 0-10
  sor_mean_k: 20              # neighbours for statistical outlier removal (0 = off), 0-100
  sor_stddev: 1.5             # drop points farther than mean + k sigma, 0.1-10
  cluster_tolerance: 0.02     # m, Euclidean clustering distance, 0.005-0.05
  min_cluster_points: 10      # points after downsampling (a lying AA battery at 1.6 m has a dozen), 1-1000
  max_cluster_points: 60000   # points, 100-1000000
  max_height: 0.6             # m above the floor: small floor objects only, 0.1-2
  max_extent: 0.6             # m, largest side of a cluster's box, 0.05-2
  max_base_gap: 0.04          # m, lowest point to the floor: the object stands on it, 0-0.2
  top_margin: 0.02            # m, a cluster reaching within this of max_height was cut there (a leg, a wall), 0-0.5
registration:
  max_correspondence: 0.03    # m, ICP pairing distance (bound on odometry error), 0.005-0.1
  max_iterations: 40          # ICP iterations per frame, 1-500
  voxel_leaf: 0.003           # m, merged-cloud downsampling (0 = off), 0-0.02
  max_fitness: 0.0004         # m^2, worse mean squared ICP error keeps the odometry pose, 0-0.01
