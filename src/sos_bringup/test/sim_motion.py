#!/usr/bin/env python3
"""rostest: the simulated base obeys cmd_vel (1 m in 5 s at 0.2 m/s) and ignores NaN/inf."""
import math
import threading
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry


def _twist(v, w=0.0):
    t = Twist()
    t.linear.x, t.angular.z = v, w
    return t


class SimMotion(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.odom = []   # (stamp, x, y)
        self.truth = []
        self.plan = None  # function stamp -> (v, w)
        self.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=10)
        rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=100)
        rospy.Subscriber("sim_ground_truth/odom", Odometry, self.on_truth, queue_size=100)

    def on_odom(self, m):
        with self.lock:
            self.odom.append((m.header.stamp.to_sec(), m.pose.pose.position.x,
                              m.pose.pose.position.y))

    def on_truth(self, m):
        t = m.header.stamp.to_sec()
        with self.lock:
            self.truth.append((t, m.pose.pose.position.x, m.pose.pose.position.y))
            plan = self.plan
        if plan is not None:
            self.cmd.publish(plan(t))  # one command per frame: the simulator waits for it

    def wait_for(self, pred, timeout=60.0):
        end = rospy.Time.now().to_sec() + 1e9  # sim time may not run: use wall time
        import time
        w_end = time.monotonic() + timeout
        while time.monotonic() < w_end and not rospy.is_shutdown():
            with self.lock:
                if pred():
                    return True
            time.sleep(0.01)
        del end
        return False

    def _sample_at(self, series, t):
        for s in series:
            if s[0] >= t - 1e-6:
                return s
        return None

    def test_drive_one_metre_and_ignore_nan(self):
        self.plan = lambda t: _twist(0.0)
        self.assertTrue(self.wait_for(lambda: len(self.truth) >= 3 and len(self.odom) >= 3),
                        "no odom / sim_ground_truth/odom from the simulator")
        with self.lock:
            t0 = self.truth[-1][0]
        start = t0 + 0.05
        stop = start + 5.0
        self.plan = lambda t: _twist(0.2) if start <= t < stop - 1e-6 else _twist(0.0)
        self.assertTrue(self.wait_for(lambda: self.truth[-1][0] > stop + 1.0 and
                                      self.odom[-1][0] > stop + 1.0, 120.0))
        with self.lock:
            g0, g1 = self._sample_at(self.truth, start), self._sample_at(self.truth, stop + 1.0)
            o0, o1 = self._sample_at(self.odom, start), self._sample_at(self.odom, stop + 1.0)
        d_truth = math.hypot(g1[1] - g0[1], g1[2] - g0[2])
        d_odom = math.hypot(o1[1] - o0[1], o1[2] - o0[2])
        rospy.loginfo("sim_motion: ground truth %.4f m, odom %.4f m", d_truth, d_odom)
        self.assertAlmostEqual(d_truth, 1.0, delta=0.05)
        self.assertAlmostEqual(d_odom, 1.0, delta=0.05)
        # NaN and inf commands are ignored: the robot does not move
        bad = iter([_twist(float("nan")), _twist(0.1, float("inf")), _twist(float("-inf"))] * 4)
        self.plan = lambda t: next(bad, _twist(0.0))
        with self.lock:
            n = len(self.truth)
            before = self.truth[-1]
        self.assertTrue(self.wait_for(lambda: len(self.truth) > n + 15, 60.0),
                        "the simulator stopped after NaN commands")
        with self.lock:
            after = self.truth[-1]
        self.assertLess(math.hypot(after[1] - before[1], after[2] - before[2]), 1e-6)


if __name__ == "__main__":
    rospy.init_node("sim_motion_test")
    rostest.rosrun("sos_bringup", "sim_motion", SimMotion)
