"""sos_py.near.answer.recognition: each status of the near recognizer as the mission reads it."""
import pytest

from sos_py.common.wire import f32

from sos_py.near.answer import recognition

CLASSES = ["cup", "mug", "soda_can"]


def test_recognized_is_the_best_over_every_class():
    r = recognition("recognized", CLASSES, [0.2, 0.7, 0.1], 812, 900, 3, 4, (1.0, 2.0, 0.05))
    # probabilities as Recognize's float32 fields carry them, in both stacks
    assert (r.label, r.probability, r.n_points, r.frames, r.xy) == ("mug", f32(0.7), 812, 3, (1.0, 2.0))
    assert r.probabilities == {"cup": f32(0.2), "mug": f32(0.7), "soda_can": f32(0.1)}
    assert not r.failed and r.status == "recognized" and r.message == ""
    tie = recognition("recognized", CLASSES, [0.4, 0.4, 0.2], 500, 500, 1, 1, (0, 0))
    assert tie.label == "cup"                     # the first of equals, as sos::near argmax


@pytest.mark.parametrize("status, n_points, n_returns, seen, failed", [
    ("no_object", 0, 0, 0, False),                # the place is empty: no return above the floor
    ("no_object", 0, 240, 240, False),            # returns, no small object (a leg, a wall)
    ("no_object", 35, 60, 35, False),             # a cluster too small to describe
    ("no_depth", 0, 120, 0, False),               # not in view: no returns counted
    ("could_not_look", 0, 0, 0, True),            # no usable cloud: no evidence
    ("error", 0, 0, 0, True),                     # no model, bad request
])
def test_no_recognition(status, n_points, n_returns, seen, failed):
    r = recognition(status, CLASSES, [], n_points, n_returns, 0, 4, None, "why")
    assert r.label is None and r.probability == 0.0 and r.xy is None and r.probabilities == {}
    assert (r.n_points, r.failed, r.status, r.frames, r.message) == (seen, failed, status, 4, "why")


@pytest.mark.parametrize("status, probs, centroid", [
    ("teapot", [0.5, 0.5, 0.0], (0, 0)), ("recognized", [], (0, 0)), ("recognized", [1, 0, 0], None)])
def test_malformed_answers_are_errors(status, probs, centroid):
    r = recognition(status, CLASSES, probs, 10, 10, 1, 1, centroid, "m")
    assert r.failed and r.status == "error" and r.label is None
