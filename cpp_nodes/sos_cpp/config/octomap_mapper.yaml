# Parameters of mapping: the octomap_mapper node (loaded by launch/mapping.launch) and
# octomap_mapper_tool (the lockstep missions' map, --params; this file by default) read the same
# names (sos_cpp::map::readMapperParams). Each line: meaning, unit, range; a value outside its
# range stops the node or the tool, naming it.

# --- the node only ---
frame_id: map               # world frame of the map; clouds are transformed into it
base_frame: base_footprint  # the robot's base: the insertion gate and the footprint follow it ("" = the camera, no footprint)
tf_timeout: 0.3             # s, wait this long past the cloud's stamp for its transforms, else skip the cloud, 0-10
publish_period: 0.5         # s, publish the grid and markers at most this often after an inserted cloud; 0 = after every one, 0-60
publish_every_cloud: false  # one map per cloud received, stamped with it (the last one again when the cloud was not inserted): strict lockstep

# --- the insertion path (sos_cpp::map::Mapper; the node and the tool) ---
resolution: 0.05            # m, voxel edge and grid cell, 0.01-0.5
point_stride: 2             # every n-th row and column of an organized cloud (n-th point otherwise), 1-16
insert:                     # a cloud is inserted when the base moved or turned this much since the
  min_translation: 0.3      #   last inserted one: m, 0-10 (0 = every cloud)
  min_rotation: 0.35        #   rad, 0-3.15 (0 = every cloud)
footprint:                  # unknown cells under the base are free (the camera cannot see there)
  radius: 0.2               # m, around the base at every inserted cloud, 0-2
  initial_radius: 0.3       # m, around the base at the first inserted cloud (the start), 0-2
sensor_model:
  max_range: 4.0            # m, farther returns only clear space (Kinect depth is poor beyond), 0-20 (0 = unlimited)
  hit: 0.7                  # P(occupied | return in voxel), 0.5-1
  miss: 0.4                 # P(occupied | ray passes), 0-0.5
  min: 0.12                 # clamping thresholds, 0 < min < max < 1
  max: 0.97
floor:
  max_z: 0.025              # m, returns at or below this height are floor: free, never obstacles, -0.5-0.5
projection:
  obstacle_min_z: 0.03      # m, occupied voxels from this height ...
  obstacle_max_z: 1.0       # m, ... up to this one block the base (mast top ~0.5 m)
  free_max_z: 0.1           # m, free voxels below this mark a cell as seen floor
  bounds: [-12.0, -12.0, 12.0, 12.0]  # m [min_x, min_y, max_x, max_y]: the area the robot may map
                            # and go (fixed, so a goal far out is in unknown space, not off the map);
                            # [] = the bounding box of what was seen
