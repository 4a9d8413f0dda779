#!/usr/bin/env python3
"""Tier 3, bag replay: floor_segmenter on a recorded simulator drive, checked against the truth
recorded beside it.

The test records a bag (sos_py.sim.record_bag: arena seed 1, 9 frames 0.5 s apart, 0.3 m/s
straight ahead), plays it itself in stamp order with /clock (use_sim_time), after the node has
subscribed, and checks every published FloorObjectArray against sim_ground_truth/objects and
sim_ground_truth/odom from the same bag (world = odom at start; odometry drift is a few cm).
"""
import math
import os
import shutil
import sys
import tempfile
import threading
import time
import unittest

try:
    import pybullet  # noqa: F401  (the recorder renders with the ROS-free World)
except ImportError:  # started by Debian's python3: use the workspace venv
    _venv = os.path.join(os.environ.get("SOS_ROOT", ""), ".venv", "bin", "python3")
    if os.environ.get("SOS_BAG_REEXEC") != "1" and os.path.exists(_venv):
        os.environ["SOS_BAG_REEXEC"] = "1"
        os.execv(_venv, [_venv, os.path.abspath(__file__)] + sys.argv[1:])
    raise

import rosbag
import rospy
import rostest
from sos_msgs.msg import FloorObjectArray

from sos_py.sim.record_bag import TOPICS, record

