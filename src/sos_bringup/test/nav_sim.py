#!/usr/bin/env python3
"""rostest: the navigator reaches a goal 5 m away around a sofa within 0.15 m without touching
walls, furniture or floor objects; goals in the sofa and off the map abort with their codes."""
import math
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid, Odometry

from sos_py.sim.arena import Arena
from sos_py.sim.kinematics import Obstacle
from sos_py.sim.objects import get_class

RADIUS = 0.177


def rect_distance(x, y, ob):
    c, s = math.cos(ob.yaw), math.sin(ob.yaw)
    dx, dy = x - ob.x, y - ob.y
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    return math.hypot(max(abs(lx) - ob.half_x, 0.0), max(abs(ly) - ob.half_y, 0.0))


def goal(x, y, yaw=0.0, frame="odom"):
    g = MoveBaseGoal()
    g.target_pose.header.frame_id = frame
    g.target_pose.pose.position.x, g.target_pose.pose.position.y = x, y
    g.target_pose.pose.orientation.z = math.sin(yaw / 2)
    g.target_pose.pose.orientation.w = math.cos(yaw / 2)
    return g


class NavSim(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        arena = Arena.load(rospy.get_param("~world_file"))
        cls.obstacles = arena.obstacles() + [
            Obstacle(o.x, o.y, o.yaw, get_class(o.class_name).size[0] / 2,
                     get_class(o.class_name).size[1] / 2, o.class_name) for o in arena.objects]
        cls.lock = threading.Lock()
        cls.truth = []
        rospy.Subscriber("sim_ground_truth/odom", Odometry, cls.on_truth, queue_size=100)
        rospy.wait_for_message("map", OccupancyGrid, timeout=120)  # the mapper is integrating
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        if not cls.client.wait_for_server(rospy.Duration(120)):
            raise AssertionError("no move_base action server within 120 s")

    @classmethod
    def on_truth(cls, m):
        p = m.pose.pose.position
        with cls.lock:
            cls.truth.append((p.x, p.y))

    def send(self, g, wall_timeout):
        self.client.send_goal(g)
        end = time.monotonic() + wall_timeout
        while time.monotonic() < end and not rospy.is_shutdown():
            if self.client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                break
            time.sleep(0.1)
        return self.client.get_state(), self.client.get_goal_status_text()

    def test_1_reach_goal_around_sofa(self):
        state, text = self.send(goal(5.0, 0.0), 450)
        self.assertEqual(state, GoalStatus.SUCCEEDED, text)
        self.assertTrue(text.startswith("SUCCEEDED"), text)
        time.sleep(1.0)
        with self.lock:
            traj = list(self.truth)
        self.assertGreater(len(traj), 20, "no ground-truth trajectory")
        x, y = traj[-1]
        self.assertLess(math.hypot(x - 5.0, y), 0.15, f"ended at ({x:.3f}, {y:.3f})")
        worst = min((rect_distance(px, py, ob) - RADIUS, ob.name) for px, py in traj
                    for ob in self.obstacles)
        rospy.loginfo("nav_sim: ended %.3f m from the goal, closest approach %.3f m (%s)",
                      math.hypot(x - 5.0, y), worst[0], worst[1])
        self.assertGreater(worst[0], 0.0, f"the base touched a {worst[1]}")
        self.assertTrue(any(abs(py) > 1.0 + RADIUS for px, py in traj if abs(px - 2.5) < 0.3),
                        "did not go around the sofa")

    def test_2_goal_in_sofa_fails(self):
        state, text = self.send(goal(2.5, 0.0), 200)
        self.assertEqual(state, GoalStatus.ABORTED, text)
        self.assertTrue(text.startswith("GOAL_IN_OBSTACLE"), text)

    def test_3_goal_off_the_map_fails_and_server_lives(self):
        state, text = self.send(goal(40.0, 0.0), 60)
        self.assertEqual(state, GoalStatus.ABORTED, text)
        self.assertTrue(text.startswith("GOAL_OUTSIDE_MAP"), text)
        state, text = self.send(goal(1.0, 0.0, frame="no_such_frame"), 60)
        self.assertEqual(state, GoalStatus.ABORTED, text)
        self.assertTrue(text.startswith("INVALID_GOAL"), text)

    def test_4_frontier_goal_explores(self):
        with self.lock:
            before = self.truth[-1]
        state, text = self.send(goal(0.0, 0.0, frame="frontier"), 300)
        self.assertEqual(state, GoalStatus.SUCCEEDED, text)
        with self.lock:
            after = self.truth[-1]
        # the nearest frontier's view pose may lie close (nav.yaml frontier min_distance 0): 0.23 m
        # once under load, so "moved" is > 0.1 m
        self.assertGreater(math.hypot(after[0] - before[0], after[1] - before[1]), 0.1,
                           "a frontier goal should move the robot")


if __name__ == "__main__":
    rospy.init_node("nav_sim_test")
    rostest.rosrun("sos_bringup", "nav_sim", NavSim)
