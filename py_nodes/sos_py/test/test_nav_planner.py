"""Grid, inflation, global path and path length (sos_py.nav) on small synthetic grids."""
import math

import numpy as np
import pytest

from sos_py.nav.grid import FREE, OCCUPIED, UNKNOWN, Grid, obstacle_distance, traversal_costs
from sos_py.nav.planner import NavStatus, PlanParams, distance_field, path_length, plan_path

RES = 0.05


def room(w=8.0, h=6.0, wall_x=None):
    """Free room with border walls; optional internal wall at x = wall_x from y = 0 to 4.5."""
    d = np.zeros((int(h / RES), int(w / RES)), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = OCCUPIED
    if wall_x is not None:
        c = int(wall_x / RES)
        d[: int(4.5 / RES), c:c + 2] = OCCUPIED
    return Grid(d, RES)


def test_cells_and_world_round_trip():
    g = Grid(np.zeros((10, 20), np.int8), 0.1, origin_x=-1.0, origin_y=2.0)
    assert g.to_cell(-0.95, 2.05) == (0, 0)
    assert g.to_cell(0.95, 2.95) == (9, 19)
    np.testing.assert_allclose(g.to_world([(9, 19)])[0], [0.95, 2.95])
    assert not g.inside(g.to_cell(1.05, 2.5))
    with pytest.raises(ValueError, match="expected"):
        Grid.from_flat([0] * 5, 2, 3, 0.1, 0, 0)


def test_inflation_blocks_within_robot_radius_only():
    g = room()
    dist = obstacle_distance(g)
    costs = traversal_costs(g, 0.227, 0.55, dist=dist)
    assert np.all(np.isinf(costs[dist <= 0.227]))
    assert np.all(np.isfinite(costs[dist > 0.227]))
    # open space costs 1, the band near walls more
    assert costs[60, 80] == 1.0
    assert costs[int(0.3 / RES), 80] > 1.0


def test_path_goes_around_wall_and_keeps_clear():
    g = room(wall_x=4.0)
    p = plan_path(g, (1.0, 1.0), (7.0, 1.0), PlanParams())
    assert p.ok, p.message
    # must pass the gap above y = 4.5: path longer than the straight 6 m
    assert p.length > 2 * 3.5
    assert p.path[:, 1].max() > 4.5
    dist = obstacle_distance(g)
    rc = [g.to_cell(x, y) for x, y in p.path]
    assert min(dist[r, c] for r, c in rc) > PlanParams().lethal_radius
    np.testing.assert_allclose(p.path[0], [1.0, 1.0])
    np.testing.assert_allclose(p.path[-1], [7.0, 1.0])


def test_goal_just_inside_the_lethal_zone_moves_beside_it():
    g = room(wall_x=4.0)
    lethal = PlanParams().lethal_radius
    wall = obstacle_distance(g)
    goal = (3.86, 1.0)                       # 0.15 m from the wall: inside the lethal zone
    assert wall[g.to_cell(*goal)] <= lethal
    p = plan_path(g, (1.0, 1.0), goal)
    assert p.ok, p.message
    end = p.path[-1]
    assert 0 < math.hypot(end[0] - goal[0], end[1] - goal[1]) <= PlanParams().goal_shift + 1e-9
    assert wall[g.to_cell(*end)] > lethal and "moved" in p.message
    assert plan_path(g, (1.0, 1.0), goal, PlanParams(goal_shift=0.0)).status == NavStatus.GOAL_IN_OBSTACLE
    # a thin outer wall with unseen space behind it: the goal by the wall stays in the room
    # (it once moved through the wall, and the navigator drove 15 m looking for a way out)
    d = g.data.copy()
    d[:, 130:] = -1                          # beyond x = 6.5 m: never seen
    d[:100, 128] = OCCUPIED                  # a one-cell wall at x = 6.4 m, open above y = 5 m
    open_room = Grid(d, RES)
    goal = (6.56, 1.0)                       # 0.15 m behind it, in the unseen space
    p = plan_path(open_room, (1.0, 1.0), goal)
    assert p.status == NavStatus.GOAL_IN_OBSTACLE, p.message


def test_failure_codes():
    g = room(wall_x=4.0)
    assert plan_path(g, (1, 1), (4.03, 1.0)).status == NavStatus.GOAL_IN_OBSTACLE
    assert plan_path(g, (1, 1), (4.15, 1.0)).status == NavStatus.GOAL_IN_OBSTACLE  # within radius
    assert plan_path(g, (1, 1), (20.0, 1.0)).status == NavStatus.GOAL_OUTSIDE_MAP
    assert plan_path(g, (-3, 1), (2.0, 1.0)).status == NavStatus.START_OUTSIDE_MAP
    assert plan_path(g, (1, 1), (math.nan, 1.0)).status == NavStatus.INVALID_GOAL
    closed = room(wall_x=4.0)
    closed.data[:, int(4.0 / RES):int(4.0 / RES) + 2] = OCCUPIED
    r = plan_path(closed, (1, 1), (7.0, 1.0))
    assert r.status == NavStatus.NO_PATH and "no collision-free path" in r.message


def test_start_inside_inflation_can_escape():
    g = room()
    p = plan_path(g, (0.15, 3.0), (4.0, 3.0))  # 0.1 m from the wall: lethal zone
    assert p.ok, p.message


def test_unknown_is_passable_but_dearer():
    g = room()
    g.data[1:-1, 60:100] = UNKNOWN
    p = plan_path(g, (1.0, 3.0), (7.0, 3.0))
    assert p.ok
    g2 = room()
    p2 = plan_path(g2, (1.0, 3.0), (7.0, 3.0))
    assert p.length == pytest.approx(p2.length, abs=0.1)
    assert path_length(g, (1.0, 3.0), (7.0, 3.0), allow_unknown=False) == math.inf


def test_path_length_matches_geometry():
    g = room()
    assert path_length(g, (1.0, 3.0), (5.0, 3.0)) == pytest.approx(4.0, abs=0.06)
    diag = path_length(g, (1.0, 1.0), (4.0, 4.0))
    assert diag == pytest.approx(3 * math.sqrt(2), abs=0.06)
    assert path_length(g, (1.0, 1.0), (40.0, 4.0)) == math.inf
    field = distance_field(g, (1.0, 3.0))
    assert field[g.to_cell(5.0, 3.0)] == pytest.approx(4.0, abs=0.06)
    assert np.isinf(field[0, 0])
    assert FREE == 0


def test_goal_inside_unseen_box_is_in_obstacle():
    g = room()
    g.data[40:80, 60:100] = OCCUPIED       # outline of a 2 x 2 m box ...
    g.data[42:78, 62:98] = UNKNOWN          # ... whose inside the camera never saw
    r = plan_path(g, (1.0, 1.0), (4.0, 3.0))
    assert r.status == NavStatus.GOAL_IN_OBSTACLE and "enclosed" in r.message
    g.data[50:70, 70:90] = FREE             # seen free space walled in: a closed room, NO_PATH
    assert plan_path(g, (1.0, 1.0), (4.0, 3.0)).status == NavStatus.NO_PATH


def test_known_window_keeps_seen_part_start_goal_and_margin():
    from sos_py.nav.grid import known_window
    d = np.full((200, 200), UNKNOWN, np.int8)   # 10 x 10 m from (-5, -5)
    d[100:110, 100:120] = FREE                  # seen: x 0..1, y 0..0.5
    g = Grid(d, RES, -5.0, -5.0)
    w = known_window(g, [(0.1, 0.1), (3.0, 0.2)], margin=0.5)
    assert w.origin_x == pytest.approx(-0.5) and w.origin_y == pytest.approx(-0.5)
    assert w.origin_x + w.shape[1] * RES == pytest.approx(3.55)
    assert (w.data == FREE).sum() == 200
    assert plan_path(w, (0.1, 0.1), (3.0, 0.2)).ok
