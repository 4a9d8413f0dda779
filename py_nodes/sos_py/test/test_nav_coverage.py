"""Search coverage: what the camera saw from near enough, and frontiers of the unsearched floor."""
import math

import numpy as np

from sos_py.nav.coverage import CoverageParams, SearchCoverage
from sos_py.nav.explore import Explorer
from sos_py.nav.frontier import FrontierParams
from sos_py.nav.grid import FREE, OCCUPIED, UNKNOWN, Grid

RES = 0.05


def room():
    """10 x 6 m room, all mapped free (the Kinect's depth reached every wall), walls around."""
    d = np.full((120, 200), FREE, np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = OCCUPIED
    return Grid(d, RES)


def test_a_view_covers_its_wedge_within_range_only():
    g = room()
    cov = SearchCoverage(CoverageParams(range_m=3.0, min_range_m=0.6, fov_deg=54.0))
    assert cov.add_views(g, [(1.0, 3.0, 0.0)]) == 1
    m = cov.covered(g)

    def c(x, y):
        return m[g.to_cell(x, y)]

    assert c(3.0, 3.0) and c(3.9, 3.0) and c(3.5, 3.9)     # ahead, inside 27 deg, within 3 m
    assert not c(4.5, 3.0)                                  # 3.5 m: mapped free, not searched
    assert c(1.3, 3.0)                      # the blind zone below the camera: seen on the way
    assert not c(2.0, 4.5)                                  # 56 deg off the axis
    assert not c(0.2, 3.0)                                  # behind
    assert 0.0 < cov.fraction(g) < 0.2


def test_line_of_sight_stops_at_obstacles():
    g = room()
    g.data[40:80, 60] = OCCUPIED            # a wall piece at x = 3 m across the view
    cov = SearchCoverage(CoverageParams(range_m=3.0))
    cov.add_views(g, [(1.5, 3.0, 0.0)])
    m = cov.covered(g)
    assert m[g.to_cell(2.5, 3.0)]
    assert m[g.to_cell(3.02, 3.0)]          # the wall itself is seen
    assert not m[g.to_cell(3.5, 3.0)]       # behind it is not


def test_unknown_cells_are_never_covered_and_repeated_views_add_nothing():
    g = room()
    g.data[:, 100:] = UNKNOWN
    cov = SearchCoverage()
    assert cov.add_views(g, [(4.0, 3.0, 0.0), (4.02, 3.0, 0.01), (4.0, 3.0, math.radians(30))]) == 2
    m = cov.covered(g)
    assert m[g.to_cell(4.9, 3.0)] and not m[g.to_cell(5.1, 3.0)]
    assert not (m & (g.data == UNKNOWN)).any()
    assert cov.add_views(g, [(float("nan"), 0.0, 0.0)]) == 0


def test_coverage_survives_a_grid_that_grows():
    g = room()
    cov = SearchCoverage()
    cov.add_views(g, [(2.0, 3.0, 0.0)])
    big = Grid(np.pad(g.data, 20, constant_values=UNKNOWN), RES, -1.0, -1.0)
    a, b = cov.covered(g), cov.covered(big)
    assert a.sum() == b.sum() > 0
    assert b[big.to_cell(4.0, 3.0)] and a[g.to_cell(4.0, 3.0)]


def test_explorer_goes_to_the_floor_not_yet_searched():
    """A fully mapped room has no frontier; with coverage, the unsearched far end is one."""
    g = room()
    cov = SearchCoverage(CoverageParams(range_m=3.0))
    # the robot looked all around from (1.5, 3): the west part is searched, the east is not
    cov.add_views(g, [(1.5, 3.0, math.radians(a)) for a in range(0, 360, 30)])
    goal, _ = Explorer(FrontierParams(min_size=8)).next_goal(g, (1.5, 3.0, 0.0))
    assert goal is None                      # plain frontiers: nothing left to explore
    goal, _ = Explorer(FrontierParams(min_size=8)).next_goal(cov.masked(g), (1.5, 3.0, 0.0))
    assert goal is not None
    assert 3.0 < goal.frontier.centroid[0] < 5.5 and abs(math.cos(goal.yaw)) > 0.5
    masked = cov.masked(g)
    assert (masked.data[cov.covered(g)] != UNKNOWN).all()
    assert (masked.data == OCCUPIED).sum() == (g.data == OCCUPIED).sum()
