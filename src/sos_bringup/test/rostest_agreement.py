#!/usr/bin/env python3
"""rostest: a mission through the ROS stack in strict lockstep agrees with the same mission
through ./sos demo (the benchmark's in-process ports): same queries found, at the same places
(0.05 m, odom frame), path lengths within 5 %."""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from sos_msgs.msg import FindObjectsAction, FindObjectsGoal, MissionStatus
from sos_py.mission.bench import compact_events, first_difference
from sos_py.ros.trial import Stalled, _event, wait_result

PLACE_M = 0.05
PATH_SHARE = 0.05


def demo_report(seed: int, trial: int, strategy: str, queries: str) -> dict:
    """The same trial through ./sos demo (a fresh process, as the benchmark runs it)."""
    out = Path(tempfile.mkdtemp(prefix="sos_agreement_"))
    cmd = [sys.executable, "-m", "sos_py.cli", "demo", "--seed", str(seed), "--trial", str(trial),
           "--strategy", strategy, "--queries", queries, "--no-bag", "--out", str(out)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=2400, env=dict(os.environ))
    rep = out / "report.json"
    if not rep.is_file():
        raise AssertionError(f"./sos demo wrote no report (exit {run.returncode}): {run.stderr[-2000:]}")
    return json.loads(rep.read_text())


class Agreement(unittest.TestCase):
    def test_ros_stack_runs_what_the_benchmark_measures(self):
        seed, trial = int(rospy.get_param("~seed")), int(rospy.get_param("~trial"))
        strategy, queries = rospy.get_param("~strategy"), rospy.get_param("~queries")
        ref = demo_report(seed, trial, strategy, queries)
        events = []
        rospy.Subscriber("mission/status", MissionStatus, lambda m: events.append(_event(m)), queue_size=1000)
        client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(180)), "no find_objects action server")
        client.send_goal(FindObjectsGoal(queries=queries.split(","), strategy=strategy,
                                         time_budget_s=float(rospy.get_param("~time_budget_s"))))
        try:
            wait_result(client, 2400.0)
        except (Stalled, TimeoutError) as e:
            self.fail(str(e))
        res = client.get_result()
        time.sleep(1.0)                     # the last mission/status
        diff = first_difference(compact_events(events), compact_events(ref["events"]))
        self.parting = f"; first parting at event {diff['index']}: ROS {diff['event']}, demo " \
            f"{diff['event_other']}" if diff else ""
        ros = {f.query: (f.position.point.x, f.position.point.y) for f in res.found}
        demo = {f["query"]: (f["x_odom"], f["y_odom"]) for f in ref["found"]}
        rospy.loginfo("agreement: ROS %s in %.2f m (%s); demo %s in %.2f m", ros, res.distance_m,
                      client.get_goal_status_text(), demo, ref["path_length_m"])
        self.assertEqual(res.message.split(":")[0], ref["status"], f"ROS: {res.message}; demo: {ref['message']}")
        if ref["status"] == "succeeded":
            self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED)
        self.assertEqual(sorted(ros), sorted(demo), f"found {sorted(ros)} through ROS, {sorted(demo)} by demo" + self.parting)
        for q, (x, y) in ros.items():
            dx, dy = x - demo[q][0], y - demo[q][1]
            self.assertLess((dx * dx + dy * dy) ** 0.5, PLACE_M, f"{q}: ({x:.3f}, {y:.3f}) through ROS, "
                            f"({demo[q][0]:.3f}, {demo[q][1]:.3f}) by demo" + self.parting)
        self.assertLess(abs(res.distance_m - ref["path_length_m"]), PATH_SHARE * ref["path_length_m"],
                        f"path {res.distance_m:.2f} m through ROS, {ref['path_length_m']:.2f} m by demo" + self.parting)


if __name__ == "__main__":
    rospy.init_node("rostest_agreement")
    rostest.rosrun("sos_bringup", "agreement", Agreement)
