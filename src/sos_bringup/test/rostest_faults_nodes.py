#!/usr/bin/env python3
"""rostest (issue 26): bad inputs and bad configuration, node by node. Each case states what the
node must answer; on the code before the issue a grey image passed as colour (three equal
channels), a 320 x 240 image was cropped as a 640 x 480 one, a truncated one raised on every
frame, and an unknown ~mission key was ignored."""
import os
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Point32, TransformStamped
from sensor_msgs.msg import CameraInfo, Image, RegionOfInterest
from sos_msgs.msg import ExistenceBeliefArray, FloorObject, FloorObjectArray
from sos_msgs.srv import Recognize, RecognizeRequest
from tf2_ros import StaticTransformBroadcaster

from sos_py.sim.world import render_object_view

W, H = 640, 480


def image(rgb, encoding="rgb8", stamp=None, cut=0):
    """An Image of ``rgb`` (H x W x 3) as ``encoding`` (mono8: its grey), ``cut`` bytes short."""
    a = rgb.mean(axis=2).astype(np.uint8) if encoding == "mono8" else np.ascontiguousarray(rgb)
    msg = Image(height=a.shape[0], width=a.shape[1], encoding=encoding, step=a.shape[1] * (a.ndim == 3 and 3 or 1))
    msg.data = a.tobytes()[:a.nbytes - cut]
    msg.header.stamp, msg.header.frame_id = stamp or rospy.Time.now(), "camera_rgb_optical_frame"
    return msg


def camera_info():
    m = CameraInfo(width=W, height=H)
    m.K = [525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1]
    m.header.frame_id = "camera_rgb_optical_frame"
    return m


class Latest:
    """The newest status per name on /diagnostics, and every message of a topic."""

    def __init__(self):
        self.lock, self.status, self.msgs = threading.Lock(), {}, []
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._diag, queue_size=50)

    def _diag(self, msg):
        with self.lock:
            for st in msg.status:
                self.status[st.name] = st

    def values(self, name, timeout=10.0, until=lambda v: True):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                st = self.status.get(name)
            if st is not None and until({kv.key: kv.value for kv in st.values}):
                return {kv.key: kv.value for kv in st.values}, st
            time.sleep(0.1)
        return ({kv.key: kv.value for kv in st.values}, st) if st is not None else ({}, None)


def send_frames(pub, info_pub, make, n, out, rate=5.0):
    """Publish ``n`` frames made by ``make(stamp)``, each after its camera_info; the arrays the
    node answered with (``out``) after the last one."""
    before = len(out)
    for _ in range(n):
        stamp = rospy.Time.now()
        info = camera_info()
        info.header.stamp = stamp
        info_pub.publish(info)
        pub.publish(make(stamp))
        rospy.sleep(1.0 / rate)
    end = time.time() + 5.0
    while len(out) < before + n and time.time() < end:
        time.sleep(0.05)
    return out[before:]


