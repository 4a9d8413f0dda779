#!/usr/bin/env python3
"""rostest: driver topics and types are right; ground truth is only in sim_ground_truth/ and
only evaluation nodes (~allowed_subscribers) subscribe to it."""
import time
import unittest

import rosgraph
import rospy
import rostest

DRIVER_TOPICS = {
    "camera/rgb/image_raw": "sensor_msgs/Image",
    "camera/rgb/camera_info": "sensor_msgs/CameraInfo",
    "camera/depth_registered/image_raw": "sensor_msgs/Image",
    "camera/depth_registered/camera_info": "sensor_msgs/CameraInfo",
    "camera/depth_registered/points": "sensor_msgs/PointCloud2",
    "odom": "nav_msgs/Odometry",
    "/tf": "tf2_msgs/TFMessage",
    "/clock": "rosgraph_msgs/Clock",
    "joint_states": "sensor_msgs/JointState",
}
GT_NS = "sim_ground_truth"


class SimGraph(unittest.TestCase):
    def test_graph(self):
        time.sleep(rospy.get_param("~settle_time", 5.0))  # let every node connect
        master = rosgraph.Master(rospy.get_name())
        pubs, subs, _ = master.getSystemState()
        types = dict(master.getTopicTypes())
        sim = rospy.resolve_name("simulator")
        sim_topics = {t for t, nodes in pubs if sim in nodes}
        gt_ns = rospy.resolve_name(GT_NS) + "/"
        for rel, typ in DRIVER_TOPICS.items():
            name = rospy.resolve_name(rel)
            self.assertIn(name, sim_topics, f"the simulator does not publish {name}")
            self.assertEqual(types.get(name), typ, f"{name} has type {types.get(name)}")
        for t in sim_topics:
            if "ground_truth" in t.lower() or "truth" in types.get(t, "").lower():
                self.assertTrue(t.startswith(gt_ns), f"ground truth {t} outside {gt_ns}")
        self.assertIn(gt_ns + "objects", sim_topics)
        self.assertEqual(types[gt_ns + "objects"], "sos_msgs/GroundTruthObjectArray")
        allowed = {rospy.resolve_name(n.strip()) for n in
                   rospy.get_param("~allowed_subscribers", "").split(",") if n.strip()}
        allowed |= {rospy.get_name(), "/rosout"}
        for t, nodes in subs:
            if t.startswith(gt_ns):
                bad = set(nodes) - allowed
                self.assertFalse(bad, f"{sorted(bad)} subscribe to ground truth {t}")


if __name__ == "__main__":
    rospy.init_node("sim_graph_test")
    rostest.rosrun("sos_bringup", "sim_graph", SimGraph)
