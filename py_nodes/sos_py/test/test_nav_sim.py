"""The navigation loop in the simulator without ROS: the C++ mapper tool builds the grid from
rendered depth, the navigator drives the simulated base around a sofa to a goal 5 m away.
Skips when the tool is not built or the simulator's dependencies are missing."""
import math

import numpy as np
import pytest

from sos_py.common.camera import kinect
from sos_py.common.config import workspace_root
from sos_py.nav.bench import drive_in_sim
from sos_py.nav.maptool import MapServer, find_tool, map_options
from sos_py.nav.navigator import Navigator
from sos_py.nav.planner import NavStatus

pytest.importorskip("pybullet")
try:
    TOOL = find_tool()
except FileNotFoundError:
    TOOL = None
pytestmark = pytest.mark.skipif(TOOL is None, reason="octomap_mapper_tool not built")


def _clearance(traj, arena, objects, radius):
    from sos_py.sim.kinematics import Obstacle, circle_hits
    obs = arena.obstacles() + [Obstacle(o.x, o.y, o.yaw, o.size[0] / 2, o.size[1] / 2, o.class_name)
                               for o in objects]
    hits = [circle_hits(x, y, radius, obs) for x, y, _ in traj]
    return [h.name for h in hits if h is not None]


@pytest.fixture(scope="module")
def world():
    from sos_py.sim.arena import Arena
    from sos_py.sim.world import World
    arena = Arena.load(workspace_root() / "test" / "data" / "nav_around_sofa.json")
    w = World(arena, camera=kinect().scaled(0.5), seed=0)
    yield w
    w.close()


def test_reaches_goal_around_sofa_then_goal_in_sofa_fails(world):
    arena = world.arena
    x0, y0, x1, y1 = arena.bounds
    nav = Navigator()
    with MapServer(TOOL, map_options(bounds=(x0 - 0.3, y0 - 0.3, x1 + 0.3, y1 + 0.3))) as server:
        status, msg, traj, t = drive_in_sim(world, nav, server, (5.0, 0.0))
        assert status == NavStatus.SUCCEEDED, msg
        end = world.robot_pose()
        assert math.hypot(end[0] - 5.0, end[1]) < 0.15
        assert _clearance(traj, arena, world.object_truth(), world.base.radius) == []
        # it went around the sofa (x 2.05..2.95, y -1..1), not through it
        near = traj[np.abs(traj[:, 0] - 2.5) < 0.5]
        assert len(near) and np.all(np.abs(near[:, 1]) > 1.0 + world.base.radius)
        status, msg, _, _ = drive_in_sim(world, nav, server, (2.5, 0.0), t=t, max_time=30)
        assert status == NavStatus.GOAL_IN_OBSTACLE, msg
        status, msg, _, _ = drive_in_sim(world, nav, server, (20.0, 0.0), t=t, max_time=5)
        assert status == NavStatus.GOAL_OUTSIDE_MAP, msg


def test_batch_tool_round_trip(tmp_path):
    from sos_py.nav.maptool import read_grid_file, run_batch, write_scans
    ys, zs = np.meshgrid(np.linspace(-1, 1, 80), np.linspace(0.05, 1.0, 40))
    wall = np.stack([np.full(ys.size, 2.0), ys.ravel(), zs.ravel()], axis=1)
    wall[::7] = np.nan
    write_scans(tmp_path / "s.bin", [(wall, (0.0, 0.0, 0.45))] * 2)
    stats = run_batch(TOOL, tmp_path / "s.bin", map_options(bounds=(-1, -2, 3, 2)),
                      tmp_path / "g.bin", tmp_path / "m.bt")
    assert stats["scans"] == 2 and stats["invalid_points"] == 2 * len(wall[::7])
    assert stats["points_per_s"] > 0 and stats["memory_bytes"] > 0
    g = read_grid_file(tmp_path / "g.bin")
    assert g.shape == (80, 80)
    assert g.data[g.to_cell(2.02, 0.0)] == 100
    assert (tmp_path / "m.bt").stat().st_size > 100
    with pytest.raises(RuntimeError, match="SOSSCAN1"):
        run_batch(TOOL, tmp_path / "g.bin", [])