class Faults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.latest = Latest()
        from scipy.spatial.transform import Rotation

        from sos_py.common.camera import optical_from_base
        tf = TransformStamped()
        tf.header.frame_id, tf.child_frame_id = "odom", "base_footprint"
        tf.transform.rotation.w = 1.0
        mount = TransformStamped()            # the Kinect on its mast, as robot.yaml has it
        mount.header.frame_id, mount.child_frame_id = "base_footprint", "camera_rgb_optical_frame"
        T = optical_from_base(0.45, 10.0, 0.05)
        t, q = mount.transform.translation, mount.transform.rotation
        t.x, t.y, t.z = (float(v) for v in T[:3, 3])
        q.x, q.y, q.z, q.w = (float(v) for v in Rotation.from_matrix(T[:3, :3]).as_quat())
        cls.tfb = StaticTransformBroadcaster()
        cls.tfb.sendTransform([tf, mount])
        cls.frame = render_object_view("mug", 5.0, 30.0)
        cls.info_pub = rospy.Publisher("camera_info", CameraInfo, queue_size=5, latch=True)
        cls.info_pub.publish(camera_info())
        rospy.sleep(1.0)

    def test_floor_segmenter_refuses_bad_images_by_cause_and_goes_on(self):
        arrays = []
        rospy.Subscriber("detections_out", FloorObjectArray, arrays.append, queue_size=50)
        pub = rospy.Publisher("floor_image", Image, queue_size=10)
        rospy.sleep(1.0)
        rgb = self.frame.rgb
        small = rgb[::2, ::2]
        cases = [("mono8", lambda s: image(rgb, "mono8", s), "encoding mono8"),
                 ("320x240", lambda s: image(small, stamp=s), "size 320x240 (camera_info 640x480)"),
                 ("truncated", lambda s: image(rgb, stamp=s, cut=1000), "data shorter than height x step")]
        for what, make, cause in cases:
            got = send_frames(pub, self.info_pub, make, 4, arrays)
            self.assertEqual(len(got), 4, f"{what}: every refused frame gets its (empty) array")
            for a in got:
                self.assertEqual(len(a.objects), 0)
                self.assertIn("image refused", a.diagnostic, what)
            values, st = self.latest.values("floor_segmenter: inputs",
                                            until=lambda v, c=cause: v.get(f"refused image: {c}") == "4")
            self.assertEqual(values.get(f"refused image: {cause}"), "4", f"{what}: {values}")
        self.assertEqual(st.level, 1, "a recent refusal is a warning")
        # alive and working: good frames are taken (no refusal in their arrays)
        got = send_frames(pub, self.info_pub, lambda s: image(rgb, stamp=s), 3, arrays)
        self.assertEqual(len(got), 3)
        self.assertTrue(all("refused" not in a.diagnostic for a in got), [a.diagnostic for a in got])

    def test_far_guess_refuses_bad_images_and_still_believes_from_good_ones(self):
        beliefs = []
        rospy.Subscriber("beliefs", ExistenceBeliefArray, beliefs.append, queue_size=50)
        img_pub = rospy.Publisher("image", Image, queue_size=10)
        det_pub = rospy.Publisher("detections", FloorObjectArray, queue_size=10)
        rospy.sleep(1.0)
        rgb, mug = self.frame.rgb, self.frame.seg == 1
        small = rgb[::2, ::2]

        def view(make, n=3):
            before = len(beliefs)
            for _ in range(n):
                stamp = rospy.Time.now()
                img_pub.publish(make(stamp))
                det = FloorObjectArray()
                det.header.stamp, det.header.frame_id = stamp, "odom"
                det.objects = [floor_object(7, mug, stamp)]
                det_pub.publish(det)
                rospy.sleep(0.4)
            end = time.time() + 5.0
            while len(beliefs) < before + n and time.time() < end:
                time.sleep(0.05)
            self.assertGreaterEqual(len(beliefs), before + n, "every detections message gets its beliefs")
            return {b.object_id: b for b in beliefs[-1].beliefs}[7]
        for make, cause in ((lambda s: image(rgb, "mono8", s), "encoding mono8"),
                            (lambda s: image(small, stamp=s), "size 320x240 (camera_info 640x480)"),
                            (lambda s: image(rgb, stamp=s, cut=10), "data shorter than height x step")):
            b = view(make)
            self.assertEqual(b.n_views, 0, f"{cause}: a refused image is no view")
            values, _ = self.latest.values("far_guess: inputs", until=lambda v, c=cause: v.get(f"refused image: {c}") == "3")
            self.assertEqual(values.get(f"refused image: {cause}"), "3", values)
        b = view(lambda s: image(rgb, stamp=s), n=2)
        self.assertGreaterEqual(b.n_views, 1)
        self.assertGreater({q.query: q.ep for q in b.beliefs}["mug"], 0.45)
        self.assertEqual(rospy.get_param("/far_guess/queries_active"), ["mug", "cup", "phone"])

    def test_a_typo_in_the_executive_mission_parameters_stops_it_naming_the_key(self):
        t0 = time.time()
        p = subprocess.run(["rosrun", "sos_py", "executive", "__name:=executive_typo", "_mission/budget_mm:=5.0"],
                           capture_output=True, text=True, timeout=60)
        self.assertLess(time.time() - t0, 30.0)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        self.assertIn("unknown parameter ~mission/budget_mm (did you mean ~mission/budget_m?)", p.stdout + p.stderr)
        rospy.delete_param("/executive_typo")

    def test_a_corrupt_recognizer_model_is_named_in_the_node_and_every_answer(self):
        with tempfile.TemporaryDirectory() as d:
            for f in ("vocabulary.yaml", "classifier.yaml"):
                with open(os.path.join(d, f), "w") as fh:
                    fh.write("%YAML:1.0\nnot: [a, model\n")
            node = subprocess.Popen(["rosrun", "sos_cpp", "near_recognizer", "__name:=near_corrupt",
                                     f"_model_dir:={d}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            try:
                end = time.time() + 30
                while not rospy.has_param("/near_corrupt/model_problem") and time.time() < end:
                    time.sleep(0.2)
                problem = rospy.get_param("/near_corrupt/model_problem", "")
                self.assertIn(f"cannot load the model in {d}", problem)
                self.assertEqual(rospy.get_param("/near_corrupt/classes"), [])
                rospy.wait_for_service("recognize", timeout=20)
                req = RecognizeRequest()
                req.target.header.frame_id = "odom"
                res = rospy.ServiceProxy("recognize", Recognize)(req).result
                self.assertEqual(res.status, "error")
                self.assertIn(d, res.error)
                self.assertIsNone(node.poll(), "the node serves on")
            finally:
                node.terminate()
                node.wait(timeout=20)


def floor_object(oid, mask_full, stamp):
    ys, xs = np.nonzero(mask_full)
    x0, x1, y0, y1 = xs.min(), xs.max() + 1, ys.min(), ys.max() + 1
    obj = FloorObject(id=oid, area_px=int(mask_full.sum()), n_views=1)
    obj.header.stamp, obj.header.frame_id = stamp, "odom"
    obj.bbox = RegionOfInterest(x_offset=int(x0), y_offset=int(y0), width=int(x1 - x0), height=int(y1 - y0))
    m = (mask_full[y0:y1, x0:x1] * 255).astype(np.uint8)
    obj.mask = Image(height=m.shape[0], width=m.shape[1], encoding="mono8", step=m.shape[1], data=m.tobytes())
    obj.contour = [Point32(x=float(x), y=float(y)) for x, y in [(x0, y0), (x1 - 1, y0), (x1 - 1, y1 - 1), (x0, y1 - 1)]]
    obj.has_ground_pose = True
    obj.ground_pose.pose.position.x = 5.0
    obj.ground_pose.pose.orientation.w = 1.0
    return obj


if __name__ == "__main__":
    rospy.init_node("rostest_faults_nodes")
    rostest.rosrun("sos_bringup", "faults_nodes", Faults)
