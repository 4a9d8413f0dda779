# One object found on the floor by the floor segmenter (papers 002 III-A, 000 3.3).
Header header                      # stamp of the image; frame_id of ground_pose (odom or map)
uint32 id                          # track id, stable across frames for one physical object
uint32 n_views                     # detections the track has joined, this one included
sensor_msgs/RegionOfInterest bbox  # in the RGB image
sensor_msgs/Image mask             # mono8, bbox-sized, 255 = object
geometry_msgs/Point32[] contour    # outer contour in image pixels (x, y; z unused)
uint32 area_px
bool has_ground_pose               # false when the blob is above the horizon
bool from_depth                    # position from depth returns (true) or the pinhole model
uint32 n_depth_points              # C_s of the papers: valid depth returns on the blob
geometry_msgs/PoseWithCovariance ground_pose  # the track's position on the floor after this
                                   # detection joined it (fused over its views)
float64 distance_m                 # camera to object at this detection
geometry_msgs/Vector3 size         # estimated extent in metres (width, depth, height)
string feature_type                # descriptor of `features` ("chroma_shape", "hu_rgb82"), empty = none
float32[] features
