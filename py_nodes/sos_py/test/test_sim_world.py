"""The PyBullet world: rendering agrees with the camera model, the Kinect limits, motion, contacts."""
import logging
import math
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("SOS_ROOT", str(Path(__file__).resolve().parents[3]))

from sos_py.common.camera import ground_point  # noqa: E402
from sos_py.sim.arena import empty_arena, generate_arena  # noqa: E402
from sos_py.sim.kinematics import OdomNoise  # noqa: E402
from sos_py.sim.world import SEG_FLOOR, SEG_WALL, World, render_object_view  # noqa: E402


@pytest.fixture(scope="module")
def world():
    w = World(empty_arena(room=(10.0, 6.0), origin=(-2.0, -3.0)), seed=1)
    yield w
    w.close()


def _project_world(frame, p_world):
    T_ow = np.linalg.inv(frame.T_world_optical)
    p = T_ow[:3, :3] @ np.asarray(p_world, float) + T_ow[:3, 3]
    return frame.camera.project(p[None])[0], p[2]


def test_object_appears_where_the_camera_model_projects_it(world):
    world.set_robot_pose(0.0, 0.0, 0.0)
    for x, y in [(2.0, 0.0), (2.0, 0.5), (3.0, -0.6)]:
        oid = world.add_object("dice", x, y, 0.0)
        f = world.render()
        mask = f.seg == oid
        assert mask.sum() > 30
        vs, us = np.nonzero(mask)
        uv, _ = _project_world(f, (x, y, 0.025))
        assert abs(us.mean() - uv[0]) < 2.0 and abs(vs.mean() - uv[1]) < 2.0
        # the depth of the front face agrees with the geometry (within noise)
        _, z_front = _project_world(f, (x - 0.025, y, 0.025))
        assert np.median(f.true_depth[mask]) == pytest.approx(z_front, abs=0.015)
        world.remove_object(oid)


def test_floor_depth_is_exact(world):
    world.set_robot_pose(0.5, 0.2, 0.3)
    f = world.render(noise=False)
    uv = np.array([[320.0, 400.0], [100.0, 300.0], [600.0, 470.0]])
    T_bo = world.T_base_optical
    pts_base = ground_point(f.camera, uv, T_bo)
    T_ob = np.linalg.inv(T_bo)
    for (u, v), pb in zip(uv.astype(int), pts_base):
        z = (T_ob[:3, :3] @ pb + T_ob[:3, 3])[2]
        assert f.true_depth[v, u] == pytest.approx(z, rel=1e-4)
        assert f.seg[v, u] == SEG_FLOOR
    # looking at the far wall: wall label and depth
    world.set_robot_pose(0.0, 0.0, 0.0)
    f = world.render(noise=False)
    assert f.seg[100, 320] == SEG_WALL
    assert np.isnan(f.depth[100, 320]) and np.isfinite(f.true_depth[100, 320])


def test_far_objects_have_colour_but_no_depth(world):
    world.set_robot_pose(0.0, 0.0, 0.0)
    # near: a matte object (the realistic Kinect sees no depth on a soda can's metal)
    near = world.add_object("cookie_pack", 2.0, 0.0, 0.0)
    far = world.add_object("soda_can", 6.0, -0.5, 0.0)
    f = world.render()
    m_far, m_near = f.seg == far, f.seg == near
    assert m_far.sum() > 10
    assert np.isnan(f.depth[m_far]).all()
    # most of it: the Kinect loses returns along occlusion edges and in the projector's shadow
    assert np.isfinite(f.depth[m_near]).mean() > (0.95 if not world.sensor.enabled else 0.6)
    # the far can is red in the image, unlike the floor around it
    red = f.rgb[m_far].astype(int)
    assert (red[:, 0] - red[:, 1]).mean() > 25      # in a dim room too
    # the realistic Kinect cuts its measured (noisy) depth at the range: a margin for the noise
    margin = 0.2 if world.sensor.enabled else 0.0
    assert np.isnan(f.depth[f.true_depth > 4.5 + margin]).all()
    assert np.isnan(f.depth[f.true_depth < 0.5 - margin / 4]).all()
    assert f.rgb.shape == (480, 640, 3) and f.rgb.dtype == np.uint8
    assert f.depth.dtype == np.float32
    world.remove_object(near)
    world.remove_object(far)


