#!/usr/bin/env python3
"""rostest of near_recognizer: answers for a box on the floor, the status of bad clouds and
targets (the node keeps serving), approach frames taken by ~capture, and sos_near_classify giving
exactly the node's answer on the same frames written as PCD files."""
import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PointStamped, TransformStamped
from sensor_msgs.msg import PointCloud2, PointField
from roslib.packages import find_node, get_pkg_dir
from sos_msgs.msg import RecognitionResult as Result
from sos_msgs.srv import Recognize, RecognizeRequest
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

CAMERA = "camera_link"  # 0.6 m above odom, axes as odom
CAMERA2 = "camera_link_2"  # a second approach pose: 5 cm left, 3 cm back, turned 4 degrees
BOX_AT = (1.0, 0.0)     # m, in odom
MODEL = os.path.join(get_pkg_dir("sos_cpp"), "test", "data", "tiny_model")


def f32(v):
    """v rounded to float32, as a PCD's VIEWPOINT keeps it (so tf and the file hold one pose)."""
    return [float(x) for x in np.asarray(v, np.float32)]


def yaw_quaternion(deg):
    a = math.radians(deg) / 2
    return f32([math.cos(a), 0.0, 0.0, math.sin(a)])  # w x y z


POSES = {CAMERA: (f32([0.0, 0.0, 0.6]), f32([1.0, 0.0, 0.0, 0.0])),
         CAMERA2: (f32([-0.03, 0.05, 0.6]), yaw_quaternion(4.0))}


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


