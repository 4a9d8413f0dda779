# octomap_mapper parameters (sos_cpp map part), loaded by launch/mapping.launch.
frame_id: map               # world frame of the map; clouds are transformed into it
resolution: 0.05            # m, voxel edge and grid cell (0.01..0.5)
tf_timeout: 0.3             # s, wait this long for the cloud's transform, else skip the cloud
publish_period: 0.5         # s, publish the grid and markers at most this often
point_stride: 2             # use every n-th point of the cloud (1 = all)
sensor_model:
  max_range: 4.0            # m, farther returns only clear space (Kinect depth is poor beyond)
  hit: 0.7                  # P(occupied | return in voxel)
  miss: 0.4                 # P(occupied | ray passes)
  min: 0.12                 # clamping thresholds
  max: 0.97
floor:
  max_z: 0.025              # m, returns at or below this height are floor: free, never obstacles
projection:
  obstacle_min_z: 0.03      # m, occupied voxels from this height ...
  obstacle_max_z: 1.0       # m, ... up to this one block the base (mast top ~0.5 m)
  free_max_z: 0.1           # m, free voxels below this mark a cell as seen floor
  bounds: [-12.0, -12.0, 12.0, 12.0]  # m [min_x, min_y, max_x, max_y]: the area the robot may map
                            # and go (fixed, so a goal far out is in unknown space, not off the map);
                            # [] = the bounding box of what was seen
