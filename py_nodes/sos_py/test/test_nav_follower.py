"""Pure pursuit and the navigation loop on a static grid with a unicycle model (no ROS)."""
import math

import numpy as np
import pytest

from sos_py.nav.follower import FollowerParams, PurePursuit
from sos_py.nav.grid import OCCUPIED, Grid, obstacle_distance
from sos_py.nav.navigator import Navigator, NavigatorParams
from sos_py.nav.planner import NavStatus

RES = 0.05


def unicycle(pose, v, w, dt):
    x, y, th = pose
    return x + v * dt * math.cos(th), y + v * dt * math.sin(th), th + w * dt


def test_pure_pursuit_respects_limits_and_reaches_end():
    p = FollowerParams()
    path = np.stack([np.linspace(0, 3, 61), np.zeros(61)], axis=1)
    f = PurePursuit(path, p, goal_yaw=math.pi / 2)
    pose, dt = (0.0, 0.3, -0.5), 0.05
    prev_v = 0.0
    for _ in range(800):
        v, w, done = f.command(*pose, dt)
        if done:
            break
        assert abs(v) <= p.max_linear + 1e-9 and abs(w) <= p.max_angular + 1e-9
        assert abs(v - prev_v) <= p.max_linear_accel * dt + 1e-9
        prev_v = v
        pose = unicycle(pose, v, w, dt)
    assert done
    assert math.hypot(pose[0] - 3, pose[1]) <= p.goal_tolerance + 0.01
    assert abs((pose[2] - math.pi / 2 + math.pi) % (2 * math.pi) - math.pi) <= p.yaw_tolerance


def test_turns_on_the_spot_when_facing_away():
    f = PurePursuit(np.array([[0.0, 0.0], [2.0, 0.0]]))
    v, w, _ = f.command(0.0, 0.0, math.pi, 0.1)
    assert v == 0.0 and abs(w) > 0


def arena_with_obstacle():
    d = np.zeros((int(6 / RES), int(8 / RES)), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = OCCUPIED
    d[int(1.5 / RES):int(4.5 / RES), int(3.8 / RES):int(4.2 / RES)] = OCCUPIED  # a 0.4 x 3 m box
    return Grid(d, RES)


def run(nav, pose, goal, t_max=120.0, dt=0.1, grid_every=None):
    status = nav.start(goal[:2], goal[2] if len(goal) > 2 else None, pose, 0.0)
    t, traj = 0.0, [pose]
    while status == NavStatus.ACTIVE and t < t_max:
        r = nav.step(pose, t, dt)
        status = r.status
        pose = unicycle(pose, r.v, r.w, dt)
        traj.append(pose)
        t += dt
        if grid_every and int(t / dt) % grid_every == 0:
            nav.set_grid(nav.grid)
    return status, np.array(traj), t


def test_navigator_reaches_goal_5m_away_around_obstacle_without_touching():
    g = arena_with_obstacle()
    nav = Navigator()
    nav.set_grid(g)
    start, goal = (1.5, 3.0, 0.0), (6.5, 3.0)
    status, traj, t = run(nav, start, goal, grid_every=10)
    assert status == NavStatus.SUCCEEDED, nav.message
    assert math.hypot(traj[-1, 0] - goal[0], traj[-1, 1] - goal[1]) < 0.15
    dist = obstacle_distance(g)
    clearance = min(dist[g.to_cell(x, y)] for x, y, _ in traj)
    assert clearance > NavigatorParams().plan.robot_radius  # the base never touches
    assert nav.replans >= 1


def test_navigator_failure_results():
    g = arena_with_obstacle()
    nav = Navigator()
    assert nav.start((6.5, 3.0), None, (1.5, 3.0, 0.0), 0.0) == NavStatus.NO_MAP
    nav.set_grid(g)
    assert nav.start((4.0, 3.0), None, (1.5, 3.0, 0.0), 0.0) == NavStatus.GOAL_IN_OBSTACLE
    assert "obstacle" in nav.message
    assert nav.start((30.0, 3.0), None, (1.5, 3.0, 0.0), 0.0) == NavStatus.GOAL_OUTSIDE_MAP
    # a robot that does not move gets STUCK, a slow one TIMEOUT
    p = NavigatorParams(stuck_time=3.0)
    nav = Navigator(p)
    nav.set_grid(g)
    assert nav.start((6.5, 3.0), None, (1.5, 3.0, 0.0), 0.0) == NavStatus.ACTIVE
    for k in range(50):
        r = nav.step((1.5, 3.0, 0.0), k * 0.1, 0.1)
    assert r.status == NavStatus.STUCK and r.v == 0.0
    nav = Navigator(NavigatorParams(timeout=2.0))
    nav.set_grid(g)
    status, _, _ = run(nav, (1.5, 3.0, 0.0), (6.5, 3.0), t_max=10.0)
    assert status == NavStatus.TIMEOUT


def test_new_obstacle_on_path_triggers_replan_or_failure():
    g = arena_with_obstacle()
    nav = Navigator()
    nav.set_grid(g)
    pose = (1.5, 1.0, 0.0)
    assert nav.start((6.5, 1.0), None, pose, 0.0) == NavStatus.ACTIVE
    old = nav.plan.path.copy()
    g2 = Grid(g.data.copy(), RES)
    g2.data[1:int(1.5 / RES), int(3.8 / RES):int(4.2 / RES)] = OCCUPIED  # close the lower gap
    nav.set_grid(g2)
    nav.step(pose, 0.1, 0.1)
    assert nav.replans == 1
    assert nav.plan.path[:, 1].max() > 4.5 > old[:, 1].max()


def test_params_from_yaml_dicts():
    p = NavigatorParams.from_dict({"timeout": 30, "plan": {"safety_margin": 0.1}},
                                  {"base_radius": 0.2, "max_linear_speed": 0.3,
                                   "max_angular_speed": 3.0})
    assert p.timeout == 30.0 and p.plan.robot_radius == 0.2 and p.follow.max_linear == 0.3
    assert p.plan.lethal_radius == pytest.approx(0.3)
    with pytest.raises(ValueError, match="plan/saftey"):
        NavigatorParams.from_dict({"plan": {"saftey": 1}})
    with pytest.raises(ValueError, match="unknown"):
        NavigatorParams.from_dict({"timout": 1})
