# Decision-analysis graph planner (sos_py.plan; papers 001 III-F eq. 7-12, 000 3.7).
# Loaded by the planner node (private parameters ~planner/...) and ./sos bench planner.
# Made from sos_py/plan/model.py CONFIG_SPEC by ./sos params --write: edit the spec, not this file.
planner:
  penalty_gain: 3.0         # k: gain on the length of a control that led to a failure (eq. 10); > 1 so a
                            #   failed visit costs more than a successful one [1, 100]
  penalty_growth: 1.0       # k_i = k * growth^(i-1) for the i-th failure on a path (1 = the same k for every
                            #   failure) [1, 10]
  horizon: 4                # most chance nodes (visits) along any branch of the plan; leaves at the horizon
                            #   get the reward of their path so far (the paper's R3) [1, 100]
  budget_m: 0.0             # m, most path length a plan may use (0 = no limit); a branch ends when no
                            #   viewpoint is within the budget [0, 1e+06]
  min_control_length_m: 0.05 # m, floor on every control length so a viewpoint at the robot's position does
                             #   not give an infinite reward [0.001, 10]
  exact_node_limit: 20000   # decision nodes the exact branch-and-bound may expand before it turns anytime
                            #   (best plan so far + an optimality bound) [1, 10000000]
  time_limit_s: 0.8         # s, wall time after which the search turns anytime (60 % for the full horizon,
                            #   the rest for the bound from shorter horizons) [0.001, 600]
  max_outcomes: 16          # most outcomes of one chance node; a viewpoint serving more objects keeps the
                            #   ones it recognises best [2, 256]
