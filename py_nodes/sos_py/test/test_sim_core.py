"""Pure functions of the simulator: camera matrices, depth model, diff drive, contacts, odometry."""
import math
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("SOS_ROOT", str(Path(__file__).resolve().parents[3]))

from sos_py.common.camera import PinholeCamera, optical_from_base  # noqa: E402
from sos_py.sim import kinematics, sensor  # noqa: E402
from sos_py.sim.kinematics import Obstacle, OdomNoise  # noqa: E402
from sos_py.sim.sensor import KinectModel  # noqa: E402


def test_gl_projection_matches_pinhole():
    cam = PinholeCamera(640, 480, 525.0, 520.0, 310.2, 245.7)
    P = sensor.gl_projection(cam, 0.05, 20.0)
    pts = np.array([[0.3, -0.2, 2.0], [-1.0, 0.5, 4.0], [0.0, 0.0, 1.0]])
    uv = cam.project(pts)
    for (x, y, z), (u, v) in zip(pts, uv):
        clip = P @ (sensor.GL_FROM_OPTICAL @ np.array([x, y, z, 1.0]))
        ndc = clip[:3] / clip[3]
        # NDC x in [-1, 1] spans pixel edges 0..W; pixel centres at integer u
        u_gl = (ndc[0] + 1) / 2 * cam.width - 0.5
        v_gl = (1 - ndc[1]) / 2 * cam.height - 0.5
        assert u_gl == pytest.approx(u, abs=1e-6)
        assert v_gl == pytest.approx(v, abs=1e-6)
        # and the depth buffer decodes back to z
        b = (ndc[2] + 1) / 2
        assert sensor.depth_from_buffer(np.array([b]), 0.05, 20.0)[0] == pytest.approx(z, rel=1e-4)


def test_depth_buffer_background_is_inf():
    z = sensor.depth_from_buffer(np.array([1.0, 0.5]), 0.1, 10.0)
    assert np.isinf(z[0]) and np.isfinite(z[1])


def test_kinect_depth_limits_noise_and_quantization():
    m = KinectModel(depth_min=0.5, depth_max=4.5, noise_k=0.0012, quantization=0.001)
    rng = np.random.default_rng(0)
    z = np.array([0.3, 0.49, 0.5, 2.0, 4.5, 4.6, 6.0, np.inf, np.nan], np.float32)
    d = sensor.kinect_depth(z, m, rng)
    assert np.isnan(d[[0, 1, 5, 6, 7, 8]]).all()
    assert np.isfinite(d[[2, 3, 4]]).all()
    # quantized to mm
    fin = d[np.isfinite(d)]
    assert np.allclose(fin * 1000, np.round(fin * 1000), atol=1e-3)
    # sigma = k z^2: at 3 m that is 10.8 mm
    zz = np.full(20000, 3.0, np.float32)
    dd = sensor.kinect_depth(zz, m, rng)
    assert np.std(dd) == pytest.approx(0.0012 * 9, rel=0.1)
    assert abs(np.mean(dd) - 3.0) < 0.001
    # noise grows with z^2: at 1 m it is 9x smaller than at 3 m
    d1 = sensor.kinect_depth(np.full(20000, 1.0, np.float32), m, rng)
    assert np.std(d1) < np.std(dd) / 5


def test_organized_cloud_reprojects():
    cam = PinholeCamera(64, 48, 50.0, 50.0, 31.5, 23.5)
    depth = np.full((48, 64), 2.0, np.float32)
    depth[0, 0] = np.nan
    xyz = sensor.organized_cloud(depth, cam)
    assert xyz.shape == (48, 64, 3)
    assert np.isnan(xyz[0, 0]).all()
    uv = cam.project(xyz[10, 20][None])[0]
    assert uv == pytest.approx([20, 10], abs=1e-4)
    cloud = sensor.xyzrgb_cloud(depth, np.full((48, 64, 3), [10, 20, 30], np.uint8), cam)
    assert cloud.dtype.itemsize == 16
    packed = cloud["rgb"][5, 5].view(np.uint32)
    assert packed == (10 << 16) | (20 << 8) | 30