SEED, FRAMES, FRAME_DT, SPEED = 1, 9, 0.5, 0.3
# 14 true objects are in view at the start (7 found at once here); a wall of blobs is dozens
MAX_PER_FRAME = 10
MAX_EXTRA_PER_FRAME = 2
FRAME_WAIT_S = 2.0         # wall s the node gets per image (returns early when it publishes)
# publish order within one stamp: the clock first, tf and depth before the image they go with
ORDER = {TOPICS["clock"]: 0, TOPICS["tf_static"]: 1, TOPICS["tf"]: 2, TOPICS["odom"]: 3,
         TOPICS["rgb_info"]: 4, TOPICS["depth_info"]: 4, TOPICS["depth"]: 5, TOPICS["rgb"]: 6}


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class TestFloorBag(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="sos_floor_bag_")
        cls.bag_path = os.path.join(cls.tmp, "floor_drive.bag")
        t0 = time.monotonic()
        cls.rec = record(cls.bag_path, seed=SEED, frames=FRAMES, frame_dt=FRAME_DT, speed=SPEED)
        rospy.loginfo("floor_bag: recorded %s (%.1f MB, %d frames, %.2f m) in %.1f s",
                      cls.bag_path, cls.rec.size_mb, cls.rec.images, cls.rec.distance_m,
                      time.monotonic() - t0)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def play(self, arrays):
        """Publish the bag in stamp order; returns (ground-truth objects, true poses by stamp)."""
        with rosbag.Bag(self.bag_path) as bag:
            msgs = [(t.to_nsec(), ORDER.get(topic, 3), topic, m)
                    for topic, m, t in bag.read_messages()]
        msgs.sort(key=lambda r: (r[0], r[1]))
        pubs = {}
        for _, _, topic, m in msgs:
            if topic not in pubs and topic not in (TOPICS["gt_objects"], TOPICS["gt_odom"]):
                pubs[topic] = rospy.Publisher(topic, type(m), queue_size=50,
                                              latch=topic == TOPICS["tf_static"])
        # the node's subscriptions (tf listener included) must be connected before playing
        needed = [TOPICS[k] for k in ("rgb", "rgb_info", "depth", "tf", "tf_static")]
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if all(pubs[t].get_num_connections() > 0 for t in needed) and self.sub.get_num_connections() > 0:
                break
            time.sleep(0.1)
        missing = [t for t in needed if pubs[t].get_num_connections() == 0]
        self.assertFalse(missing, f"floor_segmenter did not subscribe to {missing} within 60 s")
        time.sleep(0.5)
        truth, poses = None, {}
        for stamp_ns, _, topic, m in msgs:
            if topic == TOPICS["gt_objects"]:
                truth = m
                continue
            if topic == TOPICS["gt_odom"]:
                poses[stamp_ns] = (m.pose.pose.position.x, m.pose.pose.position.y,
                                   yaw_of(m.pose.pose.orientation))
                continue
            if topic == TOPICS["rgb"]:
                time.sleep(0.05)              # tf and depth first, on their own connections
                n = len(arrays)
                pubs[topic].publish(m)
                end = time.monotonic() + FRAME_WAIT_S
                while time.monotonic() < end and len(arrays) == n and not rospy.is_shutdown():
                    time.sleep(0.02)
                continue
            pubs[topic].publish(m)
            time.sleep(0.01 if topic != TOPICS["clock"] else 0.02)
        time.sleep(1.0)
        return truth, poses

    def test_detections_match_ground_truth(self):
        arrays = []
        lock = threading.Lock()

        def on_objects(msg):
            with lock:
                arrays.append(msg)

        self.sub = rospy.Subscriber("floor_objects", FloorObjectArray, on_objects)
        truth, poses = self.play(arrays)
        self.assertIsNotNone(truth, "the bag has no ground truth")
        self.assertTrue(poses, "the bag has no true poses")
        self.assertGreaterEqual(len(arrays), 2, f"too few segmentations: {[a.diagnostic for a in arrays]}")
        with_objects = [a for a in arrays if a.objects]
        self.assertTrue(with_objects, f"no objects published: {[a.diagnostic for a in arrays]}")
        gt = [(o.pose.position.x, o.pose.position.y) for o in truth.objects]
        stamps = sorted(poses)
        matched, total, near_found, extras = 0, 0, [], []
        for a in with_objects:
            self.assertEqual(a.header.frame_id, "odom")
            s = a.header.stamp.to_nsec()
            rx, ry, _ = poses[min(stamps, key=lambda k: abs(k - s))]
            extra = 0
            for o in a.objects:
                total += 1
                self.assertTrue(o.has_ground_pose)
                x, y = o.ground_pose.pose.position.x, o.ground_pose.pose.position.y
                d, (gx, gy) = min((math.hypot(x - gx, y - gy), (gx, gy)) for gx, gy in gt)
                r = math.hypot(gx - rx, gy - ry)
                ok = d <= 0.1 * max(o.distance_m, 1.0) + 0.15   # 10 % of distance + half an object
                rospy.loginfo("floor_bag: t=%.1f id %d at (%.2f, %.2f) %.2f m away, %d px: nearest "
                              "truth %.2f m off, %.2f m from the robot%s", a.header.stamp.to_sec(),
                              o.id, x, y, o.distance_m, o.area_px, d, r, "" if ok else " (extra)")
                if ok:
                    matched += 1
                    if 2.0 <= r <= 4.0:
                        near_found.append(round(r, 2))
                else:
                    extra += 1
            extras.append(extra)
        rospy.loginfo("floor_bag: %d segmentations, %d with objects (%s objects each), %d/%d objects "
                      "within 10 %% of their distance of the truth, unmatched per frame %s, true "
                      "objects 2-4 m away matched at %s m", len(arrays), len(with_objects),
                      [len(a.objects) for a in with_objects], matched, total, extras, near_found)
        self.assertGreaterEqual(matched / total, 0.7, f"only {matched}/{total} matched the ground truth")
        self.assertTrue(near_found, "no true object 2-4 m away was found")
        for a, extra in zip(with_objects, extras):
            self.assertLessEqual(len(a.objects), MAX_PER_FRAME,
                                 f"{len(a.objects)} objects in one frame: a wall of blobs")
            self.assertLessEqual(extra, MAX_EXTRA_PER_FRAME, f"{extra} unmatched objects in one frame")
        ids = {o.id for a in with_objects for o in a.objects}
        self.assertLessEqual(len(ids), len(gt) + 3, "ids are not stable across frames")

if __name__ == "__main__":
    rospy.init_node("test_floor_bag")
    rostest.rosrun("sos_bringup", "floor_segmenter_bag", TestFloorBag)
