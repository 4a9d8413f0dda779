string query
uint32 object_id
geometry_msgs/PointStamped position
float32 confidence