def test_pcd_round_trip(tmp_path):
    cam = PinholeCamera(8, 6, 5.0, 5.0, 3.5, 2.5)
    depth = np.full((6, 8), 1.5, np.float32)
    depth[2, 3] = np.nan
    cloud = sensor.xyzrgb_cloud(depth, np.full((6, 8, 3), 200, np.uint8), cam)
    sensor.write_pcd(tmp_path / "c.pcd", cloud)
    back = sensor.read_pcd(tmp_path / "c.pcd")
    assert back.shape == (6, 8)
    np.testing.assert_array_equal(back.view(np.uint32), cloud.view(np.uint32))
    assert (tmp_path / "c.pcd").read_bytes().startswith(b"# .PCD v0.7")


def test_diff_drive_straight_and_arc():
    assert kinematics.diff_drive((0, 0, 0), 0.2, 0.0, 5.0) == pytest.approx((1.0, 0, 0))
    # a full circle returns to the start
    x, y, th = kinematics.diff_drive((1, 2, 0.3), 0.5, 1.0, 2 * math.pi)
    assert (x, y) == pytest.approx((1, 2), abs=1e-9)
    # quarter turn of radius 1 from the origin facing +x ends at (1, 1) facing +y
    assert kinematics.diff_drive((0, 0, 0), 1.0, 1.0, math.pi / 2) == pytest.approx(
        (1, 1, math.pi / 2), abs=1e-9)


def test_clamp_command_limits():
    assert kinematics.clamp_command(2.0, -9.0, 0.7, 3.0) == (0.7, -3.0)


def test_contact_stops_at_wall():
    wall = Obstacle(2.0, 0.0, 0.0, 0.1, 5.0, "wall")  # face at x = 1.9
    pose, dist, _, hit = kinematics.move_with_contacts((0, 0, 0), 0.5, 0.0, 10.0, 0.177, [wall])
    assert hit is wall
    assert 1.9 - 0.177 - 0.03 < pose[0] < 1.9 - 0.177 + 1e-9
    assert dist == pytest.approx(pose[0])
    # backing away from the contact is allowed
    pose2, _, _, hit2 = kinematics.move_with_contacts(pose, -0.2, 0.0, 1.0, 0.177, [wall])
    assert hit2 is None and pose2[0] < pose[0]


def test_rotated_obstacle_contact():
    ob = Obstacle(0.0, 0.0, math.pi / 4, 0.5, 0.1)
    assert kinematics.circle_hits(0.3, 0.3, 0.05, [ob]) is ob      # along the long axis
    assert kinematics.circle_hits(0.3, -0.3, 0.05, [ob]) is None   # across it


def test_odometry_drift_is_small_and_biased():
    noise = OdomNoise(linear_scale=0.01, angular_scale=0.0, linear_sigma=0.0, angular_sigma=0.0,
                      yaw_drift=0.0)
    pose = (0.0, 0.0, 0.0)
    rng = np.random.default_rng(1)
    for _ in range(100):
        pose = kinematics.odom_update(pose, 0.01, 0.0, noise, rng)
    assert pose[0] == pytest.approx(1.01, abs=1e-9)
    exact = kinematics.odom_update((0, 0, 0), 1.0, 0.0, OdomNoise(0, 0, 0, 0, 0), rng)
    assert exact == pytest.approx((1.0, 0, 0))


def test_camera_frame_convention():
    # the optical axis of the mast camera points forward and ~10 degrees down
    T = optical_from_base(0.45, 10.0, 0.05)
    z_axis = T[:3, 2]
    assert z_axis[0] > 0.98 and z_axis[2] == pytest.approx(-math.sin(math.radians(10)))
