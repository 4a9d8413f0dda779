#!/usr/bin/env python3
"""rostest (issue 26): a second FindObjects goal that starts 0.34 m from a wall, facing it, with
the floor segmenter and the far guess each killed once during it, recovers every query within
its budget; the result lists the restarts; the restarted floor segmenter's ids are new ones."""
import math
import os
import signal
import threading
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image
from visualization_msgs.msg import MarkerArray

from sos_msgs.msg import FindObjectsAction, FindObjectsGoal, FloorObjectArray, GroundTruthObjectArray

from sim_drift import Drift

MATCH_M = 0.35


def yaw_of(q):
    return 2.0 * math.atan2(q.z, q.w)


class Stack:
    """What the test watches: each node's pid (/diagnostics), the floor ids by pid, the true pose."""

    def __init__(self):
        self.lock = threading.Lock()
        self.pids, self.ids_by_pid, self.true = {}, {}, None
        self.dead = set()    # killed pids: a status of theirs still in flight names no process
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._diag, queue_size=50)
        rospy.Subscriber("detections", FloorObjectArray, self._dets, queue_size=50)
        rospy.Subscriber("sim_ground_truth/odom", Odometry, self._true, queue_size=5)

    def _diag(self, msg):
        with self.lock:
            for st in msg.status:
                v = {kv.key: kv.value for kv in st.values}
                if "pid" in v and int(v["pid"]) not in self.dead:
                    self.pids[st.name.split(":")[0]] = int(v["pid"])

    def _dets(self, msg):
        with self.lock:
            pid = self.pids.get("floor_segmenter")
            self.ids_by_pid.setdefault(pid, set()).update(int(o.id) for o in msg.objects)

    def _true(self, msg):
        p = msg.pose.pose
        self.true = (p.position.x, p.position.y, yaw_of(p.orientation))

    def kill(self, node):
        with self.lock:
            pid = self.pids.get(node)
        assert pid, f"no pid of {node} on /diagnostics"
        rospy.logwarn("faults_mission: killing %s (pid %d)", node, pid)
        os.kill(pid, signal.SIGKILL)
        with self.lock:
            # detections until the new process's first status belong to no known pid (they were
            # counted as the killed one's: its successor's ids then looked reused)
            self.dead.add(pid)
            self.pids[node] = None
        return pid


