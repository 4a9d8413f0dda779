# The search mission (sos_py.mission): executive node (private ~mission/ parameters), ./sos demo and
# ./sos bench mission read the same values. Papers: 002 sec. III, 000 sec. 3.2 / 4.4, 001 sec. III-A.
# Made from sos_py/mission/model.py SPEC by ./sos params --write: edit the SPEC, not this file.
mission:
  strategy: full            # search strategy: greedy, gmm, gmm_vop, multiview, full, pomdp, oracle
  budget_m: 60.0            # m, most path length of a mission (0 = no limit) [0, 10000]
  budget_s: 900.0           # s, most (simulated) time of a mission (must be > 0) [0, 1e+06]
  ct_points: 400            # C_t: depth points on a blob above which it is recognised directly from the
                            #   current cloud (002 III step 2) [1, 1000000]
  direct_min_m: 0.7         # m, no direct look at a blob closer than this (the camera's blind zone) [0, 5]
  direct_min_points: 450    # points a direct look needs to claim a find; fewer make the blob a candidate to
                            #   confirm from a viewpoint [0, 1000000]
  claim_min_points: 100     # points a look from a viewpoint needs to claim a find; fewer make the blob a
                            #   candidate to confirm [0, 1000000]
  sparse_claim_probability: 0.95 # a look from a viewpoint with fewer than direct_min_points points claims a
                                 #   find only at this probability; below, the blob is a candidate to confirm
                                 #   [0, 1]
  sparse_rule_out_probability: 0.9 # a look with fewer than direct_min_points points rules the queries out
                                   #   only at this probability of another class [0, 1]
  hint_probability: 0.2     # a direct look giving a query at least this probability makes the blob a
                            #   candidate for it [0, 1]
  sweep_ep: 0.1             # EP given to objects never seen up close in the last pass, once nothing else is
                            #   left (0 = no last pass) [0, 1]
  ep_threshold: 0.2         # EP below which a blob is not a candidate for a query (001 III-A) [0.01, 0.99]
  fallback_ep_threshold: 0.05 # EP threshold once nothing is left at ep_threshold and the map is explored (0 =
                              #   give up instead) [0, 0.99]
  accept_probability: 0.6   # recognizer probability needed to claim a query found [0, 1]
  direct_failure_rb: 0.3    # assumed recognition rate of a direct (no viewpoint) look, for the belief update
                            #   after it fails [0, 0.99]
  view_distance_m: 1.0      # m, distance of simple (non-VOP) viewpoints from the object [0.5, 3]
  frames: 4                 # frames registered along an approach trajectory (001 Fig. 7) [1, 10]
  multiview_views: 2        # viewpoints visited per candidate by 'multiview' [1, 6]
  step_m: 1.5               # m, finite step towards unresolved blobs when nothing is promising (002 III step
                            #   5) [0.2, 5]
  unresolved_views: 3       # a blob seen fewer times than this from far is unresolved [1, 50]
  structure_min_m: 0.6      # m, a run of occupied map cells this long is a wall or furniture (blobs on it are
                            #   not candidates) [0.1, 10]
  structure_margin_m: 0.1   # m, how close to structure a blob counts as lying on it [0, 1]
  frontier_min_cells: 20    # cells, frontiers shorter than this are not explored (depth shadows of small
                            #   objects) [1, 10000]
  coverage_range_m: 4.0     # m, exploration counts floor as searched once the camera saw it from this near (0
                            #   = plain frontiers of the map) [0, 6]
  look_around: true         # look around at the start (six headings), to detect from far all around
  look_around_step_m: 0.15  # m, drive along each heading of the look-around (parallax) [0.05, 1]
  blind_retries: 2          # looks again after a look the camera could not make (no usable cloud: all NaN
                            #   facing a wall, none, stale), each after backing off (0 = never) [0, 10]
  blind_backoff_m: 0.4      # m, backing off from the object before looking again after such a look [0.05, 2]
  max_recognizer_failures: 3 # recognizer errors in a row (no model, no cloud) that end the mission [1, 1000]
  min_blob_views: 1         # views before a blob is trusted as an object [1, 20]
  max_iterations: 200       # decision points per mission (a safety net) [1, 10000]
  planner_horizon: 6        # most visits along a branch of the decision graph [1, 20]
  planner_penalty_gain: 3.0 # k of eq. 10: cost gain of a control that led to a failure [1, 100]
  pomdp_simulations: 300    # POUCT simulations per decision ('pomdp') [10, 100000]
  pomdp_horizon: 4          # POUCT planning depth ('pomdp') [1, 20]
  seed: 0                   # random seed of the strategy (greedy's random viewpoints, POUCT) [0, 2147483647]
