# View-point-of-recognition map of one object class, in the object's own frame (000 3.5.2).
string object_class
string version
float32 angle_bin                  # rad, width of an angle bin; bins start at 0 (object +x axis)
float32[] distance_edges_m         # n_dist + 1 edges, metres
uint32 n_angle
uint32 n_dist
float32[] p                        # P(correct recognition), row-major [angle][distance]
