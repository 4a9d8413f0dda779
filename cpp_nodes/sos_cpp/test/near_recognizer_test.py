#!/usr/bin/env python3
"""rostest of near_recognizer: answers for a box on the floor, error answers for bad clouds and
targets, and the node keeps serving afterwards."""
import math
import os
import struct
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PointStamped, TransformStamped
from sensor_msgs.msg import PointCloud2, PointField
from sos_msgs.srv import Recognize, RecognizeRequest
from visualization_msgs.msg import MarkerArray

CAMERA = "camera_link"  # 0.6 m above odom, axes as odom (see near_recognizer.test)
BOX_AT = (1.0, 0.0)     # m, in odom


def scene(with_box=True):
    """Floor grid and a 10 x 6 x 12 cm box seen from the camera, in CAMERA (z up)."""
    pts, cols = [], []
    for x in np.arange(0.5, 1.6, 0.006):
        for y in np.arange(-0.5, 0.5, 0.006):
            if abs(x - BOX_AT[0]) < 0.06 and abs(y - BOX_AT[1]) < 0.04:
                continue
            pts.append((x, y, -0.6))
            cols.append((120, 100, 80))
    if with_box:
        x0 = BOX_AT[0] - 0.05
        for y in np.arange(-0.03, 0.03, 0.003):
            for z in np.arange(0.0, 0.12, 0.003):
                pts.append((x0, y, z - 0.6))  # the face towards the camera
                cols.append((200, 40 if int(z / 0.03) % 2 else 220, 30))
        for x in np.arange(x0, x0 + 0.10, 0.003):
            for y in np.arange(-0.03, 0.03, 0.003):
                pts.append((x, y, 0.12 - 0.6))  # the top
                cols.append((240, 240, 240))
    return np.array(pts, np.float32), np.array(cols, np.uint8)


MUG_PCD = os.path.join(os.environ.get("SOS_SHARED_DATA", os.path.join(
    os.path.dirname(os.path.realpath(__file__)), "..", "..", "..", "..", "shared", "data")),
    "pcl", "table_scene_mug_stereo_textured.pcd")
MUG_CAMERA = "mug_camera"  # optical frame pitched 33 degrees down, as the PCL sample was taken


def lzf_decompress(src: bytes, size: int) -> bytes:
    """LZF (liblzf) as used by PCD binary_compressed."""
    out = bytearray()
    i = 0
    while i < len(src):
        ctrl = src[i]
        i += 1
        if ctrl < 32:
            out += src[i:i + ctrl + 1]
            i += ctrl + 1
        else:
            length = ctrl >> 5
            ref = len(out) - ((ctrl & 0x1F) << 8) - 1
            if length == 7:
                length += src[i]
                i += 1
            ref -= src[i]
            i += 1
            for _ in range(length + 2):
                out.append(out[ref])
                ref += 1
    if len(out) != size:
        raise ValueError(f"LZF: {len(out)} bytes, expected {size}")
    return bytes(out)


def read_pcd_xyzrgba(path):
    """x, y, z, rgba of a binary_compressed PCD (the PCL sample data)."""
    raw = open(path, "rb").read()
    head_end = raw.index(b"DATA binary_compressed\n") + len(b"DATA binary_compressed\n")
    header = raw[:head_end].decode()
    n = int(next(ln.split()[1] for ln in header.splitlines() if ln.startswith("POINTS")))
    comp, size = struct.unpack("<II", raw[head_end:head_end + 8])
    data = lzf_decompress(raw[head_end + 8:head_end + 8 + comp], size)
    cols = [np.frombuffer(data, "<f4", n, 4 * n * k) for k in range(3)]
    rgba = np.frombuffer(data, "<u4", n, 12 * n)
    pts = np.stack(cols, axis=1)
    rgb = np.stack([(rgba >> 16) & 255, (rgba >> 8) & 255, rgba & 255], axis=1).astype(np.uint8)
    keep = np.isfinite(pts).all(axis=1)
    return pts[keep], rgb[keep]


def cloud_msg(pts, cols=None, frame=CAMERA):
    msg = PointCloud2()
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = frame
    msg.height, msg.width = 1, len(pts)
    fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    step = 12
    if cols is not None:
        fields.append(PointField("rgb", 12, PointField.FLOAT32, 1))
        step = 16
    msg.fields, msg.point_step, msg.row_step = fields, step, step * len(pts)
    msg.is_bigendian, msg.is_dense = False, False
    buf = bytearray()
    for i, p in enumerate(pts):
        buf += struct.pack("<fff", *p)
        if cols is not None:
            r, g, b = (int(c) for c in cols[i])
            buf += struct.pack("<I", (r << 16) | (g << 8) | b)
    msg.data = bytes(buf)
    return msg


def quaternion(R):
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
    return (w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
            (R[1, 0] - R[0, 1]) / (4 * w))


class NearRecognizerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("near_recognizer_test")
        cls.tf = tf2_ros.StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = "odom", CAMERA
        t.transform.translation.z = 0.6
        t.transform.rotation.w = 1.0
        # the PCL sample camera: optical axes (z forward, y down) pitched 33 deg down
        m = TransformStamped()
        m.header.stamp = t.header.stamp
        m.header.frame_id, m.child_frame_id = "odom", MUG_CAMERA
        m.transform.translation.z = 1.0
        p = math.radians(33.0)
        R = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], float)  # optical -> level (z up)
        Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
        q = quaternion(Ry @ R)
        (m.transform.rotation.w, m.transform.rotation.x, m.transform.rotation.y,
         m.transform.rotation.z) = q
        cls.tf.sendTransform([t, m])
        cls.pub = rospy.Publisher("camera/depth_registered/points", PointCloud2, queue_size=1,
                                  latch=True)
        cls.markers = []
        rospy.Subscriber("near/clusters", MarkerArray, lambda m: cls.markers.append(m))
        rospy.wait_for_service("recognize", timeout=30.0)
        cls.srv = rospy.ServiceProxy("recognize", Recognize)
        cls.good = cloud_msg(*scene())

    def publish(self, msg):
        msg.header.stamp = rospy.Time.now()
        self.pub.publish(msg)
        time.sleep(1.0)  # the node stores it (and looks up tf) before we ask

    def ask(self, x=BOX_AT[0], y=BOX_AT[1], frame="odom", queries=(), z=0.0):
        req = RecognizeRequest()
        req.target = PointStamped()
        req.target.header.frame_id = frame
        req.target.point.x, req.target.point.y, req.target.point.z = x, y, z
        req.queries = list(queries)
        return self.srv(req)

    def test_all(self):
        # one method: the cases share the node and must run in this order
        r = self.ask()
        self.assertFalse(r.result.success)
        self.assertIn("no cloud received", r.result.error)

        self.publish(self.good)
        r = self.ask()
        self.assertTrue(r.result.success, r.result.error)
        classes = list(r.result.classes)
        self.assertGreaterEqual(len(classes), 2)
        self.assertAlmostEqual(sum(r.result.probabilities), 1.0, places=4)
        self.assertIn(r.result.best_class, classes)
        self.assertGreater(r.result.n_points, 100)
        self.assertEqual(r.result.n_frames, 1)
        self.assertEqual(r.result.header.frame_id, "odom")
        self.assertAlmostEqual(r.result.position.x, BOX_AT[0], delta=0.06)
        self.assertAlmostEqual(r.result.position.y, BOX_AT[1], delta=0.03)
        self.assertAlmostEqual(r.result.position.z, 0.06, delta=0.04)
        self.assertEqual(r.cloud.width * r.cloud.height, r.result.n_points)
        deadline = time.time() + 5.0
        while not self.markers and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(self.markers, "no clusters published for rviz")
        cubes = [m for m in self.markers[-1].markers if m.ns == "near_clusters"]
        self.assertEqual(len(cubes), 1)

        # the queried subset is renormalised
        r = self.ask(queries=classes[:2])
        self.assertTrue(r.result.success, r.result.error)
        self.assertEqual(list(r.result.classes), classes[:2])
        self.assertAlmostEqual(sum(r.result.probabilities), 1.0, places=4)
        r = self.ask(queries=["teapot"])
        self.assertFalse(r.result.success)
        self.assertIn("teapot", r.result.error)

        # bad targets
        r = self.ask(x=0.6, y=-0.4)
        self.assertFalse(r.result.success)
        self.assertIn("no object within", r.result.error)
        r = self.ask(frame="nowhere")
        self.assertFalse(r.result.success)
        self.assertIn("nowhere", r.result.error)

        # bad clouds
        self.publish(cloud_msg(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint8)))
        r = self.ask()
        self.assertFalse(r.result.success)
        self.assertIn("empty", r.result.error)
        pts, _ = scene()
        self.publish(cloud_msg(pts))
        r = self.ask()
        self.assertFalse(r.result.success)
        self.assertIn("colour", r.result.error)
        nan = np.full((500, 3), np.nan, np.float32)
        self.publish(cloud_msg(nan, np.zeros((500, 3), np.uint8)))
        r = self.ask()
        self.assertFalse(r.result.success)
        self.assertIn("NaN", r.result.error)
        bad_frame = cloud_msg(*scene(), frame="unknown_camera")
        self.publish(bad_frame)
        r = self.ask()
        self.assertFalse(r.result.success)
        self.assertIn("unknown_camera", r.result.error)

        # and it still serves
        self.publish(self.good)
        r = self.ask()
        self.assertTrue(r.result.success, r.result.error)

        # the real Kinect frame of a mug on a table: the mug is one cluster
        if not os.path.exists(MUG_PCD):
            rospy.logwarn("skipping the mug check: %s is absent", MUG_PCD)
            return
        self.markers.clear()
        self.publish(cloud_msg(*read_pcd_xyzrgba(MUG_PCD), frame=MUG_CAMERA))
        r = self.ask(x=0.064, y=0.066, z=0.757, frame=MUG_CAMERA)  # the mug, camera frame
        self.assertTrue(r.result.success, r.result.error)
        self.assertGreater(r.result.n_points, 500)
        pts = np.frombuffer(r.cloud.data, "<f4").reshape(-1, r.cloud.point_step // 4)[:, :3]
        extent = pts.max(axis=0) - pts.min(axis=0)
        self.assertLess(extent.max(), 0.18, f"mug cluster extent {extent}")
        self.assertGreater(extent[2], 0.07)  # about 10 cm tall (odom z is up)
        deadline = time.time() + 5.0
        while not self.markers and time.time() < deadline:
            time.sleep(0.1)
        cubes = [m for m in self.markers[-1].markers if m.ns == "near_clusters"]
        self.assertEqual(len(cubes), 1)


if __name__ == "__main__":
    rostest.rosrun("sos_cpp", "near_recognizer_io", NearRecognizerTest, sys.argv)