def test_point_cloud_is_in_the_optical_frame(world):
    world.set_robot_pose(0.0, 0.0, 0.0)
    f = world.render(noise=False)
    xyz = f.cloud()
    v, u = 400, 320
    p_opt = xyz[v, u]
    p_world = f.T_world_optical[:3, :3] @ p_opt + f.T_world_optical[:3, 3]
    assert p_world[2] == pytest.approx(0.0, abs=1e-3)  # a floor pixel lies on the floor
    cloud = f.cloud_xyzrgb()
    assert cloud.shape == (480, 640)


def test_drive_one_metre():
    w = World(empty_arena(), seed=2)
    for _ in range(100):
        r = w.step(0.2, 0.0, 0.05)
    x, y, th = w.robot_pose()
    assert x == pytest.approx(1.0, abs=1e-6) and abs(y) < 1e-9
    ox, oy, _ = w.odom_pose()
    assert math.hypot(ox, oy) == pytest.approx(1.0, rel=0.05)
    assert w.time == pytest.approx(5.0)
    assert r.bumped is None and r.v == pytest.approx(0.2)
    w.close()


def test_limits_contacts_and_bad_commands(caplog):
    w = World(empty_arena(room=(4.0, 4.0), origin=(-2.0, -2.0)), seed=3,
              odom_noise=OdomNoise(0, 0, 0, 0, 0))
    w.step(5.0, 0.0, 0.1)
    assert w.robot_pose()[0] == pytest.approx(0.07)  # clamped to 0.7 m/s
    w.step(0.0, 10.0, 0.1)
    assert w.robot_pose()[2] == pytest.approx(0.3)   # clamped to 3 rad/s
    w.set_robot_pose(0.0, 0.0, 0.0)
    for _ in range(200):
        r = w.step(0.7, 0.0, 0.1)
    assert r.bumped == "wall" and r.v == 0.0
    assert 2.0 - 0.177 - 0.03 < w.robot_pose()[0] < 2.0 - 0.177
    with caplog.at_level(logging.WARNING, logger="sos_py.sim"):
        before = w.robot_pose()
        r = w.step(float("nan"), 0.0, 0.1)
        r2 = w.step(0.1, float("inf"), 0.1)
    assert r.ignored and r2.ignored and w.robot_pose() == before
    assert "non-finite" in caplog.text
    w.close()


def test_generated_arena_truth_and_segmentation():
    a = generate_arena(5, n_objects=12, queries=("shampoo_bottle", "multimeter"))
    w = World(a, seed=0)
    truth = w.object_truth()
    assert [t.id for t in truth] == [o.id for o in a.objects]
    assert {t.class_name for t in truth if t.role == "query"} == set(a.queries)
    seen = set()
    for yaw in np.linspace(-math.pi, math.pi, 6, endpoint=False):
        w.set_robot_pose(0.0, 0.0, float(yaw))
        f = w.render()
        seen |= {int(s) for s in np.unique(f.seg) if s > 0}
    assert seen <= {t.id for t in truth} and len(seen) >= 4
    w.close()


def test_object_views_depend_on_viewpoint_for_slim_objects():
    front = render_object_view("shampoo_bottle", 1.0, 0.0, look_at=True, noise=False)
    side = render_object_view("shampoo_bottle", 1.0, 90.0, look_at=True, noise=False)
    a_front, a_side = (front.seg == 1).sum(), (side.seg == 1).sum()
    assert a_front > 1.5 * a_side > 0
    # aimed at the object: its mask is centred in the image
    vs, us = np.nonzero(front.seg == 1)
    assert abs(us.mean() - 319.5) < 15 and abs(vs.mean() - 239.5) < 30
    small = render_object_view("cup", 5.0, 30.0, resolution=(320, 240))
    assert small.rgb.shape == (240, 320, 3) and (small.seg == 1).sum() > 0
    with pytest.raises(ValueError, match="unknown object class 'nope'"):
        render_object_view("nope", 1.0, 0.0)
    with pytest.raises(ValueError, match="distance"):
        render_object_view("cup", 40.0, 0.0)
    far = render_object_view("cookie_pack", 10.0, 0.0, look_at=True, floor_type="carpet")
    assert (far.seg == 1).sum() > 5 and np.isnan(far.depth[far.seg == 1]).all()
