#!/usr/bin/env python3
"""Tier 3: floor_segmenter on the simulator finds the objects ahead, where they are, with few extras.

The robot drives 2 m straight into the room of arena seed 1; every FloorObjectArray is checked
against sim_ground_truth/objects (world = odom at start, so odometry drift stays a few cm): the
sightings of tracks seen at least twice, as the mission trusts them.
"""
import math
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from sos_msgs.msg import FloorObjectArray, GroundTruthObjectArray


def placed(array) -> bool:
    return any(o.has_ground_pose for o in array.objects)


class TestFloorSegmenter(unittest.TestCase):
    def test_objects_found_and_located_against_ground_truth(self):
        arrays, truth = [], []
        rospy.Subscriber("floor_objects", FloorObjectArray, arrays.append)
        rospy.Subscriber("sim_ground_truth/objects", GroundTruthObjectArray, lambda m: truth.append(m))
        cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        t0 = rospy.Time.now()
        deadline = rospy.Time.now() + rospy.Duration(200)
        rate = rospy.Rate(10)
        while rospy.Time.now() < deadline and not rospy.is_shutdown():
            tw = Twist()
            tw.linear.x = 0.2 if (rospy.Time.now() - t0).to_sec() < 10.0 else 0.0
            cmd.publish(tw)
            if (rospy.Time.now() - t0).to_sec() > 12.0 and sum(map(placed, arrays)) >= 5:
                break
            rate.sleep()
        cmd.publish(Twist())
        self.assertTrue(truth, "no ground truth from the simulator")
        with_objects = [a for a in arrays if a.objects]
        # until the node's tf listener has connected to the simulator's /tf (tf is not latched),
        # its objects have no ground pose: that start-up (up to 5 s) is not counted, what follows
        # must keep it
        start = next((i for i, a in enumerate(with_objects) if placed(a)), None)
        self.assertIsNotNone(start, f"no object ever had a ground pose: {[a.diagnostic for a in arrays]}")
        first = (with_objects[start].header.stamp - t0).to_sec()
        self.assertLess(first, 5.0, f"the first ground pose came {first:.1f} s into the drive")
        with_objects = with_objects[start:]
        self.assertGreaterEqual(len(with_objects), 2, f"too few detections: {[a.diagnostic for a in arrays]}")
        gt = [(o.pose.position.x, o.pose.position.y) for o in truth[-1].objects]
        matched, extra, total, unplaced = 0, 0, 0, 0
        unplaced_at = set()
        for a in with_objects:
            self.assertEqual(a.header.frame_id, "odom")
            # every sighting is published with its track's view count; a track seen once may be
            # noise, so what is scored is what the mission trusts (min_blob_views: 2)
            for o in (o for o in a.objects if o.n_views >= 2):
                if not o.has_ground_pose:
                    unplaced += 1  # odom tf not there in time for that image: no world position
                    unplaced_at.add(round(a.header.stamp.to_sec(), 2))
                    continue
                total += 1
                x, y = o.ground_pose.pose.position.x, o.ground_pose.pose.position.y
                d = min(math.hypot(x - gx, y - gy) for gx, gy in gt)
                if d <= 0.1 * max(o.distance_m, 1.0) + 0.15:
                    matched += 1
                else:
                    extra += 1
        self.assertGreater(total, 0)
        self.assertLessEqual(unplaced, 0.25 * (total + unplaced),
                             f"{unplaced} objects without a ground pose, at sim s {sorted(unplaced_at)}")
        rospy.loginfo("floor_segmenter test: %d arrays with objects after %d at start-up, %d/%d objects "
                      "matched ground truth, %d without a ground pose (at sim s %s)",
                      len(with_objects), start, matched, total, unplaced, sorted(unplaced_at))
        # most published objects are real objects, located within ~10 % of their distance
        self.assertGreaterEqual(matched / total, 0.75, f"{matched}/{total} matched")
        self.assertLessEqual(extra / len(with_objects), 1.5, f"{extra} unmatched in {len(with_objects)} arrays")
        ids = {o.id for a in with_objects for o in a.objects}
        self.assertLessEqual(len(ids), len(gt) + 3, "ids are not stable across frames")


if __name__ == "__main__":
    rospy.init_node("test_floor_segmenter")
    rostest.rosrun("sos_bringup", "floor_segmenter_sim", TestFloorSegmenter)
