#!/usr/bin/env python3
"""Tier 2: pixel_to_ground turns the image centre into the floor point trigonometry predicts,
and a raw pixel of a distorted lens into the floor point of its undistorted ray."""
import math
import unittest

import cv2
import numpy as np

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

    def test_raw_corner_pixel_is_undistorted_first(self):
        got = []
        rospy.Subscriber("ground_point", PointStamped, got.append)
        info_pub = rospy.Publisher("camera_info", CameraInfo, queue_size=1, latch=True)
        pix_pub = rospy.Publisher("pixel", PointStamped, queue_size=10)
        K = np.array([[525.0, 0, 319.5], [0, 525.0, 239.5], [0, 0, 1]])
        D = np.array([0.2312, -0.7849, -0.0033, -0.0001, 0.9172])     # kinect.yaml's lens
        info = CameraInfo(width=640, height=480, distortion_model="plumb_bob", D=list(D))
        info.K = list(K.ravel())
        info.P = [525.0, 0, 319.5, 0, 0, 525.0, 239.5, 0, 0, 0, 1, 0]
        info_pub.publish(info)
        raw = (60.0, 440.0)
        x, y = cv2.undistortPoints(np.array([[raw]]), K, D).ravel()     # the pixel's ray
        # the ray (x, y, 1) in the optical frame of a camera 0.45 m up, pitched 10 deg down
        t = math.radians(10.0)
        down = y * math.cos(t) + math.sin(t)                 # ray's fall per unit forward step
        fwd = math.cos(t) - y * math.sin(t)
        want = (0.45 * fwd / down, -0.45 * x / down)
        pinhole_x = 0.45 * (math.cos(t) - (raw[1] - 239.5) / 525 * math.sin(t)) / \
            ((raw[1] - 239.5) / 525 * math.cos(t) + math.sin(t))
        self.assertGreater(abs(pinhole_x - want[0]), 0.01)   # the lens matters at this pixel
        deadline = rospy.Time.now() + rospy.Duration(30)
        while rospy.Time.now() < deadline and not rospy.is_shutdown():
            if got and abs(got[-1].point.x - want[0]) < 1e-3:
                break
            p = PointStamped()
            p.point.x, p.point.y = raw
            pix_pub.publish(p)
            rospy.sleep(0.2)
        self.assertTrue(got, "no ground_point published")
        self.assertAlmostEqual(got[-1].point.x, want[0], places=3)
        self.assertAlmostEqual(got[-1].point.y, want[1], places=3)


if __name__ == "__main__":
    rospy.init_node("test_pixel_to_ground")
    rostest.rosrun("sos_py", "pixel_to_ground_io", TestPixelToGround)
