#!/usr/bin/env python3
"""Tier 2: planner goes round a wall: the viewpoint nearer in a straight line is behind it."""
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from sos_msgs.msg import (ExistenceBelief, ExistenceBeliefArray, QueryBelief, SearchPlan, Viewpoint,
                          ViewpointArray)
from visualization_msgs.msg import MarkerArray


class TestPlanner(unittest.TestCase):
    def test_plan_uses_grid_path_lengths(self):
        plans, markers = [], []
        rospy.Subscriber("plan", SearchPlan, plans.append)
        rospy.Subscriber("plan_markers", MarkerArray, markers.append)
        tfb = tf2_ros.StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.stamp, t.header.frame_id, t.child_frame_id = rospy.Time.now(), "map", "base_footprint"
        t.transform.translation.x = t.transform.translation.y = 0.5
        t.transform.rotation.w = 1.0
        tfb.sendTransform(t)
        pm = rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True)
        pb = rospy.Publisher("beliefs", ExistenceBeliefArray, queue_size=1, latch=True)
        pv = rospy.Publisher("viewpoints", ViewpointArray, queue_size=1, latch=True)
        g = OccupancyGrid()
        g.header.frame_id = "map"
        g.info.resolution, g.info.width, g.info.height = 0.1, 60, 60
        g.info.origin.orientation.w = 1.0
        d = np.zeros((60, 60), np.int8)
        d[:50, 15] = 100                              # wall at x = 1.5 m up to y = 5 m
        g.data = d.ravel().tolist()
        b = ExistenceBeliefArray()
        b.header.frame_id = "map"
        for oid, x, y in ((1, 2.3, 0.5), (2, 0.5, 4.3)):
            e = ExistenceBelief(object_id=oid, candidate=True)
            e.pose.pose.position.x, e.pose.pose.position.y = x, y
            e.beliefs = [QueryBelief(query="mug", ep=0.6)]
            b.beliefs.append(e)
        v = ViewpointArray()
        v.header.frame_id = "map"
        for vid, oid, x, y in ((10, 1, 2.0, 0.5), (20, 2, 0.5, 3.5)):
            m = Viewpoint(id=vid, object_ids=[oid], success_probability=0.5)
            m.pose.position.x, m.pose.position.y = x, y
            m.pose.orientation.w = 1.0
            v.viewpoints.append(m)
        pm.publish(g)
        pb.publish(b)
        pv.publish(v)
        deadline = rospy.Time.now() + rospy.Duration(30)
        while rospy.Time.now() < deadline and not rospy.is_shutdown():
            if plans and plans[-1].chosen_viewpoints and plans[-1].chosen_viewpoints[0] == 20 and markers:
                break
            rospy.sleep(0.2)
        self.assertTrue(plans, "no plan published")
        p = plans[-1]
        self.assertEqual(p.header.frame_id, "map")
        self.assertEqual(list(p.chosen_viewpoints)[:1], [20], "the plan should go round the wall")
        self.assertTrue(p.optimal)
        root = p.nodes[p.root]
        self.assertEqual(root.type, root.DECISION)
        chance = p.nodes[root.children[0]]
        self.assertEqual((chance.type, chance.viewpoint_id, len(chance.children)), (chance.CHANCE, 20, 2))
        self.assertAlmostEqual(chance.control_length_m, 3.0, delta=0.2)
        self.assertAlmostEqual(p.expected_utility, root.utility, places=9)
        self.assertTrue(markers and len(markers[-1].markers) > 1)


if __name__ == "__main__":
    rospy.init_node("test_planner")
    rostest.rosrun("sos_py", "planner_io", TestPlanner)