def rotation(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def seen_from(frame, pts):
    """Points of the CAMERA-frame scene as the camera `frame` sees them."""
    world = pts.astype(float) + np.array(POSES[CAMERA][0])
    t, q = POSES[frame]
    return ((world - t) @ rotation(q)).astype(np.float32)


def write_pcd(path, pts, cols, frame):
    """A binary PCD of x y z rgb with the pose of `frame` in VIEWPOINT."""
    t, (w, x, y, z) = POSES[frame]
    rgb = np.array([(int(r) << 16) | (int(g) << 8) | int(b) for r, g, b in cols], np.uint32)
    data = np.empty(len(pts), [("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
    data["x"], data["y"], data["z"], data["rgb"] = pts[:, 0], pts[:, 1], pts[:, 2], rgb
    head = ("VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
            f"WIDTH {len(pts)}\nHEIGHT 1\nVIEWPOINT " + " ".join("%.9g" % v for v in (*t, w, x, y, z))
            + f"\nPOINTS {len(pts)}\nDATA binary\n")
    with open(path, "wb") as f:
        f.write(head.encode() + data.tobytes())


def tool_answer(target, files):
    """sos_near_classify on PCD files, with its default parameters (the package's config)."""
    tool = find_node("sos_cpp", "sos_near_classify")[0]
    out = subprocess.run([tool, "--model", MODEL, "--target", ",".join(repr(float(v)) for v in target),
                          *files], capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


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
        # the PCL sample camera: optical axes (z forward, y down) pitched 33 deg down, 1 m up
        p = math.radians(33.0)
        R = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], float)  # optical -> level (z up)
        Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
        POSES[MUG_CAMERA] = (f32([0.0, 0.0, 1.0]), f32(quaternion(Ry @ R)))
        cls.tf = tf2_ros.StaticTransformBroadcaster()
        now = rospy.Time.now()
        msgs = []
        for frame, (pos, q) in POSES.items():
            t = TransformStamped()
            t.header.stamp = now
            t.header.frame_id, t.child_frame_id = "odom", frame
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = pos
            (t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
             t.transform.rotation.z) = q
            msgs.append(t)
        cls.tf.sendTransform(msgs)
        cls.pub = rospy.Publisher("camera/depth_registered/points", PointCloud2, queue_size=1,
                                  latch=True)
        cls.markers = []
        rospy.Subscriber("near/clusters", MarkerArray, lambda m: cls.markers.append(m))
        rospy.wait_for_service("recognize", timeout=30.0)
        cls.srv = rospy.ServiceProxy("recognize", Recognize)
        cls.capture = rospy.ServiceProxy("near_recognizer/capture", Trigger)
        cls.good = cloud_msg(*scene())
        cls.work = tempfile.mkdtemp(prefix="near_recognizer_test_")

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

    def refused(self, r, status, words):
        self.assertFalse(r.result.success)
        self.assertEqual(r.result.status, status, r.result.error)
        self.assertIn(words, r.result.error)

    def cubes(self):
        deadline = time.time() + 5.0
        while not self.markers and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(self.markers, "no clusters published for rviz")
        return [m for m in self.markers[-1].markers if m.ns == "near_clusters"]

    def same_as_tool(self, r, target, frames):
        """The tool on the same frames (PCD files, VIEWPOINT = the tf pose) says exactly this."""
        files = []
        for k, (pts, cols, frame) in enumerate(frames):
            files.append(os.path.join(self.work, f"frame_{k}.pcd"))
            write_pcd(files[-1], pts, cols, frame)
        a = tool_answer(target, files)
        res = r.result
        self.assertEqual(a["status"], res.status)
        self.assertEqual(a["classes"], list(res.classes))
        self.assertEqual(a["n_points"], res.n_points)
        self.assertEqual(a["n_returns"], res.n_returns)
        self.assertEqual(a["frames_used"], res.n_frames)
        self.assertEqual([f["status"] for f in a["frames"]], list(res.frame_status))
        self.assertEqual(list(np.float32(a["probabilities"])), list(np.float32(res.probabilities)))
        self.assertEqual(a["predicted"] or "", res.best_class)
        if a["centroid"] is not None:
            np.testing.assert_allclose(a["centroid"], [res.position.x, res.position.y, res.position.z],
                                       atol=1e-4)

    def test_all(self):
        # one method: the cases share the node and must run in this order
        self.refused(self.ask(), Result.STATUS_COULD_NOT_LOOK, "no cloud received")
        self.check_answer()
        self.check_bad_input()
        self.check_capture()
        self.check_mug()

    def check_answer(self):
        self.publish(self.good)
        r = self.ask()
        self.assertTrue(r.result.success, r.result.error)
        self.assertEqual(r.result.status, Result.STATUS_RECOGNIZED)
        classes = list(r.result.classes)
        self.assertGreaterEqual(len(classes), 2)
        self.assertEqual(len(r.result.probabilities), len(classes))
        self.assertAlmostEqual(sum(r.result.probabilities), 1.0, places=4)
        self.assertEqual(r.result.best_class, classes[int(np.argmax(r.result.probabilities))])
        self.assertGreater(r.result.n_points, 100)
        self.assertGreaterEqual(r.result.n_returns, r.result.n_points)
        self.assertEqual(r.result.n_frames, 1)
        self.assertEqual(list(r.result.frame_status), ["used"])
        self.assertEqual(r.result.header.frame_id, "odom")
        self.assertAlmostEqual(r.result.position.x, BOX_AT[0], delta=0.06)
        self.assertAlmostEqual(r.result.position.y, BOX_AT[1], delta=0.03)
        self.assertAlmostEqual(r.result.position.z, 0.06, delta=0.04)
        self.assertEqual(r.cloud.width * r.cloud.height, r.result.n_points)
        self.assertEqual(len(self.cubes()), 1)
        self.same_as_tool(r, (*BOX_AT, 0.0), [(*scene(), CAMERA)])

        # the queried subset is renormalised in query_*; the all-class answer stays as it is
        q = self.ask(queries=classes[1:2])
        self.assertTrue(q.result.success, q.result.error)
        self.assertEqual(list(q.result.query_classes), classes[1:2])
        self.assertEqual(list(q.result.query_probabilities), [1.0])
        self.assertEqual(q.result.query_best_class, classes[1])
        self.assertEqual(list(q.result.probabilities), list(r.result.probabilities))
        self.assertEqual(q.result.best_class, r.result.best_class)
        self.refused(self.ask(queries=["teapot"]), Result.STATUS_ERROR, "teapot")

    def check_bad_input(self):
        # targets: floor only there (looked, nothing), out of view, a frame without tf
        r = self.ask(x=0.6, y=-0.4)
        self.refused(r, Result.STATUS_NO_OBJECT, "no object within")
        self.assertEqual(r.result.n_returns, 0)
        self.same_as_tool(r, (0.6, -0.4, 0.0), [(*scene(), CAMERA)])
        self.refused(self.ask(x=5.0, y=3.0), Result.STATUS_NO_DEPTH, "no depth within")
        self.refused(self.ask(frame="nowhere"), Result.STATUS_ERROR, "nowhere")
        # clouds the node cannot look with
        self.publish(cloud_msg(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint8)))
        self.refused(self.ask(), Result.STATUS_COULD_NOT_LOOK, "empty")
        pts, _ = scene()
        self.publish(cloud_msg(pts))
        self.refused(self.ask(), Result.STATUS_COULD_NOT_LOOK, "colour")
        nan = np.full((500, 3), np.nan, np.float32)
        self.publish(cloud_msg(nan, np.zeros((500, 3), np.uint8)))
        self.refused(self.ask(), Result.STATUS_COULD_NOT_LOOK, "NaN")
        self.publish(cloud_msg(*scene(), frame="unknown_camera"))
        self.refused(self.ask(), Result.STATUS_COULD_NOT_LOOK, "unknown_camera")
        c = self.capture()
        self.assertFalse(c.success)
        self.assertIn("unknown_camera", c.message)
        # and it still serves
        self.publish(self.good)
        r = self.ask()
        self.assertTrue(r.result.success, r.result.error)

    def check_capture(self):
        pts, cols = scene()
        frames = [(pts, cols, CAMERA), (seen_from(CAMERA2, pts), cols, CAMERA2)]
        for p, c, frame in frames:
            self.publish(cloud_msg(p, c, frame=frame))
            ok = self.capture()
            self.assertTrue(ok.success, ok.message)
        r = self.ask()
        self.assertTrue(r.result.success, r.result.error)
        self.assertEqual(r.result.n_frames, 2)
        self.assertEqual(list(r.result.frame_status), ["used", "used"])
        self.same_as_tool(r, (*BOX_AT, 0.0), frames)
        # the captures were used once: the next answer is the newest cloud's
        r = self.ask()
        self.assertEqual(r.result.n_frames, 1)

    def test_bad_configuration(self):
        """A parameter out of its range stops the node at start, naming it; a model that cannot
        be loaded is an ERROR at start and an error answer naming the file on every request."""
        node = find_node("sos_cpp", "near_recognizer")[0]
        r = subprocess.run([node, "__name:=near_bad_roi", "_roi_radius:=100.0"], capture_output=True,
                           text=True, timeout=30)
        self.assertEqual(r.returncode, 1)
        self.assertIn("~roi_radius = 100 is outside its range 0.05 - 1 m", r.stdout + r.stderr)
        empty = tempfile.mkdtemp(prefix="near_model_")
        proc = subprocess.Popen([node, "__name:=near_bad_model", f"_model_dir:={empty}",
                                 "recognize:=bad_model/recognize"], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        try:
            rospy.wait_for_service("bad_model/recognize", timeout=30.0)
            for _ in range(2):
                req = RecognizeRequest()
                req.target.header.frame_id = "odom"
                res = rospy.ServiceProxy("bad_model/recognize", Recognize)(req).result
                self.assertEqual(res.status, Result.STATUS_ERROR)
                self.assertIn(f"{empty}/vocabulary.yaml", res.error)
        finally:
            proc.terminate()
            out = proc.communicate(timeout=30)[0]
        self.assertIn("ERROR", out)
        self.assertIn(f"{empty}/vocabulary.yaml", out)

    def check_mug(self):
        # the real Kinect frame of a mug on a table: the mug is one cluster, as the tool says
        if not os.path.exists(MUG_PCD):
            rospy.logwarn("skipping the mug check: %s is absent", MUG_PCD)
            return
        self.markers.clear()
        pts, cols = read_pcd_xyzrgba(MUG_PCD)
        self.publish(cloud_msg(pts, cols, frame=MUG_CAMERA))
        t, q = POSES[MUG_CAMERA]
        mug = rotation(q) @ np.array([0.064, 0.066, 0.757]) + t  # the mug, in odom
        r = self.ask(*mug[:2], z=float(mug[2]))
        self.assertTrue(r.result.success, r.result.error)
        self.assertGreater(r.result.n_points, 500)
        cloud = np.frombuffer(r.cloud.data, "<f4").reshape(-1, r.cloud.point_step // 4)[:, :3]
        extent = cloud.max(axis=0) - cloud.min(axis=0)
        self.assertLess(extent.max(), 0.18, f"mug cluster extent {extent}")
        self.assertGreater(extent[2], 0.07)  # about 10 cm tall (odom z is up)
        self.assertEqual(len(self.cubes()), 1)
        self.same_as_tool(r, mug, [(pts, cols, MUG_CAMERA)])


if __name__ == "__main__":
    rostest.rosrun("sos_cpp", "near_recognizer_io", NearRecognizerTest, sys.argv)
