#!/usr/bin/env python3
"""rostest: near_recognizer's positions are right in odom after the odometry has drifted."""
import math
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PointStamped, Twist

from sos_msgs.msg import GroundTruthObjectArray
from sos_msgs.srv import Recognize, RecognizeRequest

from sim_drift import Drift

TOL_M = 0.08  # the centroid of the visible half of a ~7 cm bottle lies ~3 cm towards the camera


class SimNear(unittest.TestCase):
    def setUp(self):
        self.drift = Drift()
        self.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)

    def recognize(self, x, y):
        req = RecognizeRequest()
        req.target = PointStamped()
        req.target.header.frame_id = "odom"
        req.target.point.x, req.target.point.y = x, y
        req.n_frames = 1
        return rospy.ServiceProxy("recognize", Recognize)(req).result

    def test_position_in_odom_after_a_turn(self):
        truth = rospy.wait_for_message("sim_ground_truth/objects", GroundTruthObjectArray, 60)
        obj = next(o for o in truth.objects if o.class_name == "shampoo_bottle")
        ox, oy = obj.pose.position.x, obj.pose.position.y
        rospy.wait_for_service("recognize", timeout=60.0)
        end = time.monotonic() + 30.0
        while self.drift.poses() is None and time.monotonic() < end:
            time.sleep(0.1)
        # at the start odom = world (ask until the node has its first cloud and tf)
        r = self.recognize(ox, oy)
        while not r.success and time.monotonic() < end + 30.0:
            time.sleep(0.5)
            r = self.recognize(ox, oy)
        self.assertTrue(r.success, r.error)
        self.assertLess(math.hypot(r.position.x - ox, r.position.y - oy), TOL_M)
        # one full turn in place (1 rad/s for 2 pi simulated s), then stop
        tw = Twist()
        tw.angular.z = 1.0
        t0 = rospy.get_time()
        while rospy.get_time() - t0 < 2 * math.pi and not rospy.is_shutdown():
            self.cmd.publish(tw)
            time.sleep(0.02)
        self.cmd.publish(Twist())
        t1 = rospy.get_time()
        while rospy.get_time() - t1 < 1.5:
            time.sleep(0.05)
        (_, _, ao), (_, _, aw) = self.drift.poses()
        drift = math.degrees(math.atan2(math.sin(ao - aw), math.cos(ao - aw)))
        self.assertGreater(abs(drift), 2.0, "the odometry did not drift: the check means nothing")
        ex, ey = self.drift.odom_from_world(ox, oy)
        r = self.recognize(ex, ey)
        self.assertTrue(r.success, r.error)
        self.assertEqual(r.header.frame_id, "odom")
        err = math.hypot(r.position.x - ex, r.position.y - ey)
        rospy.loginfo("sim_near: odom yaw drift %.1f deg; truth (%.2f, %.2f) world = (%.2f, %.2f) "
                      "odom; recognised (%.2f, %.2f) odom, %.3f m off", drift, ox, oy, ex, ey,
                      r.position.x, r.position.y, err)
        self.assertLess(err, TOL_M, f"recognised ({r.position.x:.2f}, {r.position.y:.2f}) odom, "
                        f"the object is at ({ex:.2f}, {ey:.2f}) odom")
        # and the world position is visibly not where odom puts it (why claims need the drift)
        self.assertGreater(math.hypot(ex - ox, ey - oy), 0.1)


if __name__ == "__main__":
    rospy.init_node("sim_near_test")
    rostest.rosrun("sos_bringup", "sim_near", SimNear)
