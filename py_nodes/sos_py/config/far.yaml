# Guess from far (sos_py.far): per-object GMMs, pose from far, existential-probability belief.
# Papers: 002 sec. III-B, 000 sec. 3.4 / 3.6, 001 sec. III-C. Loaded into the far_guess node's
# private namespace (~model, ~queries, ...) by the launch file; ./sos train/eval far use the
# same defaults (sos_py.far.train.TrainConfig).
model: py_nodes/sos_py/models/far_library.npz  # far model (.npz) from ./sos train far
queries: []                 # object names to search for; set by the mission (unknown names fail at start)
ep_threshold: 0.45          # (0,1), EP below which a query is ruled out for a blob (001 III-A: 0.45)
p_clip: 0.03                # (0,0.5), each view's score is clipped to [p, 1-p] before fusion:
                            #   one view moves a query's log-odds by at most log((1-p)/p) = 3.5.
                            #   In missions a few views in 20 are garbage (a partial mask, two
                            #   objects in one blob) and score exactly 0; at 0.001 four of them
                            #   outvote twenty good views (mission README, "far EPs")
use_chamfer: true           # refine the pose from far by directional chamfer matching (001 III-C-2)
pose_min_score: 0.05        # [0,1], pose only for queries whose score in the view reaches this
image_buffer: 30            # images kept to match detection stamps (1-300)
base_frame: base_footprint   # robot base frame: each view's bearing starts at its position

# Training (./sos train far): how a near image is turned into far views (features.far_view)
train:
  descriptor: chroma_shape  # chroma_shape (default) | hu_rgb82 (the papers' 82-d vector)
  pca_dim: 24               # PCA dimensions (the papers: 7)
  n_aug: 12                 # far views synthesized per training image
  size_px: [12, 24]         # px, far blob size range
  gain: [0.7, 1.3]          # brightness gain range
  blur_sigma_max: 0.8       # px, Gaussian blur sigma up to this
  noise_sigma: 5.0          # grey levels (of 255), sensor noise
  max_components: 6         # GMM components tried per object, chosen by BIC
  reg_covar: 0.001          # added to GMM covariance diagonals (PCA units^2)
