"""Mission reports: scoring against ground truth, Markdown, the path picture, bag round trip."""
import json

import pytest

from sos_py.mission.model import Event, Found
from sos_py.report.summary import markdown, missed, path_by_activity, score

TRUTH = [{"id": 1, "class_name": "shampoo_bottle", "x": 2.0, "y": 1.0, "yaw": 0.0},
         {"id": 2, "class_name": "cookie_pack", "x": 4.0, "y": -1.0, "yaw": 1.0},
         {"id": 3, "class_name": "soda_can", "x": 4.1, "y": 1.5, "yaw": 0.0}]


def test_score_marks_right_and_wrong_claims():
    found = [{"query": "shampoo_bottle", "x": 2.1, "y": 1.05},     # right object, 11 cm off
             {"query": "cookie_pack", "x": 4.05, "y": 1.45}]       # claimed the soda can
    s = score(found, TRUTH, ["shampoo_bottle", "cookie_pack"])
    assert [f["correct"] for f in found] == [True, False]
    assert found[1]["truth_class"] == "soda_can"
    assert s == {"recovered_all": False, "n_correct": 1, "false_claims": 1, "object_accuracy": 0.5}


def test_score_claim_far_from_any_object_is_wrong():
    found = [{"query": "shampoo_bottle", "x": 3.0, "y": 1.0}]
    s = score(found, TRUTH, ["shampoo_bottle"])
    assert not found[0]["correct"] and found[0]["truth_id"] is None
    assert s["false_claims"] == 1 and not s["recovered_all"]


def test_markdown_lists_finds_and_missing():
    found = [{"query": "shampoo_bottle", "object_id": 4, "x": 2.0, "y": 1.0, "probability": 0.9,
              "how": "viewpoint", "distance_m": 3.2, "correct": True, "truth_class": "shampoo_bottle"}]
    rep = {"queries": ["shampoo_bottle", "cookie_pack"], "strategy": "full", "seed": 1, "status": "budget",
           "message": "m", "recovered_all": False, "n_correct": 1, "false_claims": 0, "path_length_m": 3.2,
           "sim_s": 20.0, "wall_s": 5.0, "found": found, "events": [Event("plan", "x").to_dict()]}
    md = markdown(rep)
    assert "| shampoo_bottle | 4 |" in md and "Not found: cookie_pack." in md


def test_missed_queries_are_explained_from_the_tracks_near_the_true_object():
    truth = [dict(t, role="query") for t in TRUTH[:2]] + [dict(TRUTH[2], role="clutter")]
    rep = {"queries": ["shampoo_bottle", "cookie_pack"], "strategy": "full", "seed": 1, "status": "budget",
           "message": "m", "recovered_all": False, "n_correct": 0, "false_claims": 1, "path_length_m": 9.0,
           "sim_s": 20.0, "wall_s": 5.0, "events": [], "truth": truth,
           # the cookie pack claimed on the soda can: a false claim is a miss too
           "found": [{"query": "cookie_pack", "object_id": 8, "x": 4.1, "y": 1.5, "probability": 0.7,
                      "how": "direct", "distance_m": 2.0, "correct": False, "truth_class": "soda_can"}],
           "blobs": [{"id": 7, "n_views": 6, "eps": {"shampoo_bottle": 0.01}, "nearest_truth": 1, "nearest_m": 0.3,
                      "far_scores": [[0.0, 0.2], [0.9, 0.1]]},
                     {"id": 8, "n_views": 2, "eps": {}, "nearest_truth": 3, "nearest_m": 0.05, "far_scores": []},
                     {"id": 9, "n_views": 1, "eps": {}, "nearest_truth": 1, "nearest_m": 0.9, "far_scores": []}],
           "visits": [{"object_id": 7, "label": "soda_can", "prob": 0.8, "n_points": 300, "how": "direct"}]}
    m = {r["query"]: r for r in missed(rep)}
    assert set(m) == {"shampoo_bottle", "cookie_pack"}
    (t,) = m["shampoo_bottle"]["tracks"]          # blob 9 lies 0.9 m away: another object
    assert t["blob"] == 7 and t["mean_far_score"] == pytest.approx(0.45) and t["looks"] == [("soda_can", 0.8, 300, "direct")]
    assert m["cookie_pack"]["tracks"] == []
    md = markdown(rep)
    assert "blob 7, 0.30 m off, 6 far views, EP 0.01" in md
    assert "cookie_pack (true object 2 at (4.00, -1.00)): never detected from far" in md


