"""Tier 1: the shared pinhole camera model and parameter reader, no roscore."""
import math

import numpy as np
import pytest

from sos_py.common.camera import PinholeCamera, ground_point, kinect, optical_from_base
from sos_py.common.params import Param, ParamError, read_params


def test_kinect_field_of_view_matches_the_sensor():
    cam = kinect()
    assert cam.width == 640 and cam.height == 480
    assert abs(cam.hfov_deg - 62.7) < 1.0  # 2 atan(320/525); the datasheet rounds to 57-58 with the lens crop
    assert abs(cam.vfov_deg - 49.1) < 1.0


def test_projection_and_rays_are_inverse():
    cam = PinholeCamera()
    pts = np.array([[0.1, -0.2, 2.0], [-0.5, 0.3, 4.0]])
    uv = cam.project(pts)
    back = cam.rays(uv) * pts[:, 2:3]
    assert np.allclose(back, pts)


def test_point_behind_camera_projects_to_nan():
    assert np.isnan(PinholeCamera().project([[0, 0, -1.0]])).all()


def test_principal_ray_of_a_tilted_camera_hits_the_floor_where_trigonometry_says():
    cam = PinholeCamera()
    h, tilt = 0.45, 10.0
    T = optical_from_base(h, tilt, x_offset=0.05)
    p = ground_point(cam, [[cam.cx, cam.cy]], T)[0]
    assert p[2] == pytest.approx(0.0, abs=1e-9)
    assert p[0] == pytest.approx(0.05 + h / math.tan(math.radians(tilt)), rel=1e-9)
    assert p[1] == pytest.approx(0.0, abs=1e-9)


def test_pixels_right_of_centre_land_right_of_the_robot():
    cam = PinholeCamera()
    p = ground_point(cam, [[600.0, 400.0]], optical_from_base(0.45, 10.0))[0]
    assert p[1] < 0  # base frame y points left


def test_pixel_above_horizon_has_no_ground_point():
    cam = PinholeCamera()
    assert np.isnan(ground_point(cam, [[320.0, 0.0]], optical_from_base(0.45, 5.0))).all()


def test_scaled_camera_keeps_the_field_of_view():
    cam = PinholeCamera()
    half = cam.scaled(0.5)
    assert half.width == 320 and half.hfov_deg == pytest.approx(cam.hfov_deg)


def test_params_defaults_ranges_and_required():
    spec = [Param("a/b", 1.0, "a number", 0.0, 2.0), Param("name", "x"), Param("need", description="must")]
    store = {"~need": 3, "~a/b": 1.5}
    out = read_params(spec, lambda k, d: store.get(k, d))
    assert out == {"a_b": 1.5, "name": "x", "need": 3}
    with pytest.raises(ParamError, match="a/b"):
        read_params(spec, lambda k, d: {"~need": 1, "~a/b": 5.0}.get(k, d))
    with pytest.raises(ParamError, match="required parameter ~need"):
        read_params(spec, lambda k, d: d)
    with pytest.raises(ParamError, match="number"):
        read_params(spec, lambda k, d: {"~need": 1, "~a/b": "fast"}.get(k, d))


def test_undeclared_params_are_named_with_the_closest_declared_one():
    from sos_py.common.params import check_declared
    spec = [Param("mission/budget_m", 60.0), Param("mission/strategy", "full"), Param("map_frame", "odom")]
    check_declared(spec, ["mission/budget_m", "map_frame"])
    with pytest.raises(ParamError, match=r"unknown parameter ~mission/budget_mm \(did you mean ~mission/budget_m\?\)"):
        check_declared(spec, ["mission/budget_mm", "map_frame"])
    with pytest.raises(ParamError, match="and 1 more"):
        check_declared(spec, ["mission/budget_mm", "mission/stratgy"])
