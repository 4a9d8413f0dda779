Header header
uint32 object_id                   # FloorObject.id
geometry_msgs/PoseWithCovariance pose
uint32 n_views
QueryBelief[] beliefs              # one per query
bool candidate                     # some query's EP is above the threshold (in S_q^v)
