# Navigation and exploration parameters (sos_py.nav). Loaded by launch/navigation.launch into
# the navigator's private namespace and read by ./sos bench mapping. The robot radius and speed
# limits come from catkin_ws_config/robot.yaml unless set here.
# Made from sos_py/nav/{navigator,planner,follower,frontier,explore}.py specs by ./sos params --write.
navigation:
  replan_period: 2.0        # s, replan on a new grid at least this often, even if the path is clear [0.5, 10]
  timeout: 120.0            # s, per goal; then the goal aborts with TIMEOUT
  stuck_time: 10.0          # s, no progress for this long while active -> STUCK
  stuck_distance: 0.05      # m, displacement that counts as progress
  stuck_yaw: 0.3            # rad, rotation that counts as progress
  max_plan_failures: 3      # consecutive failed replans (on new grids) before NO_PATH
  detour_factor: 2.0        # NO_PATH after driving more than this x the goal's straight distance ...
  detour_m: 3.0             # m, ... plus this (a goal behind an unmapped wall looks reachable); 0 factor: off
  plan:
    safety_margin: 0.05     # m, added to robot.base_radius: cells closer are untraversable [0, 0.2]
    inflation_radius: 0.55  # m, paths pay extra cost closer than this to obstacles
    unknown_cost: 2.0       # cost factor of unknown cells (1 = as free) (>= 1)
    clearance_weight: 4.0   # extra cost at the edge of the untraversable zone
    goal_shift: 0.1         # m, a goal just inside the untraversable zone moves to the nearest free cell
                            #   clear of it this close, like move_base's default_tolerance (0: refuse)
  follow:
    lookahead: 0.35         # m, pure-pursuit look-ahead distance [0.1, 1]
    max_linear: 0.4         # m/s, top speed
                            #   (<= robot.max_linear_speed; below the Kobuki's 0.7 for a camera that must see)
    max_angular: 1.5        # rad/s, top turn rate (<= robot.max_angular_speed)
    max_linear_accel: 0.8   # m/s^2, most linear acceleration
    max_angular_accel: 4.0  # rad/s^2, most angular acceleration
    rotate_in_place: 0.7    # rad, heading error above which the base turns on the spot
    goal_tolerance: 0.05    # m, position reached in the map frame (odometry drift adds to it)
    yaw_tolerance: 0.15     # rad, final heading reached (when the goal has an orientation)
    slow_down_distance: 0.5 # m, start braking this far from the goal
    k_angular: 2.0          # 1/s, heading gain when turning on the spot
exploration:
  min_size: 8               # cells, smaller frontiers are ignored (noise) (>= 1)
  blacklist_radius: 1.0     # m, skip frontier cells this close to a goal already tried
                            #   (about what the camera sees of a frontier from view_distance)
  min_distance: 0.0         # m, skip frontiers closer than this
  view_distance: 1.0        # m, look at a frontier from this far (the camera is blind below ~0.65 m) [0, 5]
