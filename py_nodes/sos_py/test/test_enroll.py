"""Enrollment: a simulated capture bag -> catalogue entry, far GMM, near model, VOP; bad
captures get a clear error and leave the catalogue unchanged."""
import json
import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))

from sos_py import catalogue as C  # noqa: E402
from sos_py.enroll.segment import angle_gaps  # noqa: E402
from sos_py.sim.capture import capture_poses  # noqa: E402

rosbag = pytest.importorskip("rosbag")


def _tools_built() -> bool:
    from sos_py.near.tools import ToolError, tool_path
    try:
        return tool_path("sos_near_train").exists() and tool_path("sos_near_bench").exists()
    except (ToolError, RuntimeError):
        return False


@pytest.mark.parametrize("az, gaps", [
    (np.arange(0, 360, 10), []),
    (np.arange(0, 120, 10), [(120.0, 360.0)]),
    ([5, 95, 185, 275], [(30.0, 90.0), (120.0, 180.0), (210.0, 270.0), (300.0, 360.0)]),
    ([350, 10, 40], [(60.0, 330.0)]),
    ([], [(0.0, 360.0)]),
])
def test_angle_gaps(az, gaps):
    assert angle_gaps(az, 30.0) == gaps


def test_capture_path_covers_circle_and_pass():
    poses = capture_poses(40)
    r = np.array([math.hypot(x, y) for x, y, _, _ in poses])
    circ = np.array([p[3] == "circle" for p in poses])
    assert 0.79 <= r[circ].min() and r[circ].max() <= 1.51 and r[~circ].max() == pytest.approx(5.0)
    assert r[~circ].min() == pytest.approx(3.0)
    az = [math.degrees(math.atan2(y, x)) % 360 for x, y, _, ph in poses if ph == "circle"]
    assert angle_gaps(az) == []
    assert angle_gaps([math.degrees(math.atan2(y, x)) % 360 for x, y, _, ph in capture_poses(40, 120.0)
                       if ph == "circle"]) == [(120.0, 360.0)]
    for x, y, yaw, _ in poses:                     # the base faces the object at the origin
        assert math.cos(yaw - math.atan2(-y, -x)) == pytest.approx(1.0)


@pytest.fixture(scope="module")
def capture(tmp_path_factory):
    from sos_py.sim.capture import record_capture
    path = tmp_path_factory.mktemp("capture") / "mug.bag"
    cap = record_capture("mug", path, duration_s=8.0, fps=2.0, log=lambda *a: None)
    assert cap.frames == 16
    return path


def _enroll(name, bag, root, *extra):
    from sos_py.enroll.cli import main
    return main([name, "--bag", str(bag), "--catalogue", str(root), "--near-views", "4",
                 "--near-classes", "cup,dice", *extra])


@pytest.mark.skipif(not _tools_built(), reason="the C++ near tools are not built")
def test_enroll_from_a_simulated_capture(capture, tmp_path, monkeypatch, capsys):
    root = tmp_path / "objects"
    assert _enroll("my_mug", capture, root, "--json", str(tmp_path / "rep.json")) == 0
    out = capsys.readouterr().out
    assert "enrolled 'my_mug'" in out and "far" in out and "vop" in out
    rep = json.loads((tmp_path / "rep.json").read_text())
    assert rep["views"] >= 12 and rep["far"]["views"] > rep["views"] and rep["near"]["held_out"] >= 2
    # the look-alike group is the far model's best confusion (cup's 'white' on the ideal camera's
    # model, none on the realistic one's) or a group of its own: never an unknown group
    groups = set(C.reload().groups()) | {"enrolled_my_mug"}
    assert rep["sim_class"] == "mug" and rep["group"] in groups
    monkeypatch.setenv("SOS_CATALOGUE", str(root))
    cat = C.reload()
    try:
        assert cat.get("my_mug").source == "enrolled"
        from sos_py.mission.models import load_far_model, load_vops
        from sos_py.mission.nearport import default_model
        far, path = load_far_model()
        assert path == root / "_models" / "far.npz" and "my_mug" in far.objects and "mug" in far.objects
        assert "my_mug" in json.loads((default_model() / "train.json").read_text())["classes"]
        vops, src = load_vops(["my_mug"])
        assert src["my_mug"].startswith("trained") and vops["my_mug"].provenance["kind"] == "enrolled"
        h, w = 0.095, 0.12            # the mug's height and its size with the handle, roughly
        size = cat.get("my_mug").size
        assert abs(size[2] - h) < 0.02 and max(size) < w
        # a second enrollment under a taken name is refused, and nothing changes
        before = sorted(p.name for p in root.rglob("*"))
        assert _enroll("my_mug", capture, root) == 1
        assert "already in the catalogue" in capsys.readouterr().err
        assert sorted(p.name for p in root.rglob("*")) == before
    finally:
        monkeypatch.delenv("SOS_CATALOGUE")
        C.reload()


def test_bag_without_depth_is_refused(capture, tmp_path, capsys):
    bad = tmp_path / "nodepth.bag"
    with rosbag.Bag(str(capture)) as src, rosbag.Bag(str(bad), "w") as dst:
        for topic, msg, t in src.read_messages():
            if "depth" not in topic:
                dst.write(topic, msg, t)
    root = tmp_path / "objects"
    assert _enroll("thing", bad, root) == 1
    err = capsys.readouterr().err
    assert "no /camera/depth_registered/image_raw" in err and "catalogue is unchanged" in err
    assert not root.exists() or not any(root.glob("*/object.json"))


def test_object_never_centred_is_refused(tmp_path, capsys):
    from sos_py.sim.record_bag import record
    bag = tmp_path / "drive.bag"
    record(bag, seed=1, frames=4, frame_dt=0.5)          # a straight drive: headings never meet
    assert _enroll("thing", bag, tmp_path / "objects") == 1
    assert "never centred" in capsys.readouterr().err
    assert not (tmp_path / "objects").exists() or not any((tmp_path / "objects").glob("*/object.json"))


def test_taken_builtin_name_is_refused_before_reading(tmp_path, capsys):
    assert _enroll("mug", tmp_path / "none.bag", tmp_path / "objects") == 1
    assert "already in the catalogue (builtin)" in capsys.readouterr().err


@pytest.mark.parametrize("rgb, depth, pairs", [
    ([0, 100_000_000], [0, 100_000_000], [(0, 0), (100_000_000, 100_000_000)]),     # the simulator
    ([0, 33_000_000], [4_000_000, 37_500_000], [(0, 4_000_000), (33_000_000, 37_500_000)]),  # a driver
    ([0, 33_000_000], [20_000_000], [(33_000_000, 20_000_000)]),           # 20 ms off: not a frame
    ([0], [], []),
])
def test_pair_stamps(rgb, depth, pairs):
    from sos_py.enroll.bag import pair_stamps
    assert pair_stamps(rgb, depth) == pairs
