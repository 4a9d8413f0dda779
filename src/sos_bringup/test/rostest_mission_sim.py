#!/usr/bin/env python3
"""rostest: a full search mission in the simulator recovers every query correctly within the
budget; bad goals are aborted with a clear message; feedback arrives on phase changes."""
import math
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from sos_msgs.msg import FindObjectsAction, FindObjectsGoal, GroundTruthObjectArray
from sos_py.ros.trial import wait_result

from sim_drift import Drift

MATCH_M = 0.35


class MissionSim(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        assert cls.client.wait_for_server(rospy.Duration(180)), "no find_objects action server"
        cls.truth = rospy.wait_for_message("sim_ground_truth/objects", GroundTruthObjectArray, timeout=120)
        cls.drift = Drift()

    def send(self, queries, budget, timeout=60.0, feedback=None):
        self.client.send_goal(FindObjectsGoal(queries=queries, time_budget_s=budget),
                              feedback_cb=feedback)
        wait_result(self.client, timeout)      # wall time: in lockstep the clock stands still between goals
        return self.client.get_state(), self.client.get_result()

    def test_1_bad_goals_rejected(self):
        for queries, budget, words in ((["no_such_object"], 60.0, "unknown query"),
                                       ([], 60.0, "no queries"),
                                       (["cup"], 0.0, "budget")):
            state, res = self.send(queries, budget)
            self.assertEqual(state, GoalStatus.ABORTED, f"{queries}, {budget}: not aborted")
            self.assertIn(words, res.message)

    def test_2_full_mission(self):
        queries = rospy.get_param("~queries").split(",")
        budget = float(rospy.get_param("~time_budget_s"))
        phases, at_claim = [], {}

        def feedback(fb):
            phases.append(fb.phase)
            for q in fb.found_so_far:  # the odom drift when each claim was made
                if q not in at_claim:
                    at_claim[q] = self.drift.world_from_odom()

        state, res = self.send(queries, budget, timeout=budget * 2 + 120, feedback=feedback)
        scored = []  # (query, nearest truth object, distance in world), logged even on failure
        for f in res.found:
            self.assertEqual(f.position.header.frame_id, "odom")
            T = at_claim.get(f.query) or self.drift.world_from_odom()
            self.assertIsNotNone(T, "no odom + sim_ground_truth/odom pair to score the claims")
            x, y = Drift.apply(T, f.position.point.x, f.position.point.y)
            near = min(self.truth.objects, key=lambda o: math.hypot(o.pose.position.x - x,
                                                                    o.pose.position.y - y))
            d = math.hypot(near.pose.position.x - x, near.pose.position.y - y)
            rospy.loginfo("mission_sim: %s claimed at (%.2f, %.2f) odom = (%.2f, %.2f) world "
                          "(odom drift %.1f deg); nearest %s at %.3f m", f.query,
                          f.position.point.x, f.position.point.y, x, y,
                          math.degrees(math.atan2(T[1], T[0])), near.class_name, d)
            scored.append((f.query, near, d, x, y))
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.message)
        self.assertTrue(res.all_found, res.message)
        self.assertLessEqual(res.elapsed_s, budget)
        for query, near, d, x, y in scored:
            self.assertLess(d, MATCH_M, f"{query}: no object within {MATCH_M} m of the claim "
                            f"({x:.2f}, {y:.2f}) in world")
            self.assertEqual(near.class_name, query, f"{query}: claimed a {near.class_name}")
        self.assertEqual(sorted(f.query for f in res.found), sorted(queries))
        for p in ("detect", "plan", "navigate", "recognize"):
            self.assertIn(p, phases, f"no feedback for phase {p}")


if __name__ == "__main__":
    rospy.init_node("rostest_mission_sim")
    rostest.rosrun("sos_bringup", "mission_sim", MissionSim)
