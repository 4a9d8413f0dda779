# The chosen plan with precomputed alternates after every outcome.
Header header
float64 expected_utility
bool optimal                       # exact optimum (false: anytime search stopped early)
float64 utility_bound              # upper bound on the optimum when not optimal
uint32[] chosen_viewpoints         # viewpoint ids along the all-success path
int32 root
PlanNode[] nodes
float32 planning_ms
