"""Composite VOP (001 eq. 5) against a grid computed by hand."""
import numpy as np
import pytest

from sos_py.vop.cvop import Blob, GridSpec, OccupancyGrid, QueryBelief, cvop, rotated_vop_on_grid
from sos_py.vop.vop import Vop, VopError

EDGES = [0.75, 1.2, 1.5]
# 90-degree bins (0-90, 90-180, 180-270, 270-360), rings [0.75, 1.2) and [1.2, 1.5)
VA = Vop("a", 90.0, EDGES, [[0.9, 0.6], [0.3, 0.1], [0.3, 0.1], [0.3, 0.1]])
VB = Vop("b", 90.0, EDGES, [[0.8, 0.5], [0.8, 0.5], [0.2, 0.1], [0.2, 0.1]])
# 7x7 cells of 0.5 m, centres at -1.5 .. 1.5, object at the centre cell
SPEC = GridSpec(0.5, 7, 7, -1.75, -1.75)


def _blob():
    return Blob(7, 0.0, 0.0, [QueryBelief("a", 0.5, 95.0), QueryBelief("b", 1.0, 185.0)])


# (dx, dy) -> CVOP, worked out by hand: bearing phi of the cell, object-frame angles
# phi-95 (a) and phi-185 (b), then min(0.5 * Va, 1.0 * Vb)
HAND = {
    (1, 0): 0.15,      # phi 0: a 265 -> 0.3*.5 ; b 175 -> .8
    (-1, 0): 0.2,      # phi 180: a 85 -> .9*.5=.45 ; b 355 -> .2
    (0, 1): 0.15,      # phi 90: a 355 -> .15 ; b 265 -> .2
    (0, -1): 0.15,     # phi 270: a 175 -> .15 ; b 85 -> .8
    (1, 0.5): 0.15,    # phi 26.6: a 291.6 -> .15 ; b 201.6 -> .2
    (1, -0.5): 0.15,   # phi 333.4: a 238.4 ; b 148.4 -> .8
    (-1, 0.5): 0.2,    # phi 153.4: a 58.4 -> .45 ; b 328.4 -> .2
    (-1, -0.5): 0.15,  # phi 206.6: a 111.6 -> .15 ; b 21.6 -> .8
    (0.5, 1): 0.15,    # phi 63.4: a 328.4 ; b 238.4 -> .2
    (-0.5, 1): 0.2,    # phi 116.6: a 21.6 -> .45 ; b 291.6 -> .2
    (0.5, -1): 0.15,   # phi 296.6: a 201.6 ; b 111.6
    (-0.5, -1): 0.15,  # phi 243.4: a 148.4 ; b 58.4
    (1, 1): 0.05,      # d 1.41 (ring 1), phi 45: a 310 -> .1*.5 ; b 220 -> .1
    (-1, 1): 0.1,      # phi 135: a 40 -> .6*.5=.3 ; b 310 -> .1
    (1, -1): 0.05,     # phi 315: a 220 -> .05 ; b 130 -> .5
    (-1, -1): 0.05,    # phi 225: a 130 -> .05 ; b 40 -> .5
}


def _expected(occ=None):
    want = np.zeros((7, 7))
    for (dx, dy), v in HAND.items():
        row, col = int(round(dy / 0.5)) + 3, int(round(dx / 0.5)) + 3
        want[row, col] = v
    if occ is not None:
        want[occ != 0] = 0.0
    return want


def test_cvop_of_two_rotated_vops_equals_hand_grid():
    got = cvop(_blob(), {"a": VA, "b": VB}, OccupancyGrid.all_free(SPEC))
    np.testing.assert_allclose(got, _expected(), atol=1e-9)


def test_cells_not_free_get_zero():
    occ = np.zeros((7, 7), dtype=np.int8)
    occ[3, 1] = 100   # (-1, 0): would be 0.2
    occ[5, 3] = -1    # (0, 1): unknown
    occ[4, 1] = 50    # (-1, 0.5): partly occupied is not free
    got = cvop(_blob(), {"a": VA, "b": VB}, OccupancyGrid(SPEC, occ.ravel()))
    np.testing.assert_allclose(got, _expected(occ), atol=1e-9)
    assert got[3, 1] == 0 and got[5, 3] == 0 and got[4, 1] == 0


