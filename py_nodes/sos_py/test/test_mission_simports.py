"""Pieces of the simulator ports that need no simulator: the interim grid mapper, the tracker."""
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
