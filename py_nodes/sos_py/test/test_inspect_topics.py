"""One recording, one reader: record.launch records the topics of mission/topics.py, ./sos demo's
bag uses their names, and ./sos inspect reads them (and older demo bags' names), a bag still
being recorded included."""
import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path
from types import SimpleNamespace

import pytest

from sos_py.mission.topics import LEGACY, REPORT_TOPICS, VIEW_TOPICS, bag_name, canonical

LAUNCH = Path(__file__).resolve().parents[3] / "src" / "sos_bringup" / "launch" / "record.launch"


def _recorded_topics(camera="camera"):
    root = ET.parse(LAUNCH).getroot()
    node = next(n for n in root.iter("node") if n.get("pkg") == "rosbag")
    args = node.get("args").replace("$(arg camera)", camera).split()
    return [a for a in args[args.index("--lz4") + 1:]]


def test_record_launch_records_the_report_and_view_topics_and_nothing_else():
    recorded = _recorded_topics()
    assert len(recorded) == len(set(recorded)), "a topic recorded twice"
    assert set(recorded) == set(REPORT_TOPICS) | set(VIEW_TOPICS)


@pytest.mark.parametrize("old, new", sorted(LEGACY.items()))
def test_older_names_read_as_todays(old, new):
    assert canonical(old) == new and canonical(new.lstrip("/")) == new and bag_name(new) == new


def _mission_bag(path, legacy=False):
    """A small mission as ./sos demo writes it (BagRecorder), optionally under the older names."""
    import numpy as np

    from sos_py.mission.model import Event, Found, MissionResult
    from sos_py.mission.record import BagRecorder
    from sos_py.nav.grid import Grid
    from sos_py.near.answer import recognition
    rec = BagRecorder(path)
    g = Grid(np.zeros((20, 30), np.int8), 0.1, -1.0, -1.0)
    rec.grid_fn, rec.path_fn = (lambda: g), (lambda: [(0, 0, 0), (1, 0, 0)])
    rec.string("/mission/meta", {"strategy": "full", "seed": 3, "queries": ["shampoo_bottle", "cup"]}, 0.0)
    rec.truth([SimpleNamespace(id=1, class_name="shampoo_bottle", x=2.0, y=1.0, yaw=0.0, size=(0.05, 0.05, 0.2))])
    q = ["shampoo_bottle", "cup"]
    rec.event(Event("detect", "mission: find shampoo_bottle, cup", 0.5, 0.0), "full", q, [], 900.0)
    for k in range(11):
        rec.pose((0.1 * k, 0.0, 0.0), 0.5 + 0.25 * k)
    rec.pose((5.0, 5.0, 0.0), 9.0)          # after the mission's end: not its path
    f = Found("shampoo_bottle", 7, 2.05, 1.0, 0.8, "viewpoint", 1.0, 3.0)
    rec.recognition(7, (2.0, 1.0), recognition("recognized", ["shampoo_bottle", "cup"], [0.8, 0.2], 300, 500,
                                               1, 1, (2.05, 1.0), ""), 3.0)
    rec.event(Event("recognize", "found shampoo_bottle", 3.0, 1.0, {"found": True}), "full", q, [f], 900.0)
    rec.event(Event("done", "budget: path budget used; found 1/2 in 1.0 m", 3.5, 1.0), "full", q, [f], 900.0)
    rec.string("/mission/report", MissionResult("budget", "path budget used", "full", q, [f], 1.0, 3.5, 1, 1,
                                                []).to_dict(), 3.5)
    rec.close(3.5)
    if legacy:
        import rosbag
        old = {v: k for k, v in LEGACY.items()}
        moved = path.with_name("legacy.bag")
        with rosbag.Bag(str(path)) as src, rosbag.Bag(str(moved), "w") as dst:
            for topic, msg, t in src.read_messages():
                dst.write(old.get(topic, topic), msg, t)
        return moved
    return path


def _need_msgs():
    try:
        import rosbag  # noqa: F401
        import sos_msgs.msg  # noqa: F401
    except ImportError:
        pytest.skip("sos_msgs is not built (run ./sos setup)")


def test_demo_bag_uses_the_documented_names(tmp_path):
    _need_msgs()
    import rosbag
    with rosbag.Bag(str(_mission_bag(tmp_path / "m.bag"))) as b:
        topics = set(b.get_type_and_topic_info().topics)
    documented = {bag_name(t) for t in list(REPORT_TOPICS) + list(VIEW_TOPICS)} | {"/path"}
    assert topics <= documented, f"undocumented: {sorted(topics - documented)}"
    assert {"/mission/meta", "/mission/status", "/mission/found", "/mission/report", "/recognitions",
            "/odom", "/map", "/sim_ground_truth/objects"} <= topics


@pytest.mark.parametrize("legacy", [False, True], ids=["todays_names", "older_demo_names"])
def test_inspect_rebuilds_the_mission_from_either_name_set(tmp_path, legacy):
    _need_msgs()
    from sos_py.report.inspect import read_bag, rebuild
    rep = rebuild(read_bag(_mission_bag(tmp_path / "m.bag", legacy)))
    assert rep["status"] == "budget" and rep["strategy"] == "full"
    assert [(f["query"], f["x"], f["y"]) for f in rep["found"]] == [("shampoo_bottle", 2.05, 1.0)]
    assert rep["found"][0]["distance_m"] == 1.0 and rep["found"][0]["t"] == 3.0
    assert [e["phase"] for e in rep["events"]] == ["detect", "recognize", "done"]
    assert abs(rep["path_length_m"] - 1.0) < 1e-6         # the pose after "done" is not counted
    assert rep["recognitions"] == 1 and rep["visits"][0]["found"]
    assert rep["n_correct"] == 1 and rep["recovered_all"] is False
    assert rep["recorded_report"]["path_length_m"] == 1.0
    json.dumps(rep)


def test_inspect_reads_a_bag_still_being_recorded_with_a_warning(tmp_path, capsys):
    # rosbag record writes NAME.bag.active, with no index until it closes
    _need_msgs()
    import rosbag
    import rospy
    from nav_msgs.msg import Odometry

    from sos_msgs.msg import MissionStatus
    from sos_py.report.inspect import main
    active = tmp_path / "live.bag.active"
    b = rosbag.Bag(str(tmp_path / "writing.bag"), "w", chunk_threshold=1024)
    for k in range(100):
        t = rospy.Time.from_sec(1.0 + 0.1 * k)
        o = Odometry()
        o.header.stamp, o.pose.pose.position.x, o.pose.pose.orientation.w = t, 0.01 * k, 1.0
        b.write("/odom", o, t)
        if k % 10 == 0:
            s = MissionStatus(phase="navigate", message=f"step {k}", strategy="full", queries=["cup"],
                              elapsed_s=0.1 * k, distance_m=0.01 * k)
            s.header.stamp = t
            b.write("/mission/status", s, t)
    b._file.flush()
    shutil.copyfile(tmp_path / "writing.bag", active)     # the file as it is while still open
    b.close()
    before = active.read_bytes()
    assert main([str(active), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "warning:" in err and "still being recorded" in err
    rep = json.loads((tmp_path / "out" / "report.json").read_text())
    assert rep["status"].startswith("incomplete") and len(rep["events"]) >= 5 and len(rep["path"]) > 40
    assert active.read_bytes() == before                  # the user's file is left as it was
