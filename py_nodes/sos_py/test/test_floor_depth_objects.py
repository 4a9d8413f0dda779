"""Objects found in the depth image: a ray-cast scene of floor, wall and boxes with Kinect noise."""
import numpy as np
import pytest

from sos_py.common.camera import PinholeCamera, optical_from_base
from sos_py.floor.depth_objects import depth_objects
from sos_py.floor.params import FloorParams

CAM = PinholeCamera()
T_BO = optical_from_base(0.45, 10.0)


def render_depth(boxes, wall_x=None, noise=True, seed=0):
    """Depth (m along the optical axis) of the floor z=0, axis-aligned boxes (x0,x1,y0,y1,h) in
    the base frame and an optional wall at x=wall_x, with the Kinect's k z^2 noise."""
    vs, us = np.mgrid[0:CAM.height, 0:CAM.width]
    rays_o = CAM.rays(np.stack([us.ravel(), vs.ravel()], 1).astype(float))   # z = 1
    R, o = T_BO[:3, :3], T_BO[:3, 3]
    d = rays_o @ R.T                        # base-frame direction per unit optical depth
    best = np.full(len(d), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -o[2] / d[:, 2]                 # the floor
        best = np.where((t > 0), t, best)
        if wall_x is not None:
            tw = (wall_x - o[0]) / d[:, 0]
            zw = o[2] + tw * d[:, 2]
            best = np.where((tw > 0) & (tw < best) & (zw >= 0) & (zw <= 2.0), tw, best)
        for x0, x1, y0, y1, h in boxes:
            for axis, planes in ((0, (x0, x1)), (1, (y0, y1)), (2, (h,))):
                for pl in planes:
                    tb = (pl - o[axis]) / d[:, axis]
                    p = o + tb[:, None] * d
                    inside = ((p[:, 0] >= x0 - 1e-9) & (p[:, 0] <= x1 + 1e-9) & (p[:, 1] >= y0 - 1e-9)
                              & (p[:, 1] <= y1 + 1e-9) & (p[:, 2] >= -1e-9) & (p[:, 2] <= h + 1e-9))
                    best = np.where((tb > 0) & inside & (tb < best), tb, best)
    z = best.reshape(CAM.height, CAM.width)
    z[~np.isfinite(z) | (z > 4.0)] = np.nan         # no return beyond the Kinect's range
    if noise:
        z = z + np.random.default_rng(seed).normal(0, 1, z.shape) * 0.0012 * z ** 2
    return z


def test_two_boxes_are_found_where_they_stand_and_the_wall_is_not():
    boxes = [(2.0, 2.04, -0.3, -0.21, 0.12),        # a tool pack edge-on, 2 m ahead
             (3.2, 3.27, 0.4, 0.47, 0.1)]           # a soda can 3.2 m ahead
    dets = depth_objects(render_depth(boxes, wall_x=3.9), CAM, T_BO)
    got = sorted((float(d.ground_xy[0]), float(d.ground_xy[1])) for d in dets)
    assert len(got) == 2, got
    assert got[0] == pytest.approx((2.02, -0.255), abs=0.04)
    assert got[1] == pytest.approx((3.23, 0.435), abs=0.05)
    assert all(d.n_depth_points >= 40 and d.mask.sum() == d.n_depth_points for d in dets)
    assert all(d.extra["source"] == "depth" and d.from_depth for d in dets)


def test_flat_floor_noise_and_no_depth_give_nothing():
    assert depth_objects(render_depth([]), CAM, T_BO) == []
    assert depth_objects(np.full((CAM.height, CAM.width), np.nan), CAM, T_BO) == []
    assert depth_objects(np.zeros((CAM.height, CAM.width)), CAM, T_BO) == []


def test_a_box_against_the_wall_is_structure_and_a_large_one_is_no_small_object():
    against = [(3.8, 3.9, 0.0, 0.1, 0.1)]           # touching the wall at 3.9 m
    assert depth_objects(render_depth(against, wall_x=3.9), CAM, T_BO) == []
    big = [(2.0, 2.6, -0.3, 0.3, 0.2)]              # 60 cm: a footstool, not a small object
    assert depth_objects(render_depth(big), CAM, T_BO) == []
    beyond = [(3.8, 3.85, 0.0, 0.05, 0.1)]          # within depth range, beyond range_m
    assert depth_objects(render_depth(beyond), CAM, T_BO, max_range_m=3.5) == []
    assert len(depth_objects(render_depth(beyond), CAM, T_BO, max_range_m=4.0)) == 1


def test_floor_yaml_has_the_depth_object_parameters():
    p = FloorParams.load()
    assert p.depth_objects_enabled and p.depth_objects_range_m == 3.5
