# Viewpoint planning (sos_py.vop): VOP training, CVOPs, viewpoints and approach trajectories.
# Papers: 000 sec. 3.5.2 / 3.6, 001 sec. III-D / III-F. Loaded by the viewpoint_planner node
# (private parameters ~vop/...) and by ./sos train vop / ./sos bench vop.
vop:
  dir: py_nodes/sos_py/models/vop  # VOP files (<class>.json), workspace-relative or absolute
  train:
    angle_bin_deg: 10.0     # deg, angle bin of the polar histogram (10-15)
    r_min: 0.75             # m, inner radius: closer, the object leaves the Kinect image
    r_step: 0.25            # m, ring width
    r_limit: 4.0            # m, farthest ring tried
    floor: 0.25             # outer radius: first ring whose best angle is below this
    trials_per_cell: 8      # simulated views per angle x distance cell
    smooth: 0.5             # weight of the 8 neighbouring cells' trials in a cell's estimate
  viewpoints:
    ep_min: 0.45            # [0,1], queries with lower EP are left out of the CVOP (001 III-A)
    pose_mode: expected     # 'expected': VOP averaged over the yaw belief; 'mode': its argmax only
    position_sigma_m: 0.15  # m, least blob position uncertainty (per axis) the VOP is averaged over:
                            #   far blobs in missions lie a median 4 cm, RMS 21 cm from the object
    high_rel: 0.8           # (0,1], high-potential cells are >= high_rel * max(CVOP) ...
    high_abs: 0.2           # [0,1], ... and >= high_abs
    min_cluster_cells: 3    # cells, smaller clusters are ignored
    starts_per_cluster: 2   # start viewpoints sampled on each cluster's outer boundary
    start_separation_m: 0.3 # m, between start viewpoints of one cluster
    inflate_m: 0.25         # m, robot footprint kept clear of non-free cells (navigator: 0.177 + 0.05)
    max_steps: 60           # cells, longest approach trajectory
    step_tolerance: 0.05    # a step may lose this much potential (empirical VOPs are noisy)
    rb_frames: 4            # frames of eq. 6 along the approach (001 Fig. 7: 4 registered frames)
    rb_clip: 0.01           # per-frame probabilities clipped to [clip, 1-clip]
    image_margin_px: 20     # px, object centre kept this far inside the image
    object_height_m: 0.05   # m, the point kept in view is at half this height
    depth_min_m: 0.5        # m, Kinect gives no depth closer than this
    line_of_sight: true     # occupied cells (>= 50) between camera and object block the view
    los_ignore_m: 0.15      # m, ... except this close to the object (it may be in the map)
    joint: true             # also find viewpoints that serve two blobs (000 Fig. 6)
    joint_rel: 0.7          # (0,1], joint map threshold, fraction of each CVOP's maximum
    drop_unreachable: true  # drop viewpoints with no free path from the robot
