"""The navigator's own limits, on a synthetic grid with an ideal base (no simulator)."""
import math

import numpy as np

from sos_py.nav.grid import Grid
from sos_py.nav.navigator import Navigator, NavigatorParams
from sos_py.nav.planner import NavStatus


def drive(nav, goal, pose=(0.0, 0.0, 0.0), dt=0.1, steps=2000):
    assert nav.start(goal, None, pose, 0.0) == NavStatus.ACTIVE
    x, y, th = pose
    for k in range(steps):
        r = nav.step((x, y, th), k * dt, dt)
        if r.status != NavStatus.ACTIVE:
            return r, nav.travelled
        x, y, th = x + r.v * dt * math.cos(th), y + r.v * dt * math.sin(th), th + r.w * dt
    raise AssertionError("still active")


def free_grid():
    return Grid(np.zeros((80, 120), np.int8), 0.05, -1.0, -2.0)   # 6 x 4 m, all free


def test_goal_reached_within_the_detour_allowance():
    nav = Navigator()
    nav.set_grid(free_grid())
    r, travelled = drive(nav, (3.0, 0.0))
    assert r.status == NavStatus.SUCCEEDED
    assert travelled < 3.2


def test_gives_up_after_a_detour_longer_than_allowed():
    # a goal behind an unmapped wall looks reachable: past factor x distance + m of driving
    # the navigator answers NO_PATH instead of wandering along the wall
    nav = Navigator(NavigatorParams(detour_factor=0.5, detour_m=0.0))
    nav.set_grid(free_grid())
    r, travelled = drive(nav, (3.0, 0.0))
    assert r.status == NavStatus.NO_PATH and "no way found" in r.message
    assert 1.5 <= travelled < 1.7
