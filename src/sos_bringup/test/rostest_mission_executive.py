#!/usr/bin/env python3
"""rostest: the executive rejects bad FindObjects goals with clear messages and says what is
missing when the stack is not there."""
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from sos_msgs.msg import FindObjectsAction, FindObjectsGoal


class Executive(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        assert cls.client.wait_for_server(rospy.Duration(60)), "no find_objects action server"

    def send(self, **goal):
        self.client.send_goal(FindObjectsGoal(**goal))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(30)), "no result")
        return self.client.get_state(), self.client.get_result()

    def test_bad_goals(self):
        cases = [(dict(queries=["no_such_object"], time_budget_s=60.0), "unknown query 'no_such_object'"),
                 (dict(queries=[], time_budget_s=60.0), "no queries"),
                 (dict(queries=["cup"], time_budget_s=0.0), "time budget must be > 0"),
                 (dict(queries=["cup"], time_budget_s=60.0, strategy="fastest"), "unknown strategy 'fastest'")]
        for goal, words in cases:
            state, res = self.send(**goal)
            self.assertEqual(state, GoalStatus.ABORTED, goal)
            self.assertIn(words, res.message)

    def test_no_stack(self):
        state, res = self.send(queries=["cup"], time_budget_s=60.0)
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertIn("not ready: no map", res.message)


if __name__ == "__main__":
    rospy.init_node("rostest_mission_executive")
    rostest.rosrun("sos_bringup", "mission_executive", Executive)
