#!/usr/bin/env python3
"""rostest: a PoseStamped on move_base_simple/goal (rviz's 2D Nav Goal) is a goal of the
navigator's move_base action: the robot drives there (odom within 0.15 m) and the action's
result says SUCCEEDED."""
import math
import time
import unittest

import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseActionResult
from nav_msgs.msg import OccupancyGrid, Odometry

GOAL = (1.2, 1.0)       # beside the sofa, 1.56 m from the start
REACH_M = 0.15


class NavSimpleGoal(unittest.TestCase):
    def test_rviz_goal_moves_the_robot_there(self):
        results, odom = [], []
        rospy.Subscriber("move_base/result", MoveBaseActionResult, results.append, queue_size=10)
        rospy.Subscriber("odom", Odometry, lambda m: odom.append(m.pose.pose.position), queue_size=100)
        rospy.wait_for_message("map", OccupancyGrid, timeout=120)
        pub = rospy.Publisher("move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
        end = time.monotonic() + 60.0
        while pub.get_num_connections() == 0 and time.monotonic() < end:
            time.sleep(0.1)
        self.assertGreater(pub.get_num_connections(), 0, "nothing subscribes to move_base_simple/goal")
        self.assertTrue(odom, "no odometry")
        start = odom[-1]
        g = PoseStamped()
        g.header.frame_id, g.header.stamp = "odom", rospy.Time.now()
        g.pose.position.x, g.pose.position.y = GOAL
        g.pose.orientation.w = 1.0
        pub.publish(g)
        end = time.monotonic() + 240.0
        while not results and time.monotonic() < end:
            time.sleep(0.2)
        self.assertTrue(results, "no move_base result for the move_base_simple/goal")
        r = results[-1]
        self.assertEqual(r.status.status, GoalStatus.SUCCEEDED, r.status.text)
        self.assertIn("simple_goal", r.status.goal_id.id)
        time.sleep(0.5)
        p = odom[-1]
        before = math.hypot(start.x - GOAL[0], start.y - GOAL[1])
        after = math.hypot(p.x - GOAL[0], p.y - GOAL[1])
        rospy.loginfo("nav_simple_goal: %.2f m from the goal at the start, %.3f m at the end", before, after)
        self.assertLess(after, REACH_M, f"ended at ({p.x:.3f}, {p.y:.3f}), goal {GOAL}")


if __name__ == "__main__":
    rospy.init_node("nav_simple_goal")
    rostest.rosrun("sos_bringup", "nav_simple_goal", NavSimpleGoal)
