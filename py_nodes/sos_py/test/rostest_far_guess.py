#!/usr/bin/env python3
"""Tier 2: a mug rendered 5 m away gets a high mug EP; a 9-pixel blob gets no view counted; with
the simulator's camera_info (D, and P as 12 values) the crop comes from the rectified image."""
import unittest

import cv_bridge
import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Point32
from sensor_msgs.msg import CameraInfo, Image, RegionOfInterest
from sos_msgs.msg import ExistenceBeliefArray, FloorObject, FloorObjectArray

from sos_py.common.camera import rectify
from sos_py.sim.ros_convert import camera_info
from sos_py.sim.world import render_object_view


def floor_object(oid, mask_full, stamp, bridge):
    ys, xs = np.nonzero(mask_full)
    x0, x1, y0, y1 = xs.min(), xs.max() + 1, ys.min(), ys.max() + 1
    obj = FloorObject(id=oid, area_px=int(mask_full.sum()))
    obj.header.stamp, obj.header.frame_id = stamp, "odom"
    obj.bbox = RegionOfInterest(x_offset=int(x0), y_offset=int(y0), width=int(x1 - x0), height=int(y1 - y0))
    obj.mask = bridge.cv2_to_imgmsg((mask_full[y0:y1, x0:x1] * 255).astype(np.uint8), "mono8")
    obj.contour = [Point32(x=float(x), y=float(y)) for x, y in
                   [(x0, y0), (x1 - 1, y0), (x1 - 1, y1 - 1), (x0, y1 - 1)]]
    obj.has_ground_pose = True
    obj.ground_pose.pose.position.x = 5.0
    obj.ground_pose.pose.orientation.w = 1.0
    return obj


def beliefs_of(frame, mug, stamp_ids, info=None):
    """Publish the frame and its blobs (the mug's mask ``mug``, a 9 px one) until far_guess
    answers; its last beliefs by object id."""
    bridge = cv_bridge.CvBridge()
    got = []
    sub = rospy.Subscriber("beliefs", ExistenceBeliefArray, got.append)
    img_pub = rospy.Publisher("image", Image, queue_size=5)
    det_pub = rospy.Publisher("detections", FloorObjectArray, queue_size=5)
    info_pub = rospy.Publisher("camera_info", CameraInfo, queue_size=1, latch=True)
    tiny = np.zeros_like(mug)
    tiny[10:13, 10:13] = True  # 9 px: below the 20-px minimum
    deadline = rospy.Time.now() + rospy.Duration(60)
    while not got and rospy.Time.now() < deadline and not rospy.is_shutdown():
        stamp = rospy.Time.now()
        if info is not None:
            info.header.stamp = stamp
            info_pub.publish(info)
        img = bridge.cv2_to_imgmsg(frame.rgb, "rgb8")
        img.header.stamp, img.header.frame_id = stamp, "camera_rgb_optical_frame"
        img_pub.publish(img)
        rospy.sleep(0.3)
        det = FloorObjectArray()
        det.header.stamp, det.header.frame_id = stamp, "odom"
        det.objects = [floor_object(stamp_ids[0], mug, stamp, bridge),
                       floor_object(stamp_ids[1], tiny, stamp, bridge)]
        det_pub.publish(det)
        rospy.sleep(1.0)
    sub.unregister()
    return {b.object_id: b for b in got[-1].beliefs} if got else {}


class TestFarGuess(unittest.TestCase):
    def test_mug_far_away_is_believed_mug_and_tiny_blob_is_skipped(self):
        frame = render_object_view("mug", 5.0, 30.0, realistic=False)
        mug = frame.seg == 1
        self.assertGreater(mug.sum(), 20)
        beliefs = beliefs_of(frame, mug, (1, 2))
        self.assertTrue(beliefs, "no beliefs published")
        self.check(beliefs, 1, 2)

    def test_with_camera_info_the_blob_is_cut_from_the_rectified_image(self):
        """The realistic Kinect's raw frame and its camera_info (D of the lens, P as the message
        holds it: 12 values); the blob's pixels are the rectified image's, as floor_segmenter
        publishes them."""
        frame = render_object_view("mug", 5.0, 30.0, realistic=True)
        self.assertTrue(any(frame.distortion))
        info = camera_info(frame.camera, "camera_rgb_optical_frame", rospy.Time.now(), frame.distortion)
        mug = rectify(frame.seg, frame.camera, frame.distortion, "labels") == 1
        self.assertGreater(mug.sum(), 20)
        beliefs = beliefs_of(frame, mug, (3, 4), info)
        self.assertTrue(beliefs, "no beliefs published with camera_info")
        self.check(beliefs, 3, 4)

    def check(self, beliefs, mug_id, tiny_id):
        ep = {qb.query: qb.ep for qb in beliefs[mug_id].beliefs}
        self.assertGreater(ep["mug"], 0.45, ep)
        self.assertLess(ep["phone"], 0.45, ep)
        self.assertTrue(beliefs[mug_id].candidate)
        self.assertGreaterEqual(beliefs[mug_id].n_views, 1)
        self.assertEqual(beliefs[tiny_id].n_views, 0, "a 9-px blob must not count as a view")


if __name__ == "__main__":
    rospy.init_node("rostest_far_guess")
    rostest.rosrun("sos_py", "far_guess_io", TestFarGuess)
