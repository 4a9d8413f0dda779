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


# ---- rectification (image_proc's) ------------------------------------------------------------
TUM_D = (0.2312, -0.7849, -0.0033, -0.0001, 0.9172)   # kinect.yaml's lens (TUM freiburg2)


def _checkerboard(cam, square=20):
    vv, uu = np.mgrid[0:cam.height, 0:cam.width]
    return ((((uu // square) + (vv // square)) % 2) * 200 + 30).astype(np.uint8)


def test_no_distortion_is_the_identity():
    from sos_py.common.camera import Rectifier, rectify
    cam = PinholeCamera()
    img = _checkerboard(cam)
    assert Rectifier(cam, (0.0,) * 5).identity and Rectifier(cam, None).identity
    assert rectify(img, cam, [], "rgb") is img


def test_rectifying_a_distorted_image_gives_the_pinhole_image_back():
    """Distort a pinhole image as the simulated lens does, rectify it: the pinhole image again
    within the bilinear blur, and points map back and forth."""
    import cv2

    from sos_py.common.camera import Rectifier
    from sos_py.sim.camera_model import distortion_source_map
    cam = PinholeCamera()
    pin = cv2.GaussianBlur(_checkerboard(cam), (0, 0), 1.0)
    mx, my = distortion_source_map(cam, TUM_D)
    raw = cv2.remap(pin, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    r = Rectifier(cam, TUM_D)
    rect = r.image(raw).astype(float)
    inner = r.valid.copy()
    inner[:40], inner[-40:], inner[:, :40], inner[:, -40:] = False, False, False, False
    err = np.abs(rect - pin)[inner]
    assert np.median(err) < 2.0 and np.percentile(err, 95) < 15.0
    assert np.abs(raw.astype(float) - pin)[inner].mean() > 3 * np.abs(rect - pin)[inner].mean()
    uv = np.array([[10.0, 12.0], [320.0, 240.0], [600.0, 450.0]])
    assert np.allclose(r.rectified_points(r.raw_points(uv)), uv, atol=0.05)
    assert 0.9 < r.valid.mean() < 1.0          # the corners have no source


def test_depth_and_labels_are_resampled_without_blending():
    from sos_py.common.camera import rectify
    cam = PinholeCamera()
    depth = np.where(_checkerboard(cam) > 100, 1.5, 3.0).astype(np.float32)
    out = rectify(depth, cam, TUM_D, "depth")
    assert set(np.unique(out)) <= {0.0, 1.5, 3.0}      # 0: no source (no return)
    labels = np.arange(640 * 480, dtype=np.int32).reshape(480, 640)
    assert np.isin(rectify(labels, cam, TUM_D, "labels"), labels).all()


@pytest.mark.parametrize("D, why", [((0.1, 0.2, 0.0), "3 values"),
                                    ((0.1, 0.0, 0.0, 0.0), "4 values"),
                                    ((float("nan"), 0, 0, 0, 0), "not finite"),
                                    ((-2.0, 0, 0, 0, 0), "folds"),
                                    ((5.0, 0, 0, 0, 0), "leaves"),
                                    ((0.0, 0.0, 0.3, 0.0, 0.0), "stretches")])
def test_a_distortion_that_cannot_be_this_cameras_is_named(D, why):
    from sos_py.common.camera import DistortionError, Rectifier
    with pytest.raises(DistortionError, match=why):
        Rectifier(PinholeCamera(), D)


def test_distortion_models_by_name():
    from sos_py.common.camera import DistortionError, Rectifier
    cam = PinholeCamera()
    assert not Rectifier(cam, TUM_D + (0.0, 0.0, 0.0), model="rational_polynomial").identity
    with pytest.raises(DistortionError, match="plumb_bob needs 5"):
        Rectifier(cam, TUM_D + (0.0, 0.0, 0.0), model="plumb_bob")
    with pytest.raises(DistortionError, match="not supported"):
        Rectifier(cam, (0.1, 0.0, 0.0, 0.0), model="equidistant")


@pytest.mark.parametrize("form", ["camera_info", "3x4", "3x3"])
def test_p_as_camera_info_holds_it_or_as_a_matrix(form):
    """camera_info.P is 12 values in a row (far_guess passes it so); a 3x4 or 3x3 matrix is the
    same projection."""
    from sos_py.common.camera import Rectifier
    cam = PinholeCamera()
    P = np.hstack([cam.K, np.zeros((3, 1))])
    P[0, 0] = P[1, 1] = 500.0
    given = {"camera_info": tuple(P.ravel()), "3x4": P, "3x3": P[:, :3]}[form]
    r = Rectifier(cam, TUM_D, given)
    assert r.rectified.fx == r.rectified.fy == 500.0 and r.rectified.cx == cam.cx
    assert np.array_equal(r.map1, Rectifier(cam, TUM_D, P).map1)


@pytest.mark.parametrize("P", [(500.0, 0.0, 320.0), (float("nan"),) * 12])
def test_a_p_that_is_no_projection_is_named(P):
    from sos_py.common.camera import DistortionError, Rectifier
    with pytest.raises(DistortionError, match="camera_info P"):
        Rectifier(PinholeCamera(), TUM_D, P)
def test_undeclared_params_are_named_with_the_closest_declared_one():
    from sos_py.common.params import check_declared
    spec = [Param("mission/budget_m", 60.0), Param("mission/strategy", "full"), Param("map_frame", "odom")]
    check_declared(spec, ["mission/budget_m", "map_frame"])
    with pytest.raises(ParamError, match=r"unknown parameter ~mission/budget_mm \(did you mean ~mission/budget_m\?\)"):
        check_declared(spec, ["mission/budget_mm", "map_frame"])
    with pytest.raises(ParamError, match="and 1 more"):
        check_declared(spec, ["mission/budget_mm", "mission/stratgy"])
