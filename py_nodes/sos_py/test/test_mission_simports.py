"""The ground-truth perceptions of the evaluation runs (sos_py.evaluation.ground_truth) on a
small PyBullet world, and the lockstep ports' refusal of an unknown perception."""
import math
import os
from pathlib import Path

import pytest

os.environ.setdefault("SOS_ROOT", str(Path(__file__).resolve().parents[3]))


def test_true_perception_blobs_are_the_objects_in_view_with_their_identity():
    from sos_py.evaluation.ground_truth import TruePerception
    from sos_py.sim.arena import empty_arena
    from sos_py.sim.world import World

    w = World(empty_arena(room=(8.0, 6.0), origin=(-3.0, -3.0)), seed=1)
    try:
        w.set_robot_pose(0.0, 0.0, 0.0)
        ahead = w.add_object("dice", 2.0, 0.0, 0.0)
        w.add_object("cup", 2.5, 0.6, 0.0)
        w.add_object("cup", -2.0, 0.0, 0.0)          # behind the camera: never a blob
        with pytest.raises(ValueError, match="'psychic'"):
            TruePerception(w, "psychic", ["dice"], 6.5, 4.0)
        tp = TruePerception(w, "true_ids", ["dice"], 6.5, 4.0)
        views = tp.detect(w.render(), w.odom_pose(), 0.0)
        assert len(views) == 2
        eps = {tr.id: tp.eps(tr.id)["dice"] for tr, _, _ in views}
        by_ep = sorted(views, key=lambda v: -eps[v[0].id])
        assert eps[by_ep[0][0].id] > 0.9 > 0.1 > eps[by_ep[1][0].id]
        first = by_ep[0][0]
        assert math.hypot(first.x - 2.0, first.y) < 1e-6 and first.n_depth_points > 0
        again = tp.detect(w.render(), w.odom_pose(), 0.1)     # seen again: the same track
        assert {tr.id for tr, _, _ in again} == set(eps) and tp.tracker.tracks[first.id].n_views == 2
        assert tp.track_of[ahead] == first.id
        assert TruePerception(w, "true_blobs", ["dice"], 6.5, 4.0).eps(first.id) is None
    finally:
        w.close()


def test_ports_refuse_an_unknown_perception():
    from sos_py.mission.model import PortError
    from sos_py.mission.simports import SimConfig, SimPorts
    with pytest.raises(PortError, match="perception 'psychic'"):
        SimPorts(None, ["dice"], None, None, None, {}, config=SimConfig(perception="psychic"))
