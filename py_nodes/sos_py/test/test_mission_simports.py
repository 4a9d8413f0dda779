"""Pieces of the simulator ports: the interim grid mapper, the tracker (no simulator), and the
ground-truth perception of the evaluation runs (a small PyBullet world)."""
import math

import numpy as np

from sos_py.mission.simports import BlobTracker, GridMapper


def test_mapper_free_along_rays_occupied_at_returns():
    m = GridMapper((-1.0, -2.0, 5.0, 2.0), resolution=0.05, stride=1)
    # an identity "optical" frame at 0.4 m height: points given directly in the map frame
    pts = []
    for y in np.linspace(-0.5, 0.5, 21):
        pts.append([3.0, y, 0.3])          # a wall-like obstacle at x = 3 m
        pts.append([2.0, y, 0.0])          # floor returns
    cloud = np.array(pts, float).reshape(-1, 1, 3)
    T = np.eye(4)
    T[2, 3] = 0.0
    for _ in range(2):
        m.insert(cloud, T)
    g = m.grid()
    r, c = int((0.0 + 2.0) / 0.05), int((3.0 + 1.0) / 0.05)
    assert g.data[r, c] == 100                      # the obstacle
    assert g.data[r, int((1.5 + 1.0) / 0.05)] == 0  # seen through: free
    assert g.data[int((1.9 + 2.0) / 0.05), int((4.5 + 1.0) / 0.05)] == -1   # never seen


def test_tracker_joins_nearby_views_and_separates_objects():
    t = BlobTracker(gate_m=0.35)
    a = t.update((2.0, 1.0), 0.01, 0, 3.0, 0.0)
    b = t.update((2.1, 1.05), 0.01, 400, 2.0, 1.0)
    c = t.update((3.5, 1.0), 0.01, 0, 3.0, 1.0)
    assert a.id == b.id != c.id
    assert t.tracks[a.id].n_views == 2 and t.tracks[a.id].n_depth_points == 400
    assert abs(t.tracks[a.id].x - 2.05) < 1e-6


def test_true_perception_blobs_are_the_objects_in_view_with_their_identity():
    import os
    from pathlib import Path

    import pytest
    os.environ.setdefault("SOS_ROOT", str(Path(__file__).resolve().parents[3]))
    from sos_py.mission.simports import PortError, SimConfig, SimPorts
    from sos_py.sim.arena import empty_arena
    from sos_py.sim.world import World

    w = World(empty_arena(room=(8.0, 6.0), origin=(-3.0, -3.0)), seed=1)
    try:
        w.set_robot_pose(0.0, 0.0, 0.0)
        ahead = w.add_object("dice", 2.0, 0.0, 0.0)
        w.add_object("cup", 2.5, 0.6, 0.0)
        w.add_object("cup", -2.0, 0.0, 0.0)          # behind the camera: never a blob
        with pytest.raises(PortError, match="perception 'psychic'"):
            SimPorts(w, ["dice"], recognizer=object(), config=SimConfig(perception="psychic"))
        ports = SimPorts(w, ["dice"], recognizer=object(), config=SimConfig(perception="true_ids"))
        assert ports.blobs() == []                  # the first detection waits for a frame pair
        ports.detect(None, None, w.render(), w.odom_pose())
        blobs = ports.blobs()
        assert len(blobs) == 2
        by_ep = sorted(blobs, key=lambda b: -b.eps["dice"])
        assert by_ep[0].eps["dice"] > 0.9 > 0.1 > by_ep[1].eps["dice"]
        assert math.hypot(by_ep[0].x - 2.0, by_ep[0].y) < 1e-6 and by_ep[0].n_depth_points > 0
        first = by_ep[0].id
        ports.detect(None, None, w.render(), w.odom_pose())     # seen again: the same track
        again = {b.id: b for b in ports.blobs()}
        assert set(again) == {b.id for b in blobs} and again[first].n_views == 2
        assert ahead in ports._true_tracks
    finally:
        w.close()
