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


class _SlowWorld:
    """odom_pose / render only: a base that creeps forward (or turns) a little per step."""

    def __init__(self, dx=0.0, dyaw=0.0):
        self.pose = [0.0, 0.0, 0.0]
        self.dx, self.dyaw, self.n = dx, dyaw, 0

    def odom_pose(self):
        return tuple(self.pose)

    def render(self):
        self.n += 1
        return f"frame{self.n}"

    def step(self):
        self.pose[0] += self.dx
        self.pose[2] += self.dyaw


def _pair_ports(world):
    from sos_py.mission.simports import SimConfig, SimPorts
    p = SimPorts.__new__(SimPorts)           # only the frame-pair logic: no simulator, no nodes
    p.w, p.cfg, p.pairs = world, SimConfig(), []
    p.detect = lambda f1, pose1, f2, pose2: p.pairs.append((f1, pose1, pose2))
    p._pending, p._pend_tries = (world.render(), world.odom_pose()), 0
    return p


def test_a_slow_start_keeps_the_first_frame_until_the_baseline_is_long_enough():
    # 5 mm per control period: after two periods 1 cm, short of the 2 cm baseline. Restarting
    # the pair then (as on a turn) never let a slow leg detect: the look-around's start heading
    w = _SlowWorld(dx=0.005)
    p = _pair_ports(w)
    for _ in range(8):
        w.step()
        p._after_step()
    assert len(p.pairs) == 1
    f1, pose1, pose2 = p.pairs[0]
    assert f1 == "frame1" and pose1 == (0.0, 0.0, 0.0)
    assert pose2[0] >= p.cfg.pair_min_m - 1e-9


def test_turning_on_the_spot_starts_the_pair_again():
    w = _SlowWorld(dyaw=0.15)
    p = _pair_ports(w)
    for _ in range(4):
        w.step()
        p._after_step()
    assert p.pairs == []
    assert p._pending[0] != "frame1"         # the first frame no longer overlaps: a fresh one
