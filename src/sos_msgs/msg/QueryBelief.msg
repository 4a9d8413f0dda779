# Belief that one tracked blob is one queried object (papers 001 III-C eq. 1-4, 000 3.6).
string query
float64 ep                         # existential probability P(E | I_1..I_n)
bool has_yaw                       # a pose belief exists (views scored this query well enough)
float64[] yaw_bins                 # rad, the model's dictionary orientations, map frame
float64[] yaw_belief               # pose belief over yaw_bins, sums to 1
float64 yaw                        # rad, most likely yaw in the map frame
