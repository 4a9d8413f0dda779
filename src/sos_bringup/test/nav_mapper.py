#!/usr/bin/env python3
"""rostest: octomap_mapper maps a synthetic wall and survives NaN clouds and missing tf."""
import math
import os
import tempfile
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import PointCloud2, PointField
from std_srvs.srv import Empty

from sos_msgs.srv import SaveMap


def cloud(points, frame):
    pts = np.asarray(points, np.float32).reshape(-1, 3)
    m = PointCloud2()
    m.header.stamp = rospy.Time.now()
    m.header.frame_id = frame
    m.height, m.width = 1, len(pts)
    m.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    m.point_step, m.row_step = 12, 12 * len(pts)
    m.is_dense = False
    m.data = pts.tobytes()
    return m


def wall_in_camera(distance=2.0):
    """A wall `distance` m ahead of an optical frame (z forward, y down) 0.45 m above the floor."""
    xs, ys = np.meshgrid(np.linspace(-1, 1, 60), np.linspace(-0.5, 0.4, 30))
    return np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, distance)], axis=1)


class NavMapper(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.maps, cls.logs = [], []
        rospy.Subscriber("map", OccupancyGrid, cls.on_map, queue_size=10)
        rospy.Subscriber("/rosout_agg", Log, cls.on_log, queue_size=100)
        rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=100)
        cls.pub = rospy.Publisher("cloud", PointCloud2, queue_size=10)
        cls.tf = tf2_ros.StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "odom", "camera_optical"
        t.header.stamp = rospy.Time.now()
        t.transform.translation.z = 0.45
        # optical (z fwd, x right, y down) -> odom (x fwd, y left, z up)
        t.transform.rotation.x, t.transform.rotation.y = -0.5, 0.5
        t.transform.rotation.z, t.transform.rotation.w = -0.5, 0.5
        cls.tf.sendTransform(t)
        rospy.wait_for_service("octomap_mapper/save", 30)
        end = time.monotonic() + 10
        while cls.pub.get_num_connections() == 0 and time.monotonic() < end:
            time.sleep(0.05)

    @classmethod
    def on_map(cls, m):
        with cls.lock:
            cls.maps.append(m)

    @classmethod
    def on_log(cls, m):
        with cls.lock:
            cls.logs.append(m.msg)

    def publish_until_map(self, msg, timeout=10.0):
        with self.lock:
            n = len(self.maps)
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            msg.header.stamp = rospy.Time.now()
            self.pub.publish(msg)
            time.sleep(0.3)
            with self.lock:
                if len(self.maps) > n:
                    return self.maps[-1]
        return None

    def occupied_at(self, m, x, y):
        i = int(math.floor((x - m.info.origin.position.x) / m.info.resolution))
        j = int(math.floor((y - m.info.origin.position.y) / m.info.resolution))
        if not (0 <= i < m.info.width and 0 <= j < m.info.height):
            return None
        return m.data[j * m.info.width + i]

    def wait_log(self, text, timeout=10.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            with self.lock:
                if any(text in s for s in self.logs):
                    return True
            time.sleep(0.1)
        return False

    def test_wall_bad_clouds_save_reset(self):
        m = self.publish_until_map(cloud(wall_in_camera(2.0), "camera_optical"))
        self.assertIsNotNone(m, "no map after a valid cloud")
        self.assertEqual(m.header.frame_id, "odom")
        self.assertEqual(self.occupied_at(m, 2.02, 0.0), 100)
        self.assertEqual(self.occupied_at(m, 1.0, 0.0), -1)  # rays pass above the floor band

        nan = np.full((100, 3), np.nan)
        self.pub.publish(cloud(nan, "camera_optical"))
        self.assertTrue(self.wait_log("no finite points"), "no warning about the NaN cloud")
        self.pub.publish(cloud(wall_in_camera(), "nowhere"))
        self.assertTrue(self.wait_log("no transform from cloud frame 'nowhere'"),
                        "no warning about the missing tf")

        path = os.path.join(tempfile.mkdtemp(), "map.bt")
        r = rospy.ServiceProxy("octomap_mapper/save", SaveMap)(path)
        self.assertTrue(r.success, r.message)
        self.assertGreater(os.path.getsize(path), 100)
        r = rospy.ServiceProxy("octomap_mapper/save", SaveMap)("/no/such/dir/map.bt")
        self.assertFalse(r.success)
        self.assertIn("cannot open", r.message)
        rospy.ServiceProxy("octomap_mapper/reset", Empty)()
        time.sleep(0.5)
        with self.lock:
            last = self.maps[-1]
        self.assertFalse(any(v == 100 for v in last.data), "reset left occupied cells")
        m = self.publish_until_map(cloud(wall_in_camera(3.0), "camera_optical"))
        self.assertIsNotNone(m)
        self.assertEqual(self.occupied_at(m, 3.02, 0.0), 100)
        self.assertNotEqual(self.occupied_at(m, 2.02, 0.0), 100)


if __name__ == "__main__":
    rospy.init_node("nav_mapper_test")
    rostest.rosrun("sos_bringup", "nav_mapper", NavMapper)
