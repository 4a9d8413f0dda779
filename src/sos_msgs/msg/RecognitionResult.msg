# Answer of the near recognizer for one object (002 III-C-1, 001 III-E).
# status: what kind of answer it is (also sos::near::toString(NearStatus), sos_py.near.answer)
string STATUS_RECOGNIZED=recognized
string STATUS_NO_OBJECT=no_object
string STATUS_NO_DEPTH=no_depth
string STATUS_COULD_NOT_LOOK=could_not_look
string STATUS_ERROR=error
Header header
uint32 object_id
bool success                       # status == STATUS_RECOGNIZED
# recognized: an object cluster near the target, classified;
# no_object: the place was seen, no small object stands there (n_returns 0: the place is empty);
# no_depth: no frame had enough returns near the target (out of view, beyond range);
# could_not_look: no usable cloud (none yet, empty, all NaN, colourless, no tf, stale);
# error: the recognizer cannot answer (no model, unknown query, bad target or request)
string status
string error                       # one sentence saying why, when not recognized
geometry_msgs/Point position       # object cloud centroid in header.frame_id
string[] classes                   # every class of the model
float32[] probabilities            # SVM probabilities, same order, sum 1 (empty unless recognized)
string best_class                  # the most probable of all classes ("" unless recognized)
float32 confidence                 # its probability
string[] query_classes             # the classes asked about (all when the request named none)
float32[] query_probabilities      # the probabilities renormalised over query_classes
string query_best_class            # the most probable of the queries
float32 query_confidence
uint32 n_points                    # points of the registered object cloud
uint32 n_returns                   # returns above the floor within the ROI, summed over the frames
uint32 n_frames                    # frames registered by ICP
string[] frame_status              # per frame offered: used, no_object_cluster, no_floor,
                                   # too_few_points, no_finite_points, empty
