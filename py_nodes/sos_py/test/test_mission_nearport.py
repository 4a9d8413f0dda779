"""The mission's near-recognition port on the C++ recognizer (sos_near_classify --serve) with
the committed model; scenes rendered by the simulator. Skips when the tool is not built."""
import math

import numpy as np
import pytest


def _tool_or_skip():
    from sos_py.near.tools import ToolError, tool_path
    try:
        tool_path("sos_near_classify")
    except ToolError as e:
        pytest.skip(f"C++ near recognizer not built: {e}")


@pytest.fixture(scope="module")
def port():
    _tool_or_skip()
    from sos_py.mission.nearport import NearPort
    p = NearPort()
    yield p
    p.close()


def views(cls, shots):
    from sos_py.sim.world import render_object_view
    return [(f, f.T_world_optical) for f in (render_object_view(cls, d, az) for d, az in shots)]


@pytest.mark.parametrize("cls", ["cup", "tool_pack"])
def test_approach_frames_recognised_with_an_offset_position(port, cls):
    frames = views(cls, [(1.1, 40.0), (1.0, 45.0), (0.9, 50.0)])
    # the far position is off by ~25 cm: the nearest cluster is still the object
    rec = port.recognize(frames, (0.2, -0.15))
    assert rec.label == cls, rec
    assert rec.probability == max(rec.probabilities.values()) and rec.probability > 0.5
    assert len(rec.probabilities) == len(port.classes) >= 20
    assert abs(sum(rec.probabilities.values()) - 1.0) < 1e-3
    assert rec.frames == 3 and rec.n_points > 100
    assert math.hypot(*rec.xy) < 0.1          # the cluster's centroid, map frame, not the ROI


def test_nothing_near_the_position_is_none_with_a_message(port):
    (f, T), = views("cup", [(1.5, 0.0)])
    cam = T[:3, 3]
    d = -cam[:2] / np.linalg.norm(cam[:2])
    side = np.array([-d[1], d[0]]) * 0.65            # floor in view, 65 cm beside the cup
    rec = port.recognize([(f, T)], tuple(side))
    assert rec.label is None and rec.probability == 0.0 and rec.xy is None
    assert "no object" in rec.message
    rec = port.recognize([(f, T)], (5.0, 5.0))      # out of view
    assert rec.label is None and "no depth" in rec.message and rec.n_points == 0


def test_missing_and_corrupt_model_are_one_sentence(tmp_path):
    _tool_or_skip()
    from sos_py.mission.nearport import NearPort, NearPortError
    with pytest.raises(NearPortError, match="no near recognizer model"):
        NearPort(tmp_path / "none")
    (tmp_path / "vocabulary.yaml").write_text("garbage: [\n")
    (tmp_path / "classifier.yaml").write_text("%YAML:1.0\n")
    with pytest.raises(NearPortError, match="cannot load the model"):
        NearPort(tmp_path)
