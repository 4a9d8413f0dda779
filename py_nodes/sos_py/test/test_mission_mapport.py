"""The mission's map port on the OctoMap tool (sos_cpp octomap_mapper_tool serve)."""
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


def test_missing_tool_is_one_sentence(tmp_path):
    from sos_py.mission.mapport import MapPort, MapPortError
    with pytest.raises(MapPortError, match="not an executable"):
        MapPort((0, 0, 1, 1), tool=str(tmp_path / "nope"))
