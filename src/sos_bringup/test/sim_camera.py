#!/usr/bin/env python3
"""rostest: camera topics agree with tf + camera_info; far objects have colour but no depth.

With ``~realistic`` (sim_camera_realistic.test) the simulator runs the realistic Kinect:
camera_info.D is the lens' distortion from kinect.yaml, and objects appear where K and D
project them (cv2.projectPoints, as image_geometry does), not where the pinhole would.
"""
import threading
import time
import unittest

import cv2
import numpy as np
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import CameraInfo, Image, PointCloud2

from sos_msgs.msg import GroundTruthObjectArray
from sos_py.common.camera import PinholeCamera, kinect
from sos_py.sim.camera_model import KinectRealism
from sos_py.sim.sensor import KinectModel


def _quat_matrix(q):
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _image(m):
    dt = {"rgb8": (np.uint8, 3), "32FC1": (np.float32, 1), "32SC1": (np.int32, 1)}[m.encoding]
    a = np.frombuffer(m.data, dtype=dt[0]).reshape(m.height, m.width, dt[1])
    return a[..., 0] if dt[1] == 1 else a


class SimCamera(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.msgs = {}
        for topic, typ in [("camera/rgb/image_raw", Image), ("camera/rgb/camera_info", CameraInfo),
                           ("camera/depth_registered/image_raw", Image),
                           ("camera/depth_registered/points", PointCloud2),
                           ("sim_ground_truth/segmentation", Image),
                           ("sim_ground_truth/objects", GroundTruthObjectArray)]:
            rospy.Subscriber(topic, typ, self.store, callback_args=topic, queue_size=1,
                             buff_size=2 ** 24)
        self.tf = tf2_ros.Buffer()
        self.tfl = tf2_ros.TransformListener(self.tf)

    def store(self, m, topic):
        with self.lock:
            self.msgs.setdefault(topic, []).append(m)
            self.msgs[topic] = self.msgs[topic][-30:]

    def frame_set(self, timeout=60.0):
        """rgb, depth, points and segmentation with the same stamp (and a camera_info: on a loaded
        machine it can come after the frame)."""
        end = time.monotonic() + timeout
        keys = ["camera/rgb/image_raw", "camera/depth_registered/image_raw",
                "camera/depth_registered/points", "sim_ground_truth/segmentation"]
        while time.monotonic() < end:
            with self.lock:
                if all(k in self.msgs for k in keys + ["sim_ground_truth/objects", "camera/rgb/camera_info"]):
                    stamps = set.intersection(*[{m.header.stamp for m in self.msgs[k]} for k in keys])
                    if stamps:
                        s = max(stamps)
                        return [next(m for m in self.msgs[k] if m.header.stamp == s) for k in keys]
            time.sleep(0.05)
        self.fail("no synchronized rgb/depth/points/segmentation frame")

    def test_projection_depth_limits_and_cloud(self):
        self.assertTrue(self.tf.can_transform("camera_rgb_optical_frame", "odom", rospy.Time(0),
                                              rospy.Duration(60.0)), "no tf odom -> camera")
        with self.lock:  # only frames that tf has history for
            self.msgs = {k: v for k, v in self.msgs.items() if k == "sim_ground_truth/objects"}
        rgb_m, depth_m, pts_m, seg_m = self.frame_set()
        with self.lock:
            info = self.msgs["camera/rgb/camera_info"][-1]
            truth = self.msgs["sim_ground_truth/objects"][-1]
        k = kinect()
        self.assertEqual((info.width, info.height), (k.width, k.height))
        self.assertAlmostEqual(info.K[0], k.fx)
        self.assertAlmostEqual(info.K[2], k.cx)
        self.assertEqual(rgb_m.encoding, "rgb8")
        self.assertEqual(depth_m.encoding, "32FC1")
        self.assertEqual(rgb_m.header.frame_id, "camera_rgb_optical_frame")
        realistic = rospy.get_param("~realistic", False)
        D = np.array(info.D, float)
        self.assertEqual(info.distortion_model, "plumb_bob")
        np.testing.assert_allclose(D, KinectRealism.from_yaml().distortion if realistic else np.zeros(5))
        cam = PinholeCamera(info.width, info.height, info.K[0], info.K[4], info.K[2], info.K[5])
        tr = self.tf.lookup_transform("camera_rgb_optical_frame", "odom", rgb_m.header.stamp,
                                      rospy.Duration(10.0))
        R = _quat_matrix(tr.transform.rotation)
        t = np.array([tr.transform.translation.x, tr.transform.translation.y,
                      tr.transform.translation.z])
        rgb, depth, seg = _image(rgb_m), _image(depth_m), _image(seg_m)
        objs = {o.class_name: o for o in truth.objects}
        self.assertEqual(set(objs), {"dice", "soda_can"})
        # dice 2 m ahead: where the camera model projects it, white, at its depth
        d = objs["dice"]
        centre = np.array([d.pose.position.x, d.pose.position.y, d.size.z / 2])
        p = R @ centre + t  # world = odom at start, and the robot has not moved
        u, v = cv2.projectPoints(p[None], np.zeros(3), np.zeros(3), np.array(info.K).reshape(3, 3),
                                 D)[0].reshape(2)
        if realistic:   # the lens moves the dice off its pinhole projection, by more than the tolerance
            self.assertGreater(np.hypot(*(cam.project(p[None])[0] - (u, v))), 2.5)
        vs, us = np.nonzero(seg == d.id)
        self.assertGreater(len(us), 50)
        self.assertLess(abs(us.mean() - u), 2.0)
        self.assertLess(abs(vs.mean() - v), 2.0)
        ui, vi = int(round(u)), int(round(v))
        white = np.median(rgb[seg == d.id], axis=0)
        if realistic:   # auto exposure decides how bright: neutral grey, not dark
            self.assertGreater(white.min(), 40, f"dice pixels {white} are dark")
            self.assertLess(white.max() - white.min(), 0.15 * white.mean(), f"dice pixels {white} are not grey")
        else:
            self.assertGreater(white.min(), 140, f"dice pixels {white} are not white")
        face = depth[vi - 2:vi + 3, ui - 2:ui + 3]   # the front face: noise and holes aside
        self.assertAlmostEqual(float(np.nanmedian(face)), p[2] - d.size.x / 2 * np.cos(0.17), delta=0.03)
        # soda can 6 m ahead: red in RGB, no depth
        c = objs["soda_can"]
        m = seg == c.id
        self.assertGreater(m.sum(), 10)
        self.assertTrue(np.isnan(depth[m]).all())
        col = rgb[m].astype(int)
        # red; the realistic camera's exposure for the room, blur and noise leave less of it at 6 m
        self.assertGreater((col[:, 0] - col[:, 2]).mean(), 15 if realistic else 40, "the can is not red")
        # Kinect limits everywhere
        fin = depth[np.isfinite(depth)]
        km = KinectModel.from_yaml()
        self.assertGreater(fin.size, 1000)
        self.assertTrue(((fin >= km.depth_min - 0.01) & (fin <= km.depth_max + 0.05)).all())
        self.assertTrue(np.isnan(depth[:120]).all(), "far floor/walls must have no depth")
        # organized cloud: same NaNs, points on the depth rays
        self.assertEqual((pts_m.height, pts_m.width), (info.height, info.width))
        self.assertEqual([f.name for f in pts_m.fields], ["x", "y", "z", "rgb"])
        cloud = np.frombuffer(pts_m.data, np.float32).reshape(pts_m.height, pts_m.width, 4)
        np.testing.assert_array_equal(np.isnan(cloud[..., 2]), np.isnan(depth))
        np.testing.assert_allclose(cloud[vi, ui, :3], cam.rays([[ui, vi]])[0] * depth[vi, ui],
                                   atol=1e-5)


if __name__ == "__main__":
    rospy.init_node("sim_camera_test")
    rostest.rosrun("sos_bringup", "sim_camera", SimCamera)
