# Answer of the near recognizer for one object (002 III-C-1, 001 III-E).
Header header
uint32 object_id
bool success                       # false: error says why (no cloud, no cluster, ...)
string error
geometry_msgs/Point position       # cluster centroid in header.frame_id
string[] classes                   # the queries asked about
float32[] probabilities            # SVM class probabilities, same order
string best_class
float32 confidence
uint32 n_points
uint32 n_frames                    # frames registered by ICP
