# A viewpoint sampled from a CVOP, with its approach trajectory (001 III-D).
uint32 id
uint32[] object_ids                # blobs seen from here (more than one where CVOPs intersect)
float64[] success_per_blob         # eq. 7 per blob, parallel to object_ids (a joint viewpoint's
                                   # success_probability is their product: both recognised)
geometry_msgs/Pose pose            # start of the approach, in the map frame
float32 potential                  # CVOP value at the start
float32 success_probability        # chance node probability (001 eq. 6-7)
float32 path_length_m              # control length from the robot on the occupancy grid
nav_msgs/Path approach             # trajectory along which frames are registered
