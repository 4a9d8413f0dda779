#!/usr/bin/env python3
"""rostest: a live mission recorded by record.launch reads back through ./sos inspect as the
executive reported it: the same queries found at the same positions, the same phases, the same
path length. The bag is read while still open (NAME.bag.active, with a warning) and once closed."""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

import actionlib
import rosnode
import rospy
import rostest
from std_msgs.msg import String

from sos_msgs.msg import FindObjectsAction, FindObjectsGoal
from sos_py.ros.trial import Stalled, wait_result

PLACE_M = 1e-4          # positions travel as float64: they must be the executive's own
PATH_M = 0.05           # the executive sums the odometry it received, inspect the odometry recorded


def inspect(bag: Path) -> tuple[dict, str]:
    """./sos inspect as a user runs it: its report.json and what it said on stderr."""
    with tempfile.TemporaryDirectory(prefix="sos_record_inspect_") as out:
        run = subprocess.run([sys.executable, "-m", "sos_py.cli", "inspect", str(bag), "--out", out],
                             capture_output=True, text=True, timeout=300, env=dict(os.environ))
        if run.returncode != 0:
            raise AssertionError(f"./sos inspect {bag} failed ({run.returncode}): {run.stderr[-2000:]}")
        return json.loads((Path(out) / "report.json").read_text()), run.stderr


class RecordInspect(unittest.TestCase):
    def test_inspect_of_the_recording_gives_the_live_report(self):
        bag = Path(rospy.get_param("~bag"))
        reports = []
        rospy.Subscriber("mission/report", String, lambda m: reports.append(json.loads(m.data)), queue_size=2)
        client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(180)), "no find_objects action server")
        client.send_goal(FindObjectsGoal(queries=rospy.get_param("~queries").split(","), strategy="full",
                                         time_budget_s=900.0))
        try:
            wait_result(client, 400.0)
        except (Stalled, TimeoutError) as e:
            self.fail(str(e))
        res = client.get_result()
        end = time.monotonic() + 10.0
        while not reports and time.monotonic() < end:
            time.sleep(0.1)
        self.assertTrue(reports, "no mission/report from the executive")
        live = reports[-1]
        time.sleep(2.0)                      # the recorder's queue: the last status and report
        active = bag.with_name(bag.name + ".active")
        self.assertTrue(active.is_file(), f"record.launch is not recording to {active}")
        _, err = inspect(active)
        self.assertIn("still being recorded", err)
        rosnode.kill_nodes(["/record_mission"])      # rosbag record closes the bag on shutdown
        end = time.monotonic() + 60.0
        while not bag.is_file() and time.monotonic() < end:
            time.sleep(0.5)
        self.assertTrue(bag.is_file(), f"rosbag record did not close {bag}")
        rep, err = inspect(bag)
        rospy.loginfo("record_inspect: live %s found %s in %.3f m; inspect %s found %s in %.3f m",
                      live["status"], [f["query"] for f in live["found"]], res.distance_m,
                      rep["status"], [f["query"] for f in rep["found"]], rep["path_length_m"])
        self.assertNotIn("warning", err)
        self.assertEqual(rep["status"], live["status"])
        self.assertEqual(rep["strategy"], live["strategy"])
        self.assertEqual(rep["queries"], live["queries"])
        ros = {f.query: (f.position.point.x, f.position.point.y) for f in res.found}
        got = {f["query"]: (f["x"], f["y"]) for f in rep["found"]}
        self.assertTrue(ros, "the mission found nothing: the test compares no positions (budget too small?)")
        self.assertEqual(sorted(got), sorted(ros))
        for q, (x, y) in ros.items():
            self.assertLess(abs(got[q][0] - x) + abs(got[q][1] - y), PLACE_M, f"{q}: {got[q]} vs {(x, y)}")
        self.assertEqual([e["phase"] for e in rep["events"]], [e["phase"] for e in live["events"]])
        self.assertEqual([e["message"] for e in rep["events"]], [e["message"] for e in live["events"]])
        self.assertLess(abs(rep["path_length_m"] - live["path_length_m"]), PATH_M,
                        f"path {rep['path_length_m']:.3f} m from the bag, {live['path_length_m']:.3f} m live")
        self.assertLess(abs(rep["path_length_m"] - res.distance_m), PATH_M)
        self.assertEqual(rep["recognitions"], live["recognitions"])
        self.assertTrue(rep["truth"], "no ground truth recorded")
        bag.unlink()


if __name__ == "__main__":
    rospy.init_node("rostest_record_inspect")
    rostest.rosrun("sos_bringup", "record_inspect", RecordInspect)
