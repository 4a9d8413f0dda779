"""Viewpoints, approach trajectories, recognition belief (001 III-D.2-3, eq. 6-7)."""
import math

import numpy as np
import pytest

from sos_py.common.camera import kinect
from sos_py.vop.cvop import Blob, GridSpec, OccupancyGrid, QueryBelief
from sos_py.vop.viewpoints import (ViewChecker, ViewpointParams, chance_success, plan_viewpoints,
                                   recognition_belief)
from sos_py.vop.vop import Vop, VopError

EDGES = 0.75 + 0.25 * np.arange(6)
A = np.radians((np.arange(36) + 0.5) * 10)
RING = 1.0 - 0.15 * np.arange(5)
SLIM = Vop("slim", 10.0, EDGES, np.outer(0.45 + 0.5 * np.abs(np.cos(A)), RING))
ROUND = Vop("round", 10.0, EDGES, np.outer(np.full(36, 0.9), RING))
VOPS = {"slim": SLIM, "round": ROUND}


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def _scene(seed):
    rng = np.random.default_rng(seed)
    spec = GridSpec(0.05, 120, 100, -3.0, -2.5)
    occ = np.zeros(spec.shape, dtype=np.int8)
    for _ in range(6):  # random boxes and unknown patches
        r, c = rng.integers(0, 100), rng.integers(0, 120)
        occ[r:r + rng.integers(2, 15), c:c + rng.integers(2, 15)] = rng.choice([100, -1])
    blobs = [Blob(1, rng.uniform(-1, 1), rng.uniform(-1, 1), [QueryBelief("slim", 0.8, rng.uniform(0, 360)),
                                                               QueryBelief("round", 0.6)]),
             Blob(2, rng.uniform(-1.5, 1.5), rng.uniform(-1, 1), [QueryBelief("slim", 0.9, rng.uniform(0, 360))])]
    for b in blobs:  # the blob itself sits on a free patch
        r, c = spec.world_to_cell(b.x, b.y)
        occ[max(0, r - 4):r + 5, max(0, c - 4):c + 5] = 0
    return spec, OccupancyGrid(spec, occ), blobs


@pytest.mark.parametrize("seed", range(4))
def test_trajectories_stay_in_view_and_on_free_cells(seed):
    spec, occ, blobs = _scene(seed)
    params = ViewpointParams()
    vps, cvops = plan_viewpoints(blobs, VOPS, occ, robot_pose=(-2.8, -2.3, 0.0), params=params)
    assert vps, "no viewpoint found"
    assert set(cvops) == {1, 2}
    hfov = math.radians(kinect().hfov_deg) / 2
    checker = ViewChecker(params)
    by_id = {b.id: b for b in blobs}
    for v in vps:
        assert 0.0 <= v.success_probability <= 1.0 and np.isfinite(v.path_length_m)
        targets = [(by_id[i].x, by_id[i].y) for i in v.object_ids]
        prev = None
        for x, y, h in v.approach:
            r, c = spec.world_to_cell(x, y)
            assert occ.data[r, c] == 0, "trajectory entered a cell that is not free"
            for tx, ty in targets:
                assert abs(_wrap(math.atan2(ty - y, tx - x) - h)) < hfov, "object left the field of view"
            assert checker.in_view((x, y, h), targets)
            if prev is not None:
                pr, pc, ph = prev
                assert max(abs(r - pr), abs(c - pc)) == 1, "not an 8-neighbour step"
                # the camera looks along the step, and the step's start also sees the object
                assert ph == pytest.approx(math.atan2(y - spec.cell_to_world(pr, pc)[1], x - spec.cell_to_world(pr, pc)[0]))
                if len(v.object_ids) == 1:
                    cv = cvops[v.object_ids[0]]
                    assert cv[r, c] >= cv[pr, pc] - params.step_tolerance - 1e-12, \
                        "potential decreased along the approach"
            prev = (r, c, h)


def test_viewpoints_of_slim_object_face_its_wide_side():
    spec = GridSpec(0.05, 100, 100, -2.5, -2.5)
    yaw = 30.0
    blob = Blob(1, 0.0, 0.0, [QueryBelief("slim", 0.9, yaw)])
    vps, _ = plan_viewpoints([blob], VOPS, OccupancyGrid.all_free(spec), params=ViewpointParams(high_rel=0.9))
    assert len(vps) >= 2
    for v in vps:
        bearing = math.degrees(math.atan2(v.pose[1], v.pose[0])) - yaw  # object frame
        off_wide = min(abs(_wrap(math.radians(bearing))), abs(_wrap(math.radians(bearing - 180))))
        assert math.degrees(off_wide) <= 25, bearing
    # both wide sides are offered
    sides = {round(math.cos(math.atan2(v.pose[1], v.pose[0]) - math.radians(yaw))) for v in vps}
    assert sides == {-1, 1}


