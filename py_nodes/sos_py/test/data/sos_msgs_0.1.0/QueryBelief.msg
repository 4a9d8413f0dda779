# Belief that one tracked blob is one queried object (papers 001 III-C eq. 1-4, 000 3.6).
string query
float32 ep                         # existential probability P(E | I_1..I_n)
float32[] yaw_bins_deg             # dictionary orientations of the object's model
float32[] yaw_belief               # pose belief over yaw_bins_deg, sums to 1
float32 yaw_deg                    # most likely yaw in the map frame
