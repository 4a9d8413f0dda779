# The search mission (sos_py.mission): executive node (private ~ parameters), ./sos demo and
# ./sos bench mission read the same values. Papers: 002 sec. III, 000 sec. 3.2 / 4.4, 001 sec. III-A.
mission:
  strategy: full            # greedy | gmm | gmm_vop | multiview | full | pomdp | oracle
  budget_m: 60.0            # m, most path length of a mission (0 = no limit)
  budget_s: 900.0           # s, most (simulated) time of a mission (> 0)
  ct_points: 400            # C_t: depth points on a blob to recognise it directly (002 III step 2)
  direct_min_m: 0.7         # m, no direct look closer than this (camera blind zone)
  direct_min_points: 450    # points a direct look needs to claim; fewer: a candidate to confirm
  claim_min_points: 100     # points a look from a viewpoint needs to claim; fewer: a candidate
  sparse_claim_probability: 0.95 # a look with fewer points claims only this sure; below: a candidate
  sparse_rule_out_probability: 0.9 # a look with fewer points rules the queries out only this sure
  hint_probability: 0.2     # a direct look giving a query this much makes the blob a candidate for it
  sweep_ep: 0.1             # last pass: EP of objects never seen up close, once nothing is left (0: none)
  ep_threshold: 0.2         # (0,1), EP below which a blob is no candidate for a query (001 III-A: 0.45)
  fallback_ep_threshold: 0.05 # EP threshold once nothing is left and the map is explored (0: give up)
  accept_probability: 0.6   # [0,1], recognizer probability needed to claim a find
  direct_failure_rb: 0.3    # [0,1), recognition rate assumed for a direct look, for the failure update
  view_distance_m: 1.0      # m, distance of simple (greedy, gmm) viewpoints
  frames: 4                 # frames registered along an approach (001 Fig. 7)
  multiview_views: 2        # viewpoints per candidate for 'multiview'
  step_m: 1.5               # m, finite step towards unresolved blobs (002 III step 5)
  unresolved_views: 3       # a blob seen fewer times from far is unresolved
  structure_min_m: 0.6      # m, occupied run this long is a wall/furniture: blobs on it are no candidates
  structure_margin_m: 0.1   # m, how close to structure a blob lies on it
  frontier_min_cells: 20    # cells, shorter frontiers (depth shadows of small objects) are not explored
  coverage_range_m: 4.0     # m, floor counts as searched once seen from this near (0 = map frontiers only)
  look_around: true         # six headings at the start, a short drive along each: far detection all around
  look_around_step_m: 0.15  # m, drive per heading (the floor segmenter needs parallax)
  blind_retries: 2          # looks again after a look the camera could not make (all NaN facing a wall, no cloud)
  blind_backoff_m: 0.4      # m, backing off from the object before each of those looks
  max_recognizer_failures: 3 # recognizer errors in a row (no model, no cloud) that end the mission
  min_blob_views: 1         # views before a blob is trusted as an object
  max_iterations: 200       # decision points per mission (safety net)
  planner_horizon: 6        # most visits along a branch of the decision graph
  planner_penalty_gain: 3.0 # k of eq. 10 (> 1)
  pomdp_simulations: 300    # POUCT simulations per decision
  pomdp_horizon: 4          # POUCT depth
  seed: 0                   # strategy randomness (greedy viewpoints, POUCT)
