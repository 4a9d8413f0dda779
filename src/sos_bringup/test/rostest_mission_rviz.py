#!/usr/bin/env python3
"""rostest: rviz with rviz/mission.rviz under Xvfb shows the mission's map, CVOPs, viewpoints,
plan and path; the screenshot must not be blank."""
import math
import os
import shutil
import subprocess
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Pose, PoseArray, PoseStamped, TransformStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from tf2_ros import StaticTransformBroadcaster
from visualization_msgs.msg import Marker, MarkerArray


def grid(values, res=0.05, ox=-1.0, oy=-3.5):
    g = OccupancyGrid()
    g.header.frame_id, g.header.stamp = "odom", rospy.Time.now()
    g.info.resolution, g.info.height, g.info.width = res, values.shape[0], values.shape[1]
    g.info.origin.position.x, g.info.origin.position.y = ox, oy
    g.info.origin.orientation.w = 1.0
    g.data = values.astype(np.int8).ravel().tolist()
    return g


class MissionRviz(unittest.TestCase):
    def test_screenshot_not_blank(self):
        disp = ":%d" % (90 + os.getpid() % 50)
        xvfb = subprocess.Popen(["Xvfb", disp, "-screen", "0", "1400x900x24", "-nolisten", "tcp"])
        env = dict(os.environ, DISPLAY=disp, LIBGL_ALWAYS_SOFTWARE="1")
        time.sleep(1.5)
        rviz = subprocess.Popen(["rviz", "-d", rospy.get_param("~rviz_config")], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            self._publish_scene()
            time.sleep(12.0)
            from PIL import ImageGrab
            img = np.asarray(ImageGrab.grab(xdisplay=disp).convert("RGB"))
            out = rospy.get_param("~screenshot")
            from PIL import Image
            Image.fromarray(img).save(out)
            self.assertGreater(img.std(), 15.0, "the screenshot is blank")
            # the map (free = light grey, occupied = black) covers part of the 3-D view
            view = img[100:800, 300:1300].reshape(-1, 3)
            colours = len(np.unique(view // 16, axis=0))
            self.assertGreater(colours, 20, f"only {colours} colours in the 3-D view: nothing drawn")
        finally:
            rviz.terminate()
            xvfb.terminate()
            rviz.wait(10)
            xvfb.wait(10)

    def _publish_scene(self):
        self.tf = StaticTransformBroadcaster()
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "odom", "base_footprint"
        t.header.stamp = rospy.Time.now()
        t.transform.translation.x, t.transform.rotation.w = 2.0, 1.0
        self.tf.sendTransform(t)
        occ = np.zeros((140, 240))
        occ[:3, :], occ[-3:, :], occ[:, :3], occ[:, -3:] = 100, 100, 100, 100
        occ[60:64, 100:104] = 100
        cv = np.zeros((140, 240))
        yy, xx = np.mgrid[:140, :240]
        cv = np.clip(100 * np.exp(-((xx - 102) ** 2 + (yy - 62) ** 2) / 300.0), 0, 100)
        self.pubs = [rospy.Publisher(n, ty, queue_size=1, latch=True) for n, ty in
                     (("map", OccupancyGrid), ("cvop_map", OccupancyGrid), ("viewpoint_poses", PoseArray),
                      ("plan_path", Path), ("candidates", MarkerArray), ("odom", Odometry))]
        pa = PoseArray()
        pa.header.frame_id = "odom"
        for a in range(0, 360, 60):
            p = Pose()
            p.position.x = 4.1 + 0.9 * math.cos(math.radians(a))
            p.position.y = -0.4 + 0.9 * math.sin(math.radians(a))
            p.orientation.z, p.orientation.w = math.sin(math.radians(a + 180) / 2), math.cos(math.radians(a + 180) / 2)
            pa.poses.append(p)
        path = Path()
        path.header.frame_id = "odom"
        for x in np.linspace(0, 4, 20):
            ps = PoseStamped()
            ps.header.frame_id = "odom"
            ps.pose.position.x, ps.pose.position.y, ps.pose.orientation.w = x, -0.1 * x, 1.0
            path.poses.append(ps)
        ma = MarkerArray()
        m = Marker()
        m.header.frame_id, m.ns, m.id, m.type = "odom", "ep", 1, Marker.TEXT_VIEW_FACING
        m.pose.position.x, m.pose.position.y, m.pose.position.z, m.pose.orientation.w = 4.1, -0.4, 0.3, 1.0
        m.scale.z, m.color.a, m.color.r, m.text = 0.3, 1.0, 1.0, "1: shampoo_bottle 0.93"
        ma.markers.append(m)
        od = Odometry()
        od.header.frame_id, od.child_frame_id, od.pose.pose.orientation.w = "odom", "base_footprint", 1.0
        for pub, msg in zip(self.pubs, (grid(occ), grid(cv), pa, path, ma, od)):
            pub.publish(msg)


if __name__ == "__main__":
    rospy.init_node("rostest_mission_rviz")
    if shutil.which("Xvfb") is None or shutil.which("rviz") is None:
        raise SystemExit("rostest_mission_rviz needs Xvfb and rviz (Debian: xvfb, rviz)")
    rostest.rosrun("sos_bringup", "mission_rviz", MissionRviz)
