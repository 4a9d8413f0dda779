#!/usr/bin/env python3
"""rostest: the bag enroll.launch records from live topics is one ./sos enroll reads."""
import os
import time
import unittest

import numpy as np
import rospy
import rostest

from sos_py.enroll.bag import CaptureError, read_capture


class EnrollRecord(unittest.TestCase):
    def test_recording_is_a_capture(self):
        bag = rospy.get_param("~bag")
        end = time.monotonic() + 150.0                # rosbag renames .bag.active when it stops
        while time.monotonic() < end and not os.path.isfile(bag):
            time.sleep(0.5)
        self.assertTrue(os.path.isfile(bag), f"{bag} not written")
        try:
            frames, summary = read_capture(bag)
        except CaptureError as e:
            import rosbag
            with rosbag.Bag(bag) as b:
                counts = {t: i.message_count for t, i in b.get_type_and_topic_info().topics.items()}
            self.fail(f"{e} (messages per topic: {counts})")
        finally:
            os.remove(bag)
        self.assertGreaterEqual(summary["frames"], 3, summary)
        f = frames[-1]
        self.assertEqual(f.rgb.shape[:2], f.depth.shape)
        self.assertGreater(float(np.isfinite(f.depth).mean()), 0.3)       # the floor and the mug
        self.assertEqual(summary["sim_objects"], [])       # live topics: no ground truth was recorded
        self.assertGreater(f.T_odom_optical[2, 3], 0.2)          # the Kinect on the base


if __name__ == "__main__":
    rospy.init_node("rostest_enroll_record")
    rostest.rosrun("sos_bringup", "enroll_record", EnrollRecord)
