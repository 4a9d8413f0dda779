# Parameters of near_recognizer (loaded into its private namespace by launch/near_recognizer.launch).
# Defaults here match the code; each line: meaning, unit, range.
model_dir: ""                 # directory made by `./sos train near` (vocabulary.yaml + classifier.yaml); "" = none
fixed_frame: odom             # frame in which frames are registered and answers are given
expected_frame: ""            # if set, clouds in any other frame are refused (e.g. camera_rgb_optical_frame)
roi_radius: 0.3               # m, search radius around the requested target, 0.05-1.0
n_frames: 1                   # frames registered by ICP when the request says 0, 1-6 (paper's best: 4)
frame_spacing_deg: 5.0        # deg, minimum bearing change between registered frames, 0-30 (paper: ~5)
frame_timeout: 2.0            # s, refuse when the newest cloud is older (0 = no limit)
buffer_size: 12               # distinct viewpoints kept for multi-frame registration (~10 MB each), 1-30
keep_distance: 0.01           # m, a cloud from a camera that moved less than this (and keep_angle_deg)
keep_angle_deg: 1.0           #   replaces the previous one instead of adding a viewpoint
segmentation:
  voxel_leaf: 0.005           # m, downsampling before RANSAC, 0-0.02
  plane_distance: 0.015       # m, RANSAC inlier band of the floor, 0.005-0.05
  max_tilt_deg: 15.0          # deg, floor normal vs the fixed frame's z, 1-45
  cluster_tolerance: 0.02     # m, Euclidean clustering distance, 0.005-0.05
  min_cluster_points: 40      # points after downsampling, 5-1000
  max_height: 0.6             # m, taller points are not small floor objects, 0.1-2
registration:
  max_correspondence: 0.03    # m, ICP pairing distance (bound on odometry error), 0.005-0.1
  max_iterations: 40          # ICP iterations per frame, 5-200