def test_yaw_belief_averages_rotated_vops_and_mode_takes_argmax():
    b = Blob(1, 0.0, 0.0, [QueryBelief("a", 1.0, 95.0, np.array([95.0, 275.0]), np.array([0.75, 0.25]))])
    occ = OccupancyGrid.all_free(SPEC)
    exp = cvop(b, {"a": VA}, occ, pose_mode="expected")
    r95 = rotated_vop_on_grid(VA, SPEC, 0, 0, [95.0])
    r275 = rotated_vop_on_grid(VA, SPEC, 0, 0, [275.0])
    np.testing.assert_allclose(exp, 0.75 * r95 + 0.25 * r275)
    np.testing.assert_allclose(cvop(b, {"a": VA}, occ, pose_mode="mode"), r95)


def test_grid_geometry_and_bad_input():
    X, Y = SPEC.cell_centres()
    assert X[0, 0] == pytest.approx(-1.5) and Y[6, 0] == pytest.approx(1.5)
    r, c = SPEC.world_to_cell(1.49, -1.49)
    assert (int(r), int(c)) == (0, 6)
    with pytest.raises(VopError, match="no VOP for query class 'zz'"):
        cvop(Blob(1, 0, 0, [QueryBelief("zz", 0.9)]), {"a": VA}, OccupancyGrid.all_free(SPEC))
    with pytest.raises(VopError, match="cells"):
        OccupancyGrid(SPEC, np.zeros(10))


def test_position_uncertainty_gives_the_expected_vop_over_where_the_object_may_be():
    from sos_py.vop.cvop import query_potentials
    from sos_py.vop.vop import uniform_vop
    spec = GridSpec(0.05, 121, 121, -3.025, -3.025)
    v = uniform_vop("u", 0.9, edges_m=(0.75, 1.0, 1.5, 2.0))
    sharp = query_potentials(Blob(1, 0.0, 0.0, [QueryBelief("u", 1.0, 0.0)]), {"u": v}, spec)["u"]
    fuzzy = query_potentials(Blob(1, 0.0, 0.0, [QueryBelief("u", 1.0, 0.0)], sigma_m=0.15), {"u": v}, spec)["u"]
    X, Y = spec.cell_centres()
    d = np.hypot(X, Y)
    # the mass is kept (a convolution), the edges of the ring are smeared
    assert fuzzy.sum() == pytest.approx(sharp.sum(), rel=1e-3)
    ring = (d > 0.76) & (d < 0.8)
    mid = (d > 1.3) & (d < 1.45)
    assert sharp[ring].mean() == pytest.approx(0.9) and fuzzy[ring].mean() < 0.6
    # in the middle of the ring the Gaussian sees (almost) only ring
    assert fuzzy[mid].mean() == pytest.approx(0.9, abs=0.02)
    # by hand at one cell: the Gaussian-weighted mean of the sharp map around it
    r, c = 60, 60 + 16                                  # 0.8 m east of the object
    k = np.exp(-0.5 * (((X - X[r, c]) ** 2 + (Y - Y[r, c]) ** 2) / 0.15 ** 2))
    assert fuzzy[r, c] == pytest.approx(float((k * sharp).sum() / k.sum()), abs=0.01)
    # the params' floor applies when the blob says less
    floor = query_potentials(Blob(1, 0.0, 0.0, [QueryBelief("u", 1.0, 0.0)]), {"u": v}, spec,
                             position_sigma_m=0.15)["u"]
    np.testing.assert_allclose(floor, fuzzy)


def test_a_blob_without_a_position_uncertainty_estimate_gets_the_floor():
    from sos_py.vop.cvop import query_potentials
    from sos_py.vop.vop import uniform_vop
    spec = GridSpec(0.05, 61, 61, -1.525, -1.525)
    v = uniform_vop("u", 0.9, edges_m=(0.75, 1.0, 1.25))
    nan = query_potentials(Blob(1, 0.0, 0.0, [QueryBelief("u", 1.0, 0.0)], sigma_m=float("nan")), {"u": v}, spec,
                           position_sigma_m=0.1)["u"]
    ok = query_potentials(Blob(1, 0.0, 0.0, [QueryBelief("u", 1.0, 0.0)]), {"u": v}, spec, position_sigma_m=0.1)["u"]
    assert np.isfinite(nan).all()
    np.testing.assert_allclose(nan, ok)
