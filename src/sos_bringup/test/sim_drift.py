"""world <-> odom for the whole-stack tests, from the simulator's true and drifting odometry.

Odom drifts from world (= odom at start) by the odometry's turn bias: ~6 deg per full turn,
0.6-1 m at 3-5 m after a mission's turns. Scoring only (as sos_py.mission.demo does).
"""
import math
import threading

import rospy
from nav_msgs.msg import Odometry


def _yaw(q):
    return 2.0 * math.atan2(q.z, q.w)


class Drift:
    def __init__(self):
        self.lock = threading.Lock()
        self.odom, self.true = {}, {}
        rospy.Subscriber("odom", Odometry, self._on, callback_args=self.odom, queue_size=50)
        rospy.Subscriber("sim_ground_truth/odom", Odometry, self._on, callback_args=self.true,
                         queue_size=50)

    def _on(self, m, into):
        p = m.pose.pose
        with self.lock:
            into[m.header.stamp] = (p.position.x, p.position.y, _yaw(p.orientation))
            if len(into) > 400:
                del into[min(into)]

    def poses(self):
        """(odom pose, true pose) of the latest stamp that has both; None before the first pair."""
        with self.lock:
            both = set(self.odom) & set(self.true)
            if not both:
                return None
            t = max(both)
            return self.odom[t], self.true[t]

    def world_from_odom(self):
        """(c, s, tx, ty) of the latest stamp with both poses; None before the first pair."""
        pair = self.poses()
        if pair is None:
            return None
        (xo, yo, ao), (xw, yw, aw) = pair
        c, s = math.cos(aw - ao), math.sin(aw - ao)
        return c, s, xw - (c * xo - s * yo), yw - (s * xo + c * yo)

    def odom_from_world(self, x, y):
        """A world point in odom now (the inverse of ``world_from_odom``)."""
        c, s, tx, ty = self.world_from_odom()
        dx, dy = x - tx, y - ty
        return c * dx + s * dy, -s * dx + c * dy

    @staticmethod
    def apply(T, x, y):
        c, s, tx, ty = T
        return c * x - s * y + tx, s * x + c * y + ty
