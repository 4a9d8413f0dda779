"""The mission's near-recognition port on the C++ recognizer (sos_near_classify --serve: the
near_recognizer node's NearPipeline and parameters) with the committed model; scenes rendered by
the simulator. Skips when the tool is not built."""
import math
import subprocess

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


def renders(cls, shots):
    from sos_py.sim.world import render_object_view
    return [render_object_view(cls, d, az) for d, az in shots]


def views(cls, shots):
    """[(cloud, rgb, T_map_sensor)]: what SimPorts gives the port."""
    return [(f.cloud(), f.rgb, f.T_world_optical) for f in renders(cls, shots)]


@pytest.mark.parametrize("cls", ["cup", "tool_pack"])
def test_approach_frames_recognised_with_an_offset_position(port, cls):
    shots = renders(cls, [(1.1, 40.0), (1.0, 45.0), (0.9, 50.0)])
    frames = [(f.cloud(), f.rgb, f.T_world_optical) for f in shots]
    # the far position is off by ~25 cm: the nearest cluster is still the object
    rec = port.recognize(frames, (0.2, -0.15))
    assert rec.label == cls, rec
    assert rec.probability == max(rec.probabilities.values()) and rec.probability > 0.5
    assert len(rec.probabilities) == len(port.classes) >= 20
    assert abs(sum(rec.probabilities.values()) - 1.0) < 1e-3
    assert rec.frames == 3 and rec.n_points > 100
    assert math.hypot(*rec.xy) < 0.1          # the cluster's centroid, map frame, not the ROI
    assert rec.status == "recognized" and not rec.failed
    # the old frame form (sim Frame, T) still works and says the same
    assert port.recognize([(f, f.T_world_optical) for f in shots], (0.2, -0.15)) == rec


def test_nothing_near_the_position_is_none_with_a_message(port):
    (cloud, rgb, T), = views("cup", [(1.5, 0.0)])
    cam = T[:3, 3]
    d = -cam[:2] / np.linalg.norm(cam[:2])
    side = np.array([-d[1], d[0]]) * 0.65            # floor in view, 65 cm beside the cup
    rec = port.recognize([(cloud, rgb, T)], tuple(side))
    assert rec.label is None and rec.probability == 0.0 and rec.xy is None
    assert "no object" in rec.message and rec.status == "no_object" and rec.n_points == 0
    rec = port.recognize([(cloud, rgb, T)], (5.0, 5.0))      # out of view
    assert rec.label is None and "no depth" in rec.message and rec.n_points == 0
    assert rec.status == "no_depth" and not rec.failed


def test_a_blind_camera_could_not_look_and_a_blind_frame_is_skipped(port):
    (cloud, rgb, T), = views("cup", [(1.2, 30.0)])
    nan = np.full_like(cloud, np.nan)
    rec = port.recognize([(nan, rgb, T)], (0.0, 0.0))
    assert rec.status == "could_not_look" and rec.failed and "NaN" in rec.message
    rec = port.recognize([(nan, rgb, T), (cloud, rgb, T)], (0.0, 0.0))
    assert rec.label == "cup" and rec.frames == 1


def test_bad_parameters_stop_the_tool_naming_the_key(tmp_path):
    _tool_or_skip()
    from sos_py.mission.nearport import NearPort, NearPortError
    bad = tmp_path / "near.yaml"
    bad.write_text("roi_radius: 100   # m\n")
    with pytest.raises(NearPortError, match="roi_radius = 100 is outside its range 0.05 - 1"):
        NearPort(params=bad)


def test_missing_and_corrupt_model_are_one_sentence(tmp_path):
    _tool_or_skip()
    from sos_py.mission.nearport import NearPort, NearPortError
    with pytest.raises(NearPortError, match="no near recognizer model"):
        NearPort(tmp_path / "none")
    (tmp_path / "vocabulary.yaml").write_text("garbage: [\n")
    (tmp_path / "classifier.yaml").write_text("%YAML:1.0\n")
    with pytest.raises(NearPortError, match=f"cannot load the model {tmp_path}: .*vocabulary.yaml"):
        NearPort(tmp_path)


@pytest.mark.parametrize("vocabulary, classifier, named", [
    (None, None, "vocabulary.yaml"),                        # an empty folder
    ("garbage: [\n", None, "vocabulary.yaml"),               # corrupt
    ("copy", None, "classifier.yaml"),                      # half a model
    ("copy", "%YAML:1.0\nformat: other\n", "classifier.yaml"),
])
def test_the_tool_names_the_model_file_it_cannot_read(tmp_path, vocabulary, classifier, named):
    """An empty or corrupt model folder: exit 1, one line naming the folder and the file."""
    _tool_or_skip()
    from sos_py.mission.nearport import default_model
    from sos_py.near.tools import tool_path
    if vocabulary == "copy":
        (tmp_path / "vocabulary.yaml").write_text((default_model() / "vocabulary.yaml").read_text())
    elif vocabulary is not None:
        (tmp_path / "vocabulary.yaml").write_text(vocabulary)
    if classifier is not None:
        (tmp_path / "classifier.yaml").write_text(classifier)
    r = subprocess.run([str(tool_path("sos_near_classify")), "--model", str(tmp_path), "--serve"],
                       input="", capture_output=True, text=True)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"{tmp_path}/{named}" in lines[0], r.stderr


def test_frames_through_the_pipe_answer_as_pcd_files(port, tmp_path):
    """A frame through the port's pipe and the same frame as a PCD file are one recognition
    (poses both ways exact in float32, so both parse the same numbers); a short frame stops it."""
    import json

    from sos_py.near.pcd import rotation_to_quaternion, write_pcd
    from sos_py.near.tools import tool_path
    (cloud, rgb, T), = views("tool_pack", [(1.2, 60.0)])
    T = np.asarray(T, float)
    pose = " ".join(repr(float(np.float32(v))) for v in (*T[:3, 3], *rotation_to_quaternion(T[:3, :3])))
    write_pcd(tmp_path / "f.pcd", cloud, rgb, T)
    text = (tmp_path / "f.pcd").read_bytes()
    head, _, body = text.partition(b"VIEWPOINT ")
    (tmp_path / "f.pcd").write_bytes(head + b"VIEWPOINT " + pose.encode() + b"\n" + body.partition(b"\n")[2])
    tool = str(tool_path("sos_near_classify"))
    a = json.loads(subprocess.run([tool, "--model", str(port.model), "--target", "0.05,0,0",
                                   str(tmp_path / "f.pcd")], capture_output=True, text=True, check=True).stdout)
    line = f"0.05,0,0 @1\n{cloud.shape[1]} {cloud.shape[0]} {pose}\n".encode()
    frame = np.ascontiguousarray(cloud, np.float32).tobytes() + np.ascontiguousarray(rgb, np.uint8).tobytes()
    r = subprocess.run([tool, "--model", str(port.model), "--serve"], input=line + frame, capture_output=True)
    b = json.loads(r.stdout.decode().splitlines()[-1])
    assert a["status"] == b["status"] == "recognized" and a["predicted"] == "tool_pack"
    assert (a["probabilities"], a["n_points"], a["n_returns"]) == (b["probabilities"], b["n_points"], b["n_returns"])
    assert a["frames"][0]["crop_points"] == b["frames"][0]["crop_points"]
    r = subprocess.run([tool, "--model", str(port.model), "--serve"], input=line + frame[:1000], capture_output=True)
    assert r.returncode == 1 and b"fewer bytes" in r.stdout and b"out of step" in r.stdout
