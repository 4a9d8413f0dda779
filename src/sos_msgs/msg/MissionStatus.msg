Header header
string phase                       # detect, guess, plan, navigate, approach, recognize, explore, done
string strategy
string[] queries
FoundObject[] found
uint32 n_candidates
float32 distance_m
float32 elapsed_s
float32 budget_s
string message
string data_json                   # the event's data as JSON (./sos demo's report.json events)
