"""Frontier detection, clustering and the closest reachable frontier."""
import numpy as np

from sos_py.nav.frontier import FrontierParams, closest_frontier, find_frontiers, frontier_mask
from sos_py.nav.grid import FREE, OCCUPIED, UNKNOWN, Grid

RES = 0.05


def partly_seen():
    """8 x 6 m unknown room; a seen free rectangle around the robot with two open sides."""
    d = np.full((120, 160), UNKNOWN, np.int8)
    d[40:80, 20:60] = FREE        # x 1..3, y 2..4 seen
    d[40:80, 60] = OCCUPIED        # right side walled: no frontier there
    d[58:62, 100:140] = FREE       # a far seen corridor piece (x 5..7), not connected
    return Grid(d, RES)


def test_frontier_cells_are_free_next_to_unknown():
    g = partly_seen()
    m = frontier_mask(g)
    assert m[40, 30] and m[79, 30] and m[50, 20]
    assert not m[60, 40]           # interior
    assert not m[60, 59]           # beside the wall, not unknown
    assert np.all(g.data[m] == FREE)


def test_clusters_and_min_size():
    g = partly_seen()
    fs = find_frontiers(g, min_size=8)
    assert len(fs) == 2            # the U around the seen rectangle, the far corridor piece
    assert len(find_frontiers(g, min_size=100)) == 1
    assert len(find_frontiers(g, min_size=10_000)) == 0


def test_closest_reachable_and_blacklist():
    g = partly_seen()
    best, fs = closest_frontier(g, (2.0, 3.0), FrontierParams(min_size=8))
    assert best is not None
    # the unconnected corridor is unreachable through free cells: never chosen
    assert best.goal[0] < 3.1
    assert np.isfinite(best.distance) and best.distance < 2.5
    far = [f for f in fs if f.centroid[0] > 4]
    assert far and not np.isfinite(far[0].distance)
    black = FrontierParams(min_size=8, blacklist=[tuple(best.goal)], blacklist_radius=10.0)
    none, _ = closest_frontier(g, (2.0, 3.0), black)
    assert none is None


def test_fully_known_grid_has_no_frontier():
    d = np.zeros((40, 40), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = OCCUPIED
    best, fs = closest_frontier(Grid(d, RES), (1.0, 1.0))
    assert best is None and fs == []


def test_explorer_view_pose_faces_frontier_from_before_it_and_blacklists():
    from sos_py.nav.explore import Explorer
    d = np.full((120, 160), UNKNOWN, np.int8)
    d[:, :] = UNKNOWN
    d[40:80, 20:100] = FREE                    # seen: x 1..5, y 2..4; unknown beyond x = 5
    d[40:80, 20] = OCCUPIED
    d[40, 20:100] = OCCUPIED
    d[79, 20:100] = OCCUPIED
    g = Grid(d, RES)
    ex = Explorer(FrontierParams(min_size=8), view_distance=1.0)
    goal, _ = ex.next_goal(g, (1.5, 3.0, 0.0))
    assert goal is not None
    fx, fy = goal.frontier.goal
    assert fx > 4.9                             # the frontier is the x = 5 edge
    assert 0.5 < np.hypot(fx - goal.x, fy - goal.y) < 1.4   # viewed from before it
    assert abs(np.arctan2(fy - goal.y, fx - goal.x) - goal.yaw) < 1e-6
    assert len(ex.params.blacklist) == 1
    again, _ = ex.next_goal(g, (goal.x, goal.y, goal.yaw))
    assert again is None                        # the only frontier was tried: done


def test_explorer_marks_visited_footprints_free():
    from sos_py.nav.explore import Explorer
    g = Grid(np.full((40, 40), UNKNOWN, np.int8), RES)
    ex = Explorer()
    ex.mark_visited(0.5, 0.5)
    ex.mark_visited(0.52, 0.5)                  # too close to the last: not stored
    ex.mark_visited(1.5, 1.5)
    assert len(ex.visited) == 2
    p = ex.prepare(g, (1.0, 1.0, 0.0))
    assert p.data[g.to_cell(0.5, 0.5)] == FREE and p.data[g.to_cell(1.0, 1.0)] == FREE
    assert p.data[g.to_cell(1.9, 0.1)] == UNKNOWN
