#!/usr/bin/env python3
"""Tier 2: viewpoint_planner publishes a CVOP and viewpoints inside the VOP ring around a blob."""
import math
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from sos_msgs.msg import CvopGrid, ExistenceBelief, ExistenceBeliefArray, QueryBelief, ViewpointArray


class TestViewpointPlanner(unittest.TestCase):
    def test_viewpoints_ring_the_blob_and_cvop_matches_the_map(self):
        vps, cvops = [], []
        rospy.Subscriber("viewpoints", ViewpointArray, vps.append)
        rospy.Subscriber("cvops", CvopGrid, cvops.append)
        map_pub = rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True)
        bel_pub = rospy.Publisher("beliefs", ExistenceBeliefArray, queue_size=1, latch=True)
        tfb = tf2_ros.StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "map", "base_footprint"
        t.transform.translation.x, t.transform.translation.y = -1.8, -1.8
        t.transform.rotation.w = 1.0
        tfb.sendTransform(t)
        m = OccupancyGrid()
        m.header.frame_id = "map"
        m.info.resolution, m.info.width, m.info.height = 0.05, 80, 80
        m.info.origin.position.x = m.info.origin.position.y = -2.0
        m.info.origin.orientation.w = 1.0
        m.data = [0] * (80 * 80)
        map_pub.publish(m)
        b = ExistenceBelief(object_id=7, candidate=True)
        b.pose.pose.orientation.w = 1.0
        b.beliefs = [QueryBelief(query="round", ep=0.9, yaw=0.0)]
        arr = ExistenceBeliefArray(beliefs=[b])
        arr.header.frame_id = "map"
        bel_pub.publish(arr)
        deadline = rospy.Time.now() + rospy.Duration(30)
        while not (vps and vps[-1].viewpoints and cvops) and rospy.Time.now() < deadline \
                and not rospy.is_shutdown():
            rospy.sleep(0.2)
        self.assertTrue(cvops, "no CVOP published")
        self.assertEqual(cvops[-1].object_id, 7)
        self.assertEqual(len(cvops[-1].data), 80 * 80)
        self.assertAlmostEqual(max(cvops[-1].data), 0.81, places=4)  # EP 0.9 x VOP 0.9
        self.assertTrue(vps and vps[-1].viewpoints, "no viewpoint published")
        for v in vps[-1].viewpoints:
            d = math.hypot(v.pose.position.x, v.pose.position.y)
            self.assertTrue(0.75 <= d < 1.5, d)
            self.assertEqual(list(v.object_ids), [7])
            # one blob: its own eq. 7 is the viewpoint's success (float32 in the message)
            self.assertEqual(len(v.success_per_blob), 1)
            self.assertAlmostEqual(v.success_per_blob[0], v.success_probability, places=5)
            self.assertGreater(v.path_length_m, 0.0)
            self.assertTrue(v.approach.poses)


if __name__ == "__main__":
    rospy.init_node("test_viewpoint_planner")
    rostest.rosrun("sos_py", "viewpoint_planner_io", TestViewpointPlanner)