def test_path_by_activity_splits_the_path_at_each_navigation_intent():
    truth = [dict(t, role="query") for t in TRUTH[:2]] + [dict(TRUTH[2], role="clutter")]

    def ev(phase, msg, at, **data):
        return {"phase": phase, "message": msg, "t": at, "path_length_m": at, "data": data}
    rep = {"queries": ["shampoo_bottle", "cookie_pack"], "truth": truth, "path_length_m": 12.0,
           "blobs": [{"id": 5, "nearest_truth": 3, "nearest_m": 0.1},     # the soda can
                     {"id": 6, "nearest_truth": 1, "nearest_m": 0.2}],    # the shampoo
           "events": [ev("explore", "looking around from the start", 0.0, look_around=True),
                      ev("detect", "detect from far", 1.0),
                      ev("navigate", "to viewpoint 1 for object(s) 5", 1.0, object_ids=[5]),
                      ev("recognize", "object 5: not a query", 4.0),
                      ev("explore", "closest frontier: view pose (1, 2)", 4.5, goal=[1.0, 2.0, 0.0]),
                      ev("explore", "map explored: searching the floor not yet seen", 5.0),   # no goal
                      ev("navigate", "could not reach (1, 2)", 6.0),       # no intent: still exploring
                      ev("navigate", "to viewpoint 2 for object(s) 5, 6", 7.0, object_ids=[5, 6]),
                      ev("done", "succeeded", 11.0)]}
    a = path_by_activity(rep)
    assert a == {"look_around": 1.0, "explore": 2.5, "to_queries": 5.0, "to_others": 3.5}
    assert sum(a.values()) == pytest.approx(rep["path_length_m"])


def test_path_picture(tmp_path):
    pytest.importorskip("matplotlib")
    from sos_py.report.draw import draw_mission
    out = tmp_path / "path.png"
    visits = [{"pose": [1.0, 1.0, 0.0], "xy": [2.0, 1.0], "label": "shampoo_bottle", "prob": 0.9, "found": True}]
    draw_mission(out, (-1, -3, 8, 3), [{"kind": "table", "x": 5, "y": 2, "yaw": 0.3, "size": [0.8, 1.2, 0.7]}],
                 TRUTH, [(0, 0, 0), (1, 1, 0)], visits, [{"x": 2.0, "y": 1.0, "correct": True}],
                 ["shampoo_bottle"], None, "t")
    import cv2
    img = cv2.imread(str(out))
    assert img is not None and img.shape[0] > 400 and img.std() > 10


