"""The floor pipeline's frame-pair schedule and its tracker (floor/pipeline.py, floor/tracker.py),
with a scripted segmenter: what the floor_segmenter node and the lockstep ports both run."""
import math

import numpy as np
import pytest

from sos_py.common.transforms import pose_matrix
from sos_py.floor.objects import FloorDetection
from sos_py.floor.pipeline import Frame, FloorPipeline, PipelineParams
from sos_py.floor.segmenter import SegmentationResult
from sos_py.floor.tracker import BlobTracker


class Scripted:
    """A segmenter that finds the objects at the given map positions (distance from the camera)."""

    def __init__(self, objects):
        self.objects, self.calls = objects, []

    def segment(self, rgb1, rgb2, T_c2_c1, T_base_optical, depth, T_world_base):
        self.calls.append(T_world_base[:2, 3].copy())
        out = []
        for x, y in self.objects:
            d = FloorDetection((0, 0, 2, 2), np.ones((2, 2), bool), np.zeros((0, 2)), 4, 5.0)
            d.world_xy, d.world_cov = np.array([x, y]), np.eye(2) * 0.01
            d.distance_m = float(math.hypot(x - T_world_base[0, 3], y - T_world_base[1, 3]))
            out.append(d)
        return SegmentationResult(out)


def drive(pipe, poses, dt=0.1):
    """Frames at the control period along (x, y, yaw) poses; the updates and rendered frames."""
    ups, renders = [], []

    def frame(k):
        def make():
            renders.append(k)
            return Frame(np.zeros((4, 4, 3), np.uint8), None)
        return make
    for k, (x, y, yaw) in enumerate(poses):
        up = pipe.on_frame(k * dt, pose_matrix(x, y, yaw), frame(k))
        if up is not None:
            ups.append((k, up))
    return ups, renders


def straight(n, v=0.04):
    return [(k * v, 0.0, 0.0) for k in range(n)]


def test_pairs_every_half_metre_with_the_second_frame_two_steps_later():
    seg = Scripted([(3.0, 0.5)])
    pipe = FloorPipeline(seg, np.eye(4))
    ups, renders = drive(pipe, straight(60))       # 2.4 m at 0.4 m/s
    firsts = [k for k, _ in ups]
    assert firsts[0] == 2                           # the first frame is a pair's first frame
    gaps = np.diff(firsts)
    assert all(g in (15, 16, 17) for g in gaps)     # ~0.6 m: considered every 0.3 m, paired after 0.5
    assert len(renders) < 60 / 3                    # frames are made only when needed


def test_turning_on_the_spot_restarts_the_pair_until_the_base_drives():
    pipe = FloorPipeline(Scripted([(2.0, 0.0)]), np.eye(4))
    spin = [(0.0, 0.0, 0.1 * k) for k in range(12)]
    ups, _ = drive(pipe, spin)
    assert ups == [] and pipe.pending
    ups, _ = drive(pipe, spin + [(0.05 * k, 0.0, 1.2) for k in range(1, 5)])
    assert len(ups) == 1


def test_restarts_end_after_max_pair_restarts():
    pipe = FloorPipeline(Scripted([]), np.eye(4), PipelineParams(max_pair_restarts=3))
    drive(pipe, [(0.0, 0.0, 0.0)] * 20)
    assert not pipe.pending


def test_sightings_carry_the_track_right_after_they_joined_it():
    seg = Scripted([(3.0, 0.5), (3.1, 0.52), (6.9, 0.0)])   # two blobs of one object, one out of range
    pipe = FloorPipeline(seg, np.eye(4), PipelineParams(max_range_m=6.5))
    ups, _ = drive(pipe, straight(5))
    (_, up), = ups
    a, b = up.sightings
    assert a.track_id == b.track_id and a.n_views == 1 and b.n_views == 2
    assert a.x == pytest.approx(3.0) and b.x == pytest.approx(3.05)
    assert len(up.result.objects) == 3 and len(pipe.tracker.tracks) == 1


@pytest.mark.parametrize("d,joins", [(0.3, True), (0.4, False)])
def test_tracker_gate(d, joins):
    t = BlobTracker(gate_m=0.35)
    a = t.update((2.0, 1.0), 1e-4, 0, 3.0, 0.0)
    b = t.update((2.0 + d, 1.0), 1e-4, 400, 2.0, 1.0)
    assert (a.id == b.id) == joins


def test_tracker_fuses_by_variance_and_never_drops_a_track():
    t = BlobTracker(first_id=100)
    a = t.update((2.0, 1.0), 0.01, 0, 3.0, 0.0)
    t.update((2.1, 1.0), 0.01, 400, 2.0, 1.0)
    assert a.id == 100 and a.n_views == 2 and a.n_depth_points == 400
    assert a.x == pytest.approx(2.05) and a.var == pytest.approx(0.005)
    for k in range(50):
        t.update((9.0, float(k)), 1e-4, 0, 5.0, 2.0)
    assert 100 in t.tracks and t.next_id == 151
