#!/usr/bin/env python3
"""rostest (issue 23): the heavy nodes on a second <machine> (localhost, the package's
env-loader): assigned to it, started without ssh, the env-loader sets up a bare environment, and
the stack works (detections, beliefs, map, a recognition)."""
import os
import subprocess
import time
import unittest

import actionlib
import roslaunch.config
import roslaunch.core
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid, Odometry

from sos_msgs.msg import ExistenceBeliefArray, FloorObjectArray, RecognitionResult
from sos_msgs.srv import Recognize, RecognizeRequest

HEAVY = {"near_recognizer", "octomap_mapper", "far_guess"}


class HeavyMachine(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        launch, args = rospy.get_param("~launch"), rospy.get_param("~launch_args").split()
        cls.config = roslaunch.config.load_config_default([(launch, args)], None)
        cls.timeout = float(rospy.get_param("~timeout_s", 180.0))
        cls.seen = {"detections": 0, "beliefs": 0, "map": 0}
        cls.objects, cls.hosts = [], {}
        rospy.Subscriber("detections", FloorObjectArray, cls.on_dets, queue_size=20)
        rospy.Subscriber("beliefs", ExistenceBeliefArray, cls.count, callback_args="beliefs", queue_size=20)
        rospy.Subscriber("map", OccupancyGrid, cls.count, callback_args="map", queue_size=2)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diag, queue_size=50)
        cls.robot = (0.0, 0.0)
        rospy.Subscriber("odom", Odometry, cls.on_odom, queue_size=5)

    @classmethod
    def on_odom(cls, msg):
        cls.robot = (msg.pose.pose.position.x, msg.pose.pose.position.y)

    @classmethod
    def count(cls, _msg, topic):
        cls.seen[topic] += 1

    @classmethod
    def on_dets(cls, msg):
        cls.seen["detections"] += 1
        if msg.objects:
            cls.objects = [(msg.header.frame_id, o.ground_pose.pose.position) for o in msg.objects]

    @classmethod
    def on_diag(cls, msg):
        for st in msg.status:
            cls.hosts[st.name.rsplit(": ", 1)[0]] = st.hardware_id

    def test_1_heavy_nodes_on_the_second_machine_without_ssh(self):
        on = {n.name: n.machine_name for n in self.config.nodes}
        self.assertEqual({n for n, m in on.items() if m == "heavy"}, HEAVY, on)
        m = self.config.machines["heavy"]
        self.assertEqual(m.address, "localhost")
        self.assertTrue(roslaunch.core.is_machine_local(m), "localhost would be reached over ssh")
        self.assertTrue(m.env_loader.endswith("sos_bringup/env/remote_env.sh") and os.access(m.env_loader, os.X_OK),
                        m.env_loader)

    def test_2_the_env_loader_sets_up_a_bare_environment(self):
        """What sshd gives a command: HOME and a system PATH, nothing of ROS."""
        loader = self.config.machines["heavy"].env_loader
        bare = {"HOME": os.environ.get("HOME", "/tmp"), "PATH": "/usr/bin:/bin"}
        out = subprocess.run([loader, "sh", "-c", 'rospack find sos_cpp && echo "ip=$ROS_IP$ROS_HOSTNAME"'],
                             env=bare, capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertTrue(out.stdout.splitlines()[0].endswith("sos_cpp"), out.stdout)
        self.assertRegex(out.stdout, r"ip=\S+")      # the nodes advertise an address, not a bare name
        bad = subprocess.run([loader, "true"], env=dict(bare, SOS_SETUP="/nonexistent/setup.sh"),
                             capture_output=True, text=True, timeout=60)
        self.assertNotEqual(bad.returncode, 0)
        self.assertIn("SOS_SETUP", bad.stderr)

    def test_3_the_stack_works(self):
        """Frontier goals move the robot (the floor segmenter needs a baseline) until objects are
        detected; the map the navigator drives on comes from the heavy machine's mapper."""
        nav = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.assertTrue(nav.wait_for_server(rospy.Duration(60)), "no move_base action server")
        end = time.monotonic() + self.timeout
        while time.monotonic() < end and not rospy.is_shutdown() and not (
                self.objects and all(self.seen.values()) and HEAVY <= set(self.hosts)):
            goal = MoveBaseGoal()
            goal.target_pose.header.frame_id = "frontier"
            nav.send_goal(goal)
            nav.wait_for_result(rospy.Duration(max(1.0, min(60.0, end - time.monotonic()))))
            time.sleep(1.0)
        nav.cancel_all_goals()
        self.assertTrue(self.objects, f"no detected objects within {self.timeout:.0f} s: {self.seen}")
        self.assertGreater(self.seen["beliefs"], 0, "far_guess (heavy machine) published no beliefs")
        self.assertGreater(self.seen["map"], 0, "octomap_mapper (heavy machine) published no map")
        self.assertLessEqual(HEAVY, set(self.hosts), f"no /diagnostics status of every heavy node: {self.hosts}")
        rospy.wait_for_service("recognize", timeout=60)
        req = RecognizeRequest()
        req.target = PointStamped()
        # the detected object nearest the robot: in view of the camera, most likely
        req.target.header.frame_id, req.target.point = min(
            self.objects, key=lambda o: (o[1].x - self.robot[0]) ** 2 + (o[1].y - self.robot[1]) ** 2)
        res = rospy.ServiceProxy("recognize", Recognize)(req).result
        rospy.loginfo("heavy_machine: %s; recognize at (%.2f, %.2f): %s %s %s", self.seen, req.target.point.x,
                      req.target.point.y, res.status, res.best_class, res.error)
        self.assertNotIn(res.status, (RecognitionResult.STATUS_ERROR, RecognitionResult.STATUS_COULD_NOT_LOOK),
                         res.error)


if __name__ == "__main__":
    rospy.init_node("rostest_heavy_machine")
    rostest.rosrun("sos_bringup", "heavy_machine", HeavyMachine)
