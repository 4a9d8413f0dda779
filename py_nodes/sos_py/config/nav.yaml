# Navigation and exploration parameters (sos_py.nav). Loaded by launch/navigation.launch into
# the navigator's private namespace and read by ./sos bench mapping. The robot radius and speed
# limits come from catkin_ws_config/robot.yaml unless set here.
navigation:
  replan_period: 2.0        # s, replan on a new grid at least this often (0.5..10)
  timeout: 120.0            # s, per goal; then the goal aborts with TIMEOUT
  stuck_time: 10.0          # s, no progress for this long -> STUCK
  stuck_distance: 0.05      # m, displacement that counts as progress
  stuck_yaw: 0.3            # rad, rotation that counts as progress
  max_plan_failures: 3      # consecutive failed replans before NO_PATH
  detour_factor: 2.0        # NO_PATH after driving more than this x the goal's straight distance ...
  detour_m: 3.0             # ... plus this (a goal behind an unmapped wall looks reachable); 0 factor: off
  plan:
    safety_margin: 0.05     # m, added to robot.base_radius: untraversable closer than that (0..0.2)
    inflation_radius: 0.55  # m, paths pay extra cost closer than this to obstacles
    unknown_cost: 2.0       # cost factor of unknown cells (1 = as free, >= 1)
    clearance_weight: 4.0   # extra cost at the edge of the untraversable zone
    goal_shift: 0.1         # m, a goal just inside the untraversable zone moves to the nearest free cell clear of it this close (0: refuse)
  follow:
    lookahead: 0.35         # m, pure-pursuit look-ahead (0.1..1.0)
    max_linear: 0.4         # m/s (<= robot.max_linear_speed)
    max_angular: 1.5        # rad/s (<= robot.max_angular_speed)
    max_linear_accel: 0.8   # m/s^2
    max_angular_accel: 4.0  # rad/s^2
    rotate_in_place: 0.7    # rad, heading error above which the base turns on the spot
    goal_tolerance: 0.05    # m, position reached in the map frame (odometry drift adds to it)
    yaw_tolerance: 0.15     # rad, final heading reached (when the goal has an orientation)
    slow_down_distance: 0.5 # m
    k_angular: 2.0          # 1/s
exploration:
  min_size: 8               # cells, smaller frontiers are ignored
  blacklist_radius: 1.0     # m, skip frontier cells this close to a goal already tried
  min_distance: 0.0         # m, skip frontiers closer than this
  view_distance: 1.0        # m, look at a frontier from this far (the camera is blind below ~0.65 m)
