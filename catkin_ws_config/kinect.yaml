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