def test_bag_round_trip(tmp_path):
    pytest.importorskip("rosbag")
    try:
        import sos_msgs.msg  # noqa: F401
    except ImportError:
        pytest.skip("sos_msgs is not built (run ./sos setup)")
    import numpy as np

    from sos_py.mission.record import BagRecorder
    from sos_py.nav.grid import Grid
    from sos_py.report.inspect import read_bag, rebuild
    from types import SimpleNamespace
    bag = tmp_path / "m.bag"
    rec = BagRecorder(bag)
    g = Grid(np.zeros((20, 30), np.int8), 0.1, -1.0, -1.0)
    rec.grid_fn, rec.path_fn = (lambda: g), (lambda: [(0, 0, 0), (1, 0, 0)])
    rec.string("/mission/meta", {"strategy": "full", "seed": 3, "queries": ["shampoo_bottle"]}, 0.0)
    rec.truth([SimpleNamespace(id=1, class_name="shampoo_bottle", x=2.0, y=1.0, yaw=0.0, size=(0.05, 0.05, 0.2))])
    # every mission starts with a "detect" status: the path is counted from there
    rec.event(Event("detect", "mission: find shampoo_bottle", 0.0, 0.0), "full", ["shampoo_bottle"], [], 900.0)
    rec.pose((0.0, 0.0, 0.0), 0.5)
    rec.pose((1.0, 0.0, 0.0), 3.0)
    f = Found("shampoo_bottle", 7, 2.05, 1.0, 0.8, "viewpoint", 1.0, 3.0)
    rec.event(Event("recognize", "found shampoo_bottle", 3.0, 1.0, {"found": True}), "full",
              ["shampoo_bottle"], [f], 900.0)
    rec.event(Event("done", "succeeded: found all 1 queries", 3.5, 1.0), "full", ["shampoo_bottle"], [f], 900.0)
    rec.close(3.5)
    rep = rebuild(read_bag(bag))
    assert rep["strategy"] == "full" and rep["recovered_all"] is True
    assert rep["found"][0]["correct"] and abs(rep["path_length_m"] - 1.0) < 1e-6
    assert rep["status"] == "succeeded"
    json.dumps(rep)


def test_mission_bench_summary_means_the_path_by_activity():
    from sos_py.mission.bench import summarize, table
    base = {"strategy": "full", "seed": 1, "recovered_all": True, "object_accuracy": 1.0, "false_claims": 0,
            "sim_s": 10.0, "wall_s": 5.0}
    trials = [dict(base, trial=0, path_length_m=10.0,
                   path_by_activity={"look_around": 1.0, "explore": 4.0, "to_queries": 5.0, "to_others": 0.0}),
              dict(base, trial=1, path_length_m=20.0,
                   path_by_activity={"look_around": 1.0, "explore": 8.0, "to_queries": 5.0, "to_others": 6.0}),
              {"strategy": "full", "seed": 2, "trial": 0, "error": "RuntimeError: x"}]
    s = summarize(trials, ["full"])["full"]
    assert s["trials"] == 2 and s["errors"] == 1 and s["path_length_m_mean"] == 15.0
    assert s["path_by_activity_m_mean"] == {"look_around": 1.0, "explore": 6.0, "to_queries": 5.0, "to_others": 3.0}
    assert "| full | 1.00 | 6.00 | 5.00 | 3.00 |" in table({"full": s})


def test_inspect_reads_a_bag_cut_short_from_a_reindexed_copy(tmp_path, capsys):
    # a recording killed before it closed has no index: "Unindexed bag" was all it said
    try:
        import rosbag
        from nav_msgs.msg import Odometry
        from sos_msgs.msg import MissionStatus
    except ImportError:
        pytest.skip("sos_msgs is not built (run ./sos setup)")
    import rospy

    from sos_py.report.inspect import main
    bag = tmp_path / "cut.bag"
    with rosbag.Bag(str(bag), "w", chunk_threshold=2048) as b:
        for k in range(200):
            t = rospy.Time.from_sec(1.0 + 0.1 * k)
            o = Odometry()
            o.header.stamp, o.pose.pose.position.x, o.pose.pose.orientation.w = t, 0.01 * k, 1.0
            b.write("/odom", o, t)
            if k % 20 == 0:
                b.write("/mission/status", MissionStatus(phase="detect", message=f"step {k}", strategy="full",
                                                         queries=["cup"], elapsed_s=0.1 * k), t)
    data = bag.read_bytes()
    bag.write_bytes(data[:int(len(data) * 0.7)])
    with pytest.raises(rosbag.ROSBagUnindexedException):
        rosbag.Bag(str(bag))
    before = bag.read_bytes()
    assert main([str(bag), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "has no index" in err and f"rosbag reindex {bag}" in err
    rep = json.loads((tmp_path / "out" / "report.json").read_text())
    assert len(rep["path"]) > 50 and rep["strategy"] == "full"
    assert bag.read_bytes() == before                    # the user's file is left as it was