def test_joint_viewpoint_serves_two_close_blobs():
    spec = GridSpec(0.05, 100, 100, -2.5, -2.5)
    blobs = [Blob(1, -0.2, 0.0, [QueryBelief("round", 0.9)]), Blob(2, 0.2, 0.0, [QueryBelief("round", 0.9)])]
    vps, _ = plan_viewpoints(blobs, VOPS, OccupancyGrid.all_free(spec))
    joint = [v for v in vps if v.object_ids == [1, 2]]
    assert joint
    checker = ViewChecker(ViewpointParams())
    for v in joint:
        assert checker.in_view(v.pose, [(-0.2, 0.0), (0.2, 0.0)])
        assert v.success_probability == pytest.approx(np.prod(list(v.success_by_object.values())))


def test_unreachable_viewpoints_are_dropped():
    spec = GridSpec(0.05, 100, 100, -2.5, -2.5)
    occ = np.zeros(spec.shape, dtype=np.int8)
    occ[:, 80] = 100  # a wall at x = 1.5 m; the robot is behind it
    blob = Blob(1, 0.0, 0.0, [QueryBelief("round", 0.9)])
    vps, _ = plan_viewpoints([blob], VOPS, OccupancyGrid(spec, occ), robot_pose=(2.2, 0.0, 0.0))
    assert vps == []
    vps, _ = plan_viewpoints([blob], VOPS, OccupancyGrid(spec, occ), robot_pose=(-2.2, 0.0, 0.0))
    assert vps and all(v.path_length_m >= 1.0 for v in vps)


def test_blob_below_ep_threshold_gets_no_viewpoint():
    spec = GridSpec(0.05, 60, 60, -1.5, -1.5)
    vps, cv = plan_viewpoints([Blob(1, 0, 0, [QueryBelief("round", 0.3)])], VOPS, OccupancyGrid.all_free(spec))
    assert vps == [] and cv == {}


def test_recognition_belief_and_chance_node():
    assert recognition_belief([0.8, 0.8]) == pytest.approx(0.64 / (0.64 + 0.04))
    assert recognition_belief([0.5] * 50) == pytest.approx(0.5)
    assert recognition_belief([0.3, 0.3, 0.3]) < 0.3
    assert recognition_belief([0.9] * 2000) == pytest.approx(1.0)  # log space: no 0/0 underflow
    assert chance_success([0.5, 0.5]) == pytest.approx(0.75)
    assert chance_success([]) == 0.0


def test_bad_parameters_are_named():
    with pytest.raises(VopError, match="unknown viewpoint parameter"):
        ViewpointParams.from_dict({"high_rell": 0.5})
    with pytest.raises(VopError, match="outside the map"):
        spec = GridSpec(0.05, 60, 60, -1.5, -1.5)
        plan_viewpoints([Blob(1, 0, 0, [QueryBelief("round", 0.9)])], VOPS, OccupancyGrid.all_free(spec),
                        robot_pose=(9.0, 9.0, 0.0))


def _crosses_wall(x, y, wall_x=0.5, half=0.4):
    # the floor segment from (x, y) to the object at the origin meets the wall x = wall_x, |y| < half
    if x <= wall_x:
        return False
    yc = y * wall_x / x
    return abs(yc) < half


def test_no_viewpoint_sees_the_object_through_a_wall():
    spec = GridSpec(0.05, 100, 100, -2.5, -2.5)
    occ = np.zeros(spec.shape, dtype=np.int8)
    r0, r1 = spec.world_to_cell(0.0, -0.4)[0], spec.world_to_cell(0.0, 0.4)[0]
    c = spec.world_to_cell(0.5, 0.0)[1]
    occ[r0:r1 + 1, c] = 100  # a thin wall at x = 0.5 m
    blob = Blob(1, 0.0, 0.0, [QueryBelief("round", 0.9)])
    grid = OccupancyGrid(spec, occ)
    loose = ViewpointParams(line_of_sight=False, starts_per_cluster=12, start_separation_m=0.1,
                            high_rel=0.5)
    vps, _ = plan_viewpoints([blob], VOPS, grid, params=loose)
    assert any(_crosses_wall(x, y) for v in vps for x, y, _ in v.approach), "scene does not test LOS"
    strict = ViewpointParams(starts_per_cluster=12, start_separation_m=0.1, high_rel=0.5)
    vps, _ = plan_viewpoints([blob], VOPS, grid, params=strict)
    assert vps
    assert not any(_crosses_wall(x, y) for v in vps for x, y, _ in v.approach)
