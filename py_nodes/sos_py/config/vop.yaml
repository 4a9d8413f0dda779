# Viewpoint planning (sos_py.vop): VOP training, CVOPs, viewpoints and approach trajectories.
# Papers: 000 sec. 3.5.2 / 3.6, 001 sec. III-D / III-F. Loaded by the viewpoint_planner node
# (private parameters ~vop/...) and by ./sos train vop / ./sos bench vop; the camera mount comes from
# catkin_ws_config/robot.yaml. Made from sos_py/vop/{config,train,viewpoints}.py specs by ./sos params --write.
vop:
  dir: py_nodes/sos_py/models/vop # VOP files (<class>.json), workspace-relative or absolute
  train:
    angle_bin_deg: 10.0     # deg, angle bin of the polar histogram (10-15) [1, 90]
    r_min: 0.75             # m, inner radius: closer, the object leaves the Kinect image (>= 0)
    r_step: 0.25            # m, ring width (>= 0.01)
    r_limit: 4.0            # m, farthest ring tried (>= 0)
    floor: 0.25             # outer radius: first ring whose best angle is below this [0, 1]
    trials_per_cell: 8      # simulated views per angle x distance cell (>= 1)
    smooth: 0.5             # weight of the 8 neighbouring cells' trials in a cell's estimate (>= 0)
  viewpoints:
    ep_min: 0.45            # queries with lower EP are left out of the CVOP, S_q^v (001 III-A) [0, 1]
    pose_mode: expected     # 'expected': VOP averaged over the yaw belief; 'mode': its argmax only
    position_sigma_m: 0.15  # m, least blob position uncertainty (per axis) the VOP is averaged over: far
                            #   blobs in missions lie a median 4 cm, RMS 21 cm from the object (>= 0)
    high_rel: 0.8           # high-potential cells are >= high_rel * max(CVOP) ... (> 0) [0, 1]
    high_abs: 0.2           # ... and >= high_abs [0, 1]
    min_cluster_cells: 3    # cells, smaller clusters are ignored (>= 0)
    starts_per_cluster: 2   # start viewpoints sampled on each cluster's outer boundary (>= 1)
    start_separation_m: 0.3 # m, between start viewpoints of one cluster (>= 0)
    inflate_m: 0.25         # m, robot footprint kept clear of non-free cells (navigator: 0.177 + 0.05) (>= 0)
    max_steps: 60           # cells, longest approach trajectory (>= 0)
    step_tolerance: 0.05    # a step may lose this much potential (empirical VOPs are noisy) [0, 1]
    rb_frames: 4            # frames of eq. 6 along the approach (001 Fig. 7: 4 registered frames) (>= 1)
    rb_clip: 0.01           # per-frame probabilities clipped to [clip, 1-clip] so one frame cannot veto
                            #   [0, 0.5]
    image_margin_px: 20     # px, object centre kept this far inside the image (>= 0)
    object_height_m: 0.05   # m, the point kept in view is at half this height (>= 0)
    depth_min_m: 0.5        # m, Kinect gives no depth closer than this (>= 0)
    line_of_sight: true     # occupied cells (>= 50) between camera and object block the view
    los_ignore_m: 0.15      # m, ... except this close to the object (it may be in the map) (>= 0)
    joint: true             # also find viewpoints that serve two blobs (000 Fig. 6)
    joint_rel: 0.7          # joint map threshold, fraction of each CVOP's maximum (> 0) [0, 1]
    drop_unreachable: true  # drop viewpoints with no free path from the robot
