#!/usr/bin/env python3
"""rostest: the stack of search.launch (simulator) with an enrolled catalogue: the far guess and
the near recognizer report the enrolled object and a goal naming it is accepted."""
import os
import shutil
import sys
import tempfile
import unittest

import actionlib
import roslaunch
import rospkg
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from sos_msgs.msg import FindObjectsAction, FindObjectsGoal
from sos_py.mission.model import stage_gaps

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("sos_py"), "test"))
import enrolled_catalogue  # noqa: E402

NAME = "my_mug"


class EnrolledStack(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="sos_enrolled_")
        enrolled_catalogue.make(os.path.join(cls.tmp, "objects"), NAME)
        launch = os.path.join(rospkg.RosPack().get_path("sos_bringup"), "launch", "search.launch")
        uuid = roslaunch.rlutil.get_or_generate_uuid(None, False)
        cls.stack = roslaunch.parent.ROSLaunchParent(
            uuid, [(launch, [f"catalogue:={cls.tmp}/objects", "seed:=1"])])
        cls.stack.start()
        cls.client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        assert cls.client.wait_for_server(rospy.Duration(180)), "no find_objects action server"

    @classmethod
    def tearDownClass(cls):
        cls.stack.shutdown()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def reported(self, param, timeout=120.0):
        end = rospy.get_time() + timeout
        while not rospy.is_shutdown() and rospy.get_time() < end and not rospy.has_param(param):
            rospy.sleep(0.5)
        self.assertTrue(rospy.has_param(param), f"{param} never set")
        return rospy.get_param(param)

    def test_1_models_are_the_catalogue_s(self):
        self.assertEqual(rospy.get_param("/near_recognizer/model_dir"), f"{self.tmp}/objects/_models/near")
        self.assertEqual(rospy.get_param("/far_guess/model"), "")     # resolved by the node
        far = self.reported("/far_guess/queries_active")
        near = self.reported("/near_recognizer/classes")
        self.assertEqual(rospy.get_param("/near_recognizer/model_problem"), "")
        self.assertIn(NAME, far)
        self.assertIn(NAME, near)
        self.assertNotIn("mug", near)                  # the relabelled class: the catalogue's model
        self.assertEqual(far[:3], ["shampoo_bottle", "cookie_pack", "tool_pack"])
        self.assertEqual(stage_gaps([NAME], {"far_guess": far, "near_recognizer": near}), "")

    def test_2_goal_naming_it_is_accepted(self):
        phases = []
        self.client.send_goal(FindObjectsGoal(queries=[NAME], time_budget_s=600.0),
                              feedback_cb=lambda fb: phases.append(fb.phase))
        end = rospy.get_time() + 180.0
        while not rospy.is_shutdown() and rospy.get_time() < end and not phases and \
                self.client.get_state() in (GoalStatus.PENDING, GoalStatus.ACTIVE):
            rospy.sleep(0.2)
        state = self.client.get_state()
        result = self.client.get_result()
        self.assertTrue(phases, f"no feedback: state {state}, {result.message if result else ''}")
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(60)), "cancel not answered")
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED, self.client.get_result().message)


if __name__ == "__main__":
    rospy.init_node("rostest_enrolled_stack")
    rostest.rosrun("sos_bringup", "enrolled_stack", EnrolledStack)
