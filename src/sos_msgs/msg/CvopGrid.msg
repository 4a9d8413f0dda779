# Composite VOP of one blob laid on the map (001 eq. 5); cells not free in the map are 0.
Header header
uint32 object_id
string[] queries
nav_msgs/MapMetaData info
float32[] data                     # potential in [0, 1], row-major like nav_msgs/OccupancyGrid
