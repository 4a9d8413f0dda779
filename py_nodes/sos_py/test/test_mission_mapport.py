"""The mission's map port on the OctoMap tool (sos_cpp octomap_mapper_tool serve: the
octomap_mapper node's insertion path and parameters)."""
import numpy as np
import pytest

from sos_py.nav.grid import FREE, OCCUPIED, UNKNOWN


@pytest.fixture
def port():
    from sos_py.mission.mapport import MapPort
    from sos_py.nav.maptool import find_tool
    try:
        find_tool()
    except FileNotFoundError as e:
        pytest.skip(f"octomap_mapper_tool not built: {e}")
    m = MapPort((-1.0, -2.0, 5.0, 2.0), resolution=0.05, stride=1)
    yield m
    m.close()


def scan():
    """A wall patch at x = 3 m (z 0.05-0.5) and the floor in front of it, seen from (0, 0, 0.45);
    the 'optical' frame is the map frame shifted up, so points are given in map axes."""
    pts = [[3.0, y, z] for y in np.linspace(-0.4, 0.4, 33) for z in np.linspace(0.05, 0.5, 10)]
    pts += [[x, y, 0.0] for x in np.linspace(0.6, 2.9, 47) for y in np.linspace(-0.4, 0.4, 17)]
    T = np.eye(4)
    T[2, 3] = 0.45
    cloud = np.array(pts) - [0.0, 0.0, 0.45]
    cloud = np.vstack([cloud, [[np.nan] * 3]])          # no-return pixels are skipped
    return cloud.reshape(-1, 1, 3), T


def at(g, x, y):
    r, c = g.to_cell(x, y)
    return int(g.data[r, c])


def test_obstacle_occupied_ray_free_behind_unknown(port):
    cloud, T = scan()
    for _ in range(3):
        port.insert(cloud, T)
    g = port.grid()
    assert at(g, 3.0, 0.0) == OCCUPIED
    assert at(g, 2.0, 0.0) == FREE and at(g, 1.0, 0.1) == FREE     # along the rays
    assert at(g, 4.0, 0.0) == UNKNOWN                               # behind the wall
    assert port.grid() is g                                         # cached until something changes
    assert len(port.insert_ms) == 3 and port.points[0] == len(cloud) - 1


def test_free_disc_clears_unknown_not_obstacles(port):
    cloud, T = scan()
    for _ in range(3):
        port.insert(cloud, T)
    assert at(port.grid(), -0.5, 0.0) == UNKNOWN
    port.mark_free_disc(-0.5, 0.0, 0.2)
    port.mark_free_disc(3.0, 0.0, 0.1)
    g = port.grid()
    assert at(g, -0.5, 0.0) == FREE and at(g, -0.5, 0.15) == FREE
    assert at(g, 3.0, 0.0) == OCCUPIED
    port.insert(cloud, T)                       # a new scan keeps the disc
    assert at(port.grid(), -0.5, 0.0) == FREE


def base_and_camera(x, yaw=0.0):
    """T_map_base at (x, 0, yaw) and a camera 0.45 m above it with map axes (as scan() gives)."""
    Tb = np.eye(4)
    Tb[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    Tb[0, 3] = x
    Ts = Tb.copy()
    Ts[2, 3] = 0.45
    return Ts, Tb


@pytest.fixture
def robot_port():
    """A port with the node's parameters (config/octomap_mapper.yaml): gate, stride, footprint."""
    from sos_py.mission.mapport import MapPort
    from sos_py.nav.maptool import find_tool
    try:
        find_tool()
    except FileNotFoundError as e:
        pytest.skip(f"octomap_mapper_tool not built: {e}")
    m = MapPort((-1.0, -2.0, 5.0, 2.0))
    yield m
    m.close()


def test_the_gate_follows_the_base_and_the_footprint_is_marked(robot_port):
    cloud, _ = scan()
    Ts, Tb = base_and_camera(0.0)
    assert robot_port.wants(Ts, Tb) and robot_port.insert(cloud, Ts, Tb)
    g = robot_port.grid()
    assert at(g, -0.25, 0.0) == FREE and at(g, -0.35, 0.0) == UNKNOWN      # 0.3 m at the start
    assert at(g, 3.0, 0.0) == OCCUPIED
    for x, yaw, wanted in [(0.1, 0.0, False), (0.1, 0.3, False), (0.1, 0.36, True)]:
        Ts, Tb = base_and_camera(x, yaw)
        assert robot_port.wants(Ts, Tb) == wanted, (x, yaw)
    Ts, Tb = base_and_camera(0.1)
    assert not robot_port.insert(cloud, Ts, Tb)           # the gate: 0.1 m is too little
    assert robot_port.grid() is g and len(robot_port.insert_ms) == 1
    Ts, Tb = base_and_camera(-0.6)
    assert robot_port.insert(cloud - [0.6, 0.0, 0.0], Ts, Tb)
    g = robot_port.grid()
    assert at(g, -0.75, 0.0) == FREE and at(g, -0.85, 0.0) == UNKNOWN      # 0.2 m later on
    assert robot_port.points[0] == (len(cloud) - 2) // 2 + 1            # every 2nd point (1 x N cloud)


def test_missing_tool_is_one_sentence(tmp_path):
    from sos_py.mission.mapport import MapPort, MapPortError
    with pytest.raises(MapPortError, match="not an executable"):
        MapPort((0, 0, 1, 1), tool=str(tmp_path / "nope"))
