# Decision-analysis graph planner (sos_py.plan; papers 001 III-F eq. 7-12, 000 3.7).
# Loaded by sos_py.plan.model.load_config(), the planner node (private parameters ~planner/...)
# and ./sos bench planner. Units, defaults and ranges are given for every value.
planner:
  # k: gain on the length of a control that led to a failure (eq. 10). Default 3.0, range
  # [1, 100]; > 1 so that a failed visit costs more than a successful one.
  penalty_gain: 3.0
  # k_i = penalty_gain * penalty_growth^(i-1) for the i-th failure on a path (eq. 10's k_1, k_2).
  # Default 1.0 (the same k for every failure), range [1, 10].
  penalty_growth: 1.0
  # Most visits (chance nodes) along any branch of the plan; a branch at the horizon ends with
  # the reward of its path so far (the paper's R3), and the executive replans there.
  # Default 4, range [1, 100]. Exact planning time grows about x4-x6 per extra visit.
  horizon: 4
  # m, most path length a plan may drive; a branch ends when no viewpoint is within it.
  # Default 0.0 = no limit, range [0, 1e6].
  budget_m: 0.0
  # m, floor on every control length (a viewpoint under the robot would give R = inf).
  # Default 0.05, range [0.001, 10].
  min_control_length_m: 0.05
  # Decision nodes the exact branch-and-bound may expand before it turns anytime (best plan so
  # far + an upper bound on the optimum). Default 20000, range [1, 1e7].
  exact_node_limit: 20000
  # s, wall time after which the search turns anytime (60 % for the full horizon, the rest for
  # the bound from shorter horizons). Default 0.8, range [0.001, 600].
  time_limit_s: 0.8
  # Most outcomes of one chance node; a viewpoint that serves more objects keeps those it
  # recognises best. Default 16, range [2, 256].
  max_outcomes: 16
