# Floor segmenter (sos_py.floor, node floor_segmenter): find small objects on the floor from far
# (papers 002 III-A, 000 3.3). Loaded by the launch file under ~ and by ./sos segment / bench.
# Made from sos_py/floor/params.py FLOOR_SPEC by ./sos params --write: edit the spec, not this file.
floor:
  superpixels:
    method: slic            # slic | slico | seeds | lsc | grid (cv2.ximgproc)
    scale: 0.75             # image scale for superpixels, tracks and residuals (1.0 = 640x480) [0.5, 1]
    region_size: 12         # px, superpixel side in the near band (at full resolution) [6, 24]
    far_region_size: 7      # px, superpixel side beyond far_range_m (0 = one size everywhere) [0, 16]
    far_range_m: 3.5        # m, floor distance where the far band (small superpixels) starts [2, 6]
    iterations: 3           # SLIC/SEEDS iterations (cost ~linear) [1, 10]
    ruler: 12.0             # SLIC compactness (lower follows colour edges closer) [5, 40]
    horizon_margin_px: 12   # px, above the horizon still processed (tilt/pitch slack) [0, 60]
  tracks:
    max_corners: 600        # KLT features [100, 2000]
    quality: 0.005          # goodFeaturesToTrack quality level [0.001, 0.05]
    min_distance_px: 7      # px, between features [3, 20]
    window_px: 15           # px, LK window side [7, 31]
    levels: 3               # LK pyramid levels [0, 5]
    min_tracks: 15          # fewer floor tracks -> diagnostic, no blobs [8, 100]
    min_cells: 5            # of an 8x6 grid the tracks must cover (else texture-less floor) [3, 30]
    ransac_px: 1.5          # px, RANSAC inlier threshold (tracks-only mode) [0.5, 4]
    gate_px: 4.0            # px, tracks this close to the predicted floor are floor candidates [1, 20]
    prediction_ok_px: 0.3   # px, odometry prediction good enough to keep without a fit (no mount) [0.1, 2]
    min_motion_px: 0.5      # px, median track motion below this = no motion (no odometry) [0.1, 3]
    min_baseline_m: 0.02    # m, odometry translation below this = no parallax [0.005, 0.2]
    fallback_floor_fraction: 0.6 # lower image fraction taken as floor when the mount is unknown [0.2, 0.8]
  residual:
    mode: photometric       # photometric = RMS normal flow of the pre-warped frame; grid = LK on a pixel grid
    grid_step_px: 4         # px, between grid points [2, 8]
    grid_window_px: 11      # px, LK window [7, 21]
    grid_min_eig: 0.3       # min eigenvalue (cv2.cornerMinEigenVal, float image) to use a grid point
                            #   [0.05, 5]
    quantile: 0.75          # quantile of a superpixel's point errors taken as its error [0.5, 0.95]
    blur_sigma_px: 1.0      # px, blur before the photometric residual [0, 3]
    grad_floor: 4.0         # grey levels/px added to the gradient (flat areas) [1, 10]
    min_texture: 4.0        # mean squared gradient for full unary weight [1, 50]
    track_weight: 0.0       # weight of one KLT track against the dense error (0: dense error only; a noisy
                            #   camera's tracks slide along plank edges) [0, 2]
    min_height_m: 0.01      # m, apparent height needed before an error counts [0.005, 0.05]
    nominal_height_m: 0.5   # m, camera height assumed when it is unknown [0.2, 2]
  appearance:               # colour novelty: each superpixel against the floor superpixels around it
    weight: 1.0             # colour-novelty unary on/off (0 = homography error only) [0, 2]
    tau: 5.0                # colour novelty (local floor spread units) equivalent to mrf/tau [3, 12]
    neighbours: 30          # floor superpixels in the local floor model [10, 80]
    row_weight: 6.0         # an image row counts this many columns when finding them [1, 12]
    anchor_px: 32.0         # px, between the local models along a row (full resolution) [8, 64]
    broad_exclude: 4.0      # superpixels this far from their band of rows' floor colour (robust spread units)
                            #   are not floor for the local model (a big object near the camera fills its own
                            #   neighbourhood; 0 = off) [0, 20]
    floor_min_weight: 0.0   # unary weight (texture) a floor candidate of the local model needs [0, 1]
    brightness_weight: 0.5  # a brightness difference counts this much of a chromaticity one (seams, grout and
                            #   shadows are darker floor) [0, 1]
    min_spread: 0.5         # spread floor of log brightness / chromaticity (x300) units [0.1, 3]
  mrf:
    tau: 3.0                # error (noise sigmas) where object and floor labels cost the same [1.5, 6]
    sigma_min_px: 0.03      # px, smallest noise level [0.01, 0.3]
    band_superpixels: 120   # superpixels per band of rows for the noise/colour models [30, 500]
    lambda: 0.6             # Potts smoothness weight (eq. 3 lambda_2) [0, 5]
    contrast: 1.5           # sigmas, contrast scale of the Potts weight [0.5, 5]
  blobs:
    min_area_px: 6          # px, smallest blob (at full resolution) [2, 100]
    max_width_m: 0.6        # m, wider blobs are furniture/walls [0.2, 2]
    max_count: 25           # more blobs than this = noise, reported as a diagnostic [5, 100]
    max_nonfloor_fraction: 0.35 # of the floor region; more = wrong homography, diagnostic [0.1, 0.8]
    min_peak_sigma: 3.3     # strongest superpixel of a blob, in sigmas (mrf/tau units) [2, 10]
    max_range_m: 8.0        # m, farther blobs are wall bottoms / beyond the search range [4, 20]
    refine_novelty: 5.0     # pixel colour novelty (appearance units) kept when fitting a blob to its pixels,
                            #   0 = off [0, 10]
    split_tall: false       # cut furniture/walls (above the horizon) away from blobs touching them
    reject_flat_in_depth: true # drop blobs whose depth returns all lie on the floor (texture, shadow)
    structure_height_m: 0.3 # m, depth returns this high where a blob stands: the foot of furniture [0.15, 1]
    structure_radius_m: 0.1 # m, ...within this of the blob (plus half its width; 0 = off) [0, 0.5]
    flat_check_range_m: 1.5 # m, ...only this near (farther the depth noise hides 2 cm objects) [0.5, 4]
    max_height_m: 0.5       # m, taller blobs are furniture legs or door frames [0.15, 2]
    min_floor_behind: 0.5   # fraction of floor-coloured pixels just above a blob (0 = off) [0, 1]
    floor_behind_novelty: 5.0 # ...floor-coloured: colour novelty (appearance units) below this [1, 10]
    max_behind_change: 4.0  # colour change behind vs in front of a blob (appearance units, 0 = off) [0, 20]
    behind_check_range_m: 4.0 # m, ...checked from this range on (walls are far; near, plank seams) [0, 8]
    close_px: 2             # px, vertical closing that joins a far object's top and bottom [0, 5]
    merge_gap_px: 80        # px, hand-held (no mount): blobs one above the other this close with no floor
                            #   measured between them are one object (0 = off) [0, 200]
    min_appearance: 3.0     # colour novelty a blob needs unless its parallax alone is strong [0, 10]
    parallax_only_sigma: 10.0 # sigmas of homography error that suffice without colour... [4, 30]
    parallax_only_range_m: 3.0 # m, ...within this range (far parallax noise ~ object parallax) [1, 6]
    flat_parallax_range_m: 0.0 # m, colour-found blobs this near need parallax (0 = off; 1.5 helps without
                               #   depth) [0, 3]
    min_near_parallax: 1.5  # sigmas of homography error such a near blob needs [0.5, 5]
  localization:
    pixel_sigma_px: 1.0     # px, contact-row uncertainty [0.3, 3]
    tilt_sigma_deg: 0.5     # deg, camera pitch uncertainty (robot rocking) [0, 3]
    depth_max_m: 4.0        # m, depth returns used up to this range [1, 4.5]
    depth_min_points: 5     # valid returns on a blob to use its depth [1, 100]
    depth_check_sigma: 3.0  # sigmas, pinhole and depth positions must agree within [1, 10]
  depth_objects:            # small objects standing in the depth image, missed by the parallax test
    enabled: true           # look for small objects standing in the depth image, missed by the parallax test
    range_m: 3.5            # m, only this near (beyond, the Kinect's noise hides small objects) [1, 4.5]
    min_points: 40          # depth returns above the floor an object needs [5, 1000]
    max_extent_m: 0.3       # m, larger groups of returns are not small objects [0.1, 1]
    max_height_m: 0.3       # m, groups touching anything taller are walls or furniture [0.1, 1]
    same_m: 0.2             # m, a depth object this close to a parallax blob is that blob [0, 1]
  tracker:
    gate_m: 0.35            # m, association gate (minimum) [0.1, 1]
    gate_fraction: 0.08     # of the distance, association gate growth with range [0, 0.2]
    min_hits: 2             # frames before a track is published [1, 10]
    max_misses: 10          # frames without a match before a track is dropped [1, 100]