class FaultsMission(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        assert cls.client.wait_for_server(rospy.Duration(180)), "no find_objects action server"
        cls.truth = rospy.wait_for_message("sim_ground_truth/objects", GroundTruthObjectArray, timeout=120)
        markers = rospy.wait_for_message("sim_ground_truth/markers", MarkerArray, timeout=60)
        room = next(m for m in markers.markers if m.ns == "room")
        cls.x_wall = min(p.x for p in room.points)
        cls.drift, cls.stack = Drift(), Stack()
        cls.start = tuple(float(v) for v in rospy.get_param("/simulator/robot_start").split())

    def send(self, queries, budget, timeout=60.0, feedback=None):
        self.client.send_goal(FindObjectsGoal(queries=queries, time_budget_s=budget), feedback_cb=feedback)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(timeout)), "no result in time")
        return self.client.get_state(), self.client.get_result()

    def facing_the_wall(self):
        x, y, yaw = self.stack.true
        return x - self.x_wall, math.cos(yaw)

    def test_1_a_query_the_far_stage_does_not_score_is_refused_by_name(self):
        state, res = self.send(["mug", "tool_pack"], 60.0, timeout=120.0)
        self.assertEqual(state, GoalStatus.ABORTED, res.message)
        self.assertIn("far_guess does not know mug", res.message)

    def test_2_a_first_goal_then_back_to_the_wall(self):
        state, res = self.send(["shampoo_bottle"], 15.0, timeout=180.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        mb = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.assertTrue(mb.wait_for_server(rospy.Duration(30)))
        g = MoveBaseGoal()
        g.target_pose.header.frame_id = "odom"
        g.target_pose.pose.position.x, g.target_pose.pose.position.y = self.start[:2]
        g.target_pose.pose.orientation.z, g.target_pose.pose.orientation.w = (math.sin(self.start[2] / 2),
                                                                              math.cos(self.start[2] / 2))
        mb.send_goal(g)
        self.assertTrue(mb.wait_for_result(rospy.Duration(120)), "not back at the wall in time")
        rospy.sleep(1.0)
        d, c = self.facing_the_wall()
        rospy.loginfo("faults_mission: second goal starts %.2f m from the wall, cos(heading) %.2f", d, c)
        self.assertLess(abs(d - float(rospy.get_param("~wall_m"))), 0.1)
        self.assertLess(c, -0.9, "not facing the wall")
        depth = rospy.wait_for_message("camera/depth_registered/image_raw", Image, timeout=30)
        z = np.frombuffer(bytes(depth.data), np.float32 if depth.encoding == "32FC1" else np.uint16)
        seen = float(np.mean(np.isfinite(z) & (z > 0)))
        rospy.loginfo("faults_mission: the camera sees depth in %.1f %% of its pixels", 100 * seen)
        self.assertLess(seen, 0.01, "the camera is not blind there: no test of a blind start")

    def test_3_second_goal_facing_the_wall_with_nodes_killed_finds_everything(self):
        queries = rospy.get_param("~queries").split(",")
        budget = float(rospy.get_param("~time_budget_s"))
        d, c = self.facing_the_wall()
        self.assertLess(d, 0.45)
        at_claim, killed, phases = {}, {}, []

        def killer():
            # the floor segmenter once the mission plans (after the look-around), the far guess
            # 25 s of mission time later
            while "plan" not in phases and not rospy.is_shutdown():
                time.sleep(0.2)
            killed["floor_segmenter"] = (self.stack.kill("floor_segmenter"), rospy.get_time())
            rospy.sleep(25.0)
            killed["far_guess"] = (self.stack.kill("far_guess"), rospy.get_time())

        def feedback(fb):
            phases.append(fb.phase)
            for q in fb.found_so_far:
                if q not in at_claim:
                    at_claim[q] = self.drift.world_from_odom()
        threading.Thread(target=killer, daemon=True).start()
        t0 = time.time()
        state, res = self.send(queries, budget, timeout=budget * 2 + 120, feedback=feedback)
        rospy.loginfo("faults_mission: %s; found %d/%d in %.0f s of %.0f s budget (%.0f s wall), %.1f m",
                      res.message, len(res.found), len(queries), res.elapsed_s, budget, time.time() - t0,
                      res.distance_m)
        self.assertEqual(sorted(killed), ["far_guess", "floor_segmenter"], "the mission ended before both kills")
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        self.assertTrue(res.all_found, res.message)
        self.assertLessEqual(res.elapsed_s, budget)
        for f in res.found:
            T = at_claim.get(f.query) or self.drift.world_from_odom()
            x, y = Drift.apply(T, f.position.point.x, f.position.point.y)
            near = min(self.truth.objects, key=lambda o: math.hypot(o.pose.position.x - x, o.pose.position.y - y))
            self.assertLess(math.hypot(near.pose.position.x - x, near.pose.position.y - y), MATCH_M, f.query)
            self.assertEqual(near.class_name, f.query)
        self.assertIn("floor_segmenter restarted", res.message)
        self.assertIn("far_guess restarted", res.message)
        old_pid = killed["floor_segmenter"][0]
        new = [ids for pid, ids in self.stack.ids_by_pid.items() if pid not in (None, old_pid)]
        self.assertTrue(new and set().union(*new), "no detections from the restarted floor segmenter")
        self.assertFalse(set().union(*new) & self.stack.ids_by_pid.get(old_pid, set()),
                         "the restarted floor segmenter reused ids")


if __name__ == "__main__":
    rospy.init_node("rostest_faults_mission")
    rostest.rosrun("sos_bringup", "faults_mission", FaultsMission)
