#!/usr/bin/env python3
"""Tier 2: pixel_to_ground turns the image centre into the floor point trigonometry predicts."""
import math
import unittest

import rospy
import rostest
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import CameraInfo


class TestPixelToGround(unittest.TestCase):
    def test_centre_pixel_lands_ahead_at_h_over_tan_tilt(self):
        got = []
        rospy.Subscriber("ground_point", PointStamped, got.append)
        info_pub = rospy.Publisher("camera_info", CameraInfo, queue_size=1, latch=True)
        pix_pub = rospy.Publisher("pixel", PointStamped, queue_size=10)
        info = CameraInfo(width=640, height=480)
        info.K = [525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1]
        info_pub.publish(info)
        deadline = rospy.Time.now() + rospy.Duration(30)
        while not got and rospy.Time.now() < deadline and not rospy.is_shutdown():
            p = PointStamped()
            p.point.x, p.point.y = 319.5, 239.5
            pix_pub.publish(p)
            rospy.sleep(0.2)
        self.assertTrue(got, "no ground_point published")
        self.assertEqual(got[0].header.frame_id, "base_footprint")
        self.assertAlmostEqual(got[0].point.x, 0.45 / math.tan(math.radians(10.0)), places=3)
        self.assertAlmostEqual(got[0].point.y, 0.0, places=6)


if __name__ == "__main__":
    rospy.init_node("test_pixel_to_ground")
    rostest.rosrun("sos_py", "pixel_to_ground_io", TestPixelToGround)
