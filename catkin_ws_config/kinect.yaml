# Kinect v1 (Xbox 360) RGB-D sensor model, as the openni/freenect drivers report it.
kinect:
  width: 640                # px
  height: 480               # px
  fx: 525.0                 # px, focal length (57 x 43 degree field of view)
  fy: 525.0                 # px
  cx: 319.5                 # px
  cy: 239.5                 # px
  depth_min: 0.5            # m, no return closer than this
  depth_max: 4.5            # m, no return beyond this (RGB still sees far objects)
  depth_noise_k: 0.0012     # sigma_z = k * z^2 (m), grows with the square of distance
  depth_quantization: 0.001 # m, depth is stored in mm steps by the driver
  rate: 30.0                # Hz, driver frame rate

  # ---- the realistic Kinect (sos_py/sim/camera_model.py, depth_model.py) --------------------
  # Sources: [TUM] Sturm et al. 2012, TUM RGB-D benchmark, Kinect "freiburg2" calibration;
  # [KE] Khoshelham & Elberink 2012, Accuracy and resolution of Kinect depth data;
  # [SM] Smisek et al. 2011, 3D with Kinect; [FN] libfreenect src/cameras.c;
  # [real] measured on the real Kinect frame milk_cartoon_all_small_clorox.pcd (PCL test data)
  # with `./sos sim kinect-stats` (sos_py/sim/kinect_stats.py); [assumed] no source at hand:
  # a plausible value, named as such.
  realism: true             # THE switch: true = this realistic Kinect and rooms lit like rooms
                            # (the default); false = the ideal camera (pinhole, noise
                            # above). Overridden by --camera ideal|realistic (./sos demo, bench,
                            # sim frames) and the simulator node's ~camera/ideal.
  device_seed: 0            # seed of this Kinect's fixed-pattern errors (the same in every world)
  distortion: [0.2312, -0.7849, -0.0033, -0.0001, 0.9172]  # plumb_bob k1 k2 p1 p2 k3 of the
                            # RGB lens [TUM freiburg2]; published in camera_info.D, K unchanged
  rgb:
    bayer: GRBG             # colour filter array, rows "G R G R / B G B G" [FN]; demosaiced on the
                            # host, bilinear as libfreenect does (cv2 Bayer -> RGB)
    lens_blur_px: 0.3       # px, Gaussian sigma of the lens; [real]: bottle/carpet edges rise in 1-2 px
    vignetting: 0.5         # fraction of the cos^4 fall-off left after the lens' correction:
                            # corners at 0.70 of the centre [assumed]
    sensitivity: [1.0, 1.0, 0.32]  # raw R G B response to indoor light relative to G: white balance
                            # then lifts blue ~3x, with its noise; [real]: blue noise is 2.5-4x
                            # green's, red's about green's
    read_noise_dn: 1.2      # DN (0-255 scale) at unit analog gain, grows with the gain [real, fitted]
    shot_noise_dn2: 0.012   # DN^2 of variance per DN of raw signal (Poisson) [real, fitted]
    exposure_max_s: 0.030   # s, longest exposure at 30 Hz; dim rooms run there and raise the gain
                            # [assumed: AE at the frame time]
    room_exposure: 0.55     # raw DN per rendered DN at exposure_max_s and unit gain: how dim the
                            # room is for the sensor (AE then needs gain ~1.3) [assumed]
    analog_gain_max: 8.0    # highest sensor gain (noise grows with it) [assumed]
    row_time_s: 6.2e-5      # s per row of the rolling shutter: readout over ~0.9 of the 33 ms
                            # frame [assumed]
    ae_target_dn: 72.0      # mean grey level auto exposure aims at; [real]: the frame's mean luma 72
    ae_time_constant_s: 0.5 # s, how fast auto exposure follows the scene [assumed]
    ae_jitter: 0.03         # relative per-frame gain jitter (log-normal sigma) [assumed]
    awb_strength: 0.3       # white balance: 1 / sensitivity, and grey world corrects this fraction
                            # (in log) of the colour cast that leaves;
                            # [real]: carpet frame keeps R:G:B = 1.10:1:0.91
    awb_time_constant_s: 1.0  # s [assumed]
    awb_jitter: 0.01        # relative per-frame R and B gain jitter [assumed]
  depth:
    disparity_focal_px: 580.0   # IR camera focal length, px [KE]
    baseline_m: 0.075       # IR camera - projector, m [KE]; depth step = z^2 / (8 f b)
    subpixel: 8             # disparity in 1/8 px [KE]; [real]: steps 4.5 mm at 1.25 m,
                            # 11.5 mm at 2.0 m, i.e. 0.00287 z^2 = 1 / (8 x 580 x 0.075)
    disparity_noise_px: 0.10  # px sigma of the disparity per frame; [real]: 16 px floor patches
                            # scatter 0.0024 z^2 m (quantisation included) [KE]: 0.07 px
    noise_correlation_px: [2.0, 1.0]  # px Gaussian sigma (x, y) of that noise; [real]: the floor's
                            # depth residual correlates 0.5 at 4 px along rows, 2 px down columns
    fixed_pattern_px: 0.2   # px sigma of a smooth disparity error fixed to the sensor [SM];
                            # [real]: 0.20-0.23 px of floor residual at >= 20 px scales
    fixed_pattern_scale_px: 40.0  # px, size of its features [real]
    projector_x_m: 0.041    # m, IR projector right of the RGB camera as its shadow shows; [real]:
                            # shadow widths left of objects, median 0.041 (IQR 0.030-0.047);
                            # 0.050 by the device's geometry, edge bleeding narrows it
    ir_camera_x_m: -0.020   # m, IR camera left of the RGB camera: holes right of near objects
                            # after registration; [real] median 0.020, [SM] ~0.025
    edge_jump: 0.05         # relative depth jump that is an occlusion edge [assumed]
    edge_band_px: 2         # px around occlusion edges where returns drop out... [real]: the
                            # holes right of objects are ~2 px wider than the camera offset explains
    edge_drop: 0.5          # ... with this probability (in blobs)
    return_none: 0.001      # IR return (albedo x cos(incidence) / z^2, 1 = white facing at 1 m)
    return_full: 0.004      # below return_none no depth, above return_full always [assumed];
                            # [real]: holes do not grow on darker surfaces (2-6 % at grey 16-112)
    specular_cos: 0.985     # |cos| of the view-normal angle above which a glossy surface saturates
                            # the IR camera (no depth) [assumed]
    hole_blob_px: 1.5       # px, size of the blobs holes come in [real: 26 of 55 holes <= 4 px]
    border_px: [26, 20, 34, 17]  # px without depth at the left, top, right, bottom edges of the
                            # registered image (the IR camera's smaller view); [real]: where half
                            # of a line has depth (its ragged edge starts at 17 16 21 16)
    materials:              # IR [albedo, gloss] by surface: floors (textures.FLOOR_MATERIAL),
                            # object classes (objects.py material), walls and furniture [assumed]
      matte: [1.0, 0.0]
      varnished: [0.8, 0.35]
      glazed: [0.7, 0.5]
      glossy: [0.7, 0.6]
      metal: [0.1, 0.97]
