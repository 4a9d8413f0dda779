#!/usr/bin/env python3
"""Tier 3, replayed driver data: robot.launch (drivers off) on a bag of what the TurtleBot 2 +
Kinect drivers publish, played with ``rosbag play --clock``.

The test records the bag first (sos_py.sim.driver_bag: arena seed 1, a straight 0.3 m/s drive,
Bayer images, 16UC1 registered depth, the 32-byte XYZRGB cloud of the rectified images, odom,
IMU, joint states, robot_state_publisher's tf), waits until the stack has subscribed, plays it
slowed down (a loaded 2-core machine segments a frame pair in seconds), and checks:
floor objects detected near true objects, a map built from the throttled cloud, and a
FindObjects goal accepted and started (the executive found map, tf, move_base and the
recognizers ready). Every wait is on a condition with a generous wall-time limit.
"""
import math
import os
import shutil
import subprocess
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

import actionlib
import rosbag
import rosgraph
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from nav_msgs.msg import OccupancyGrid
from sos_msgs.msg import FindObjectsAction, FindObjectsGoal, FloorObjectArray

from sos_py.sim.driver_bag import TOPICS, record_driver

SEED, FRAMES, FRAME_DT, SPEED = 1, 16, 0.5, 0.3
PLAY_RATE = 0.25            # bag s per wall s
STACK_WAIT_S = 240.0        # wall s for every node to subscribe / serve (cold start under load)
GOAL_WAIT_S = 180.0         # wall s for the goal to start (the executive's ready_timeout_s is 60)
QUERIES = ["shampoo_bottle", "cookie_pack", "tool_pack"]
STATES = {v: k for k, v in vars(GoalStatus).items() if k.isupper() and isinstance(v, int)}
# who must listen before the bag plays: (node, topic it subscribes)
SUBSCRIBERS = [("/floor_segmenter", TOPICS["rgb"]), ("/floor_segmenter", TOPICS["depth"]),
               ("/cloud_throttle", TOPICS["points"]),
               ("/octomap_mapper", TOPICS["points"] + "_throttled"),
               ("/near_recognizer", TOPICS["points"] + "_throttled"),
               ("/far_guess", TOPICS["rgb"])]


def wait_for(cond, timeout_s, step_s=0.2):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and not rospy.is_shutdown():
        if cond():
            return True
        time.sleep(step_s)
    return cond()


class TestRobotReplay(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="sos_robot_replay_")
        cls.bag = os.path.join(cls.tmp, "driver.bag")
        cls.rec = record_driver(cls.bag, seed=SEED, frames=FRAMES, frame_dt=FRAME_DT, speed=SPEED)
        rospy.loginfo("robot_replay: recorded %s: %.0f MB, %d frames, %.2f m in %.0f s", cls.bag,
                      cls.rec.size_mb, cls.rec.images, cls.rec.distance_m, cls.rec.wall_s)
        cls.lock = threading.Lock()
        cls.arrays, cls.grids = [], []
        rospy.Subscriber("detections", FloorObjectArray, cls._keep, callback_args=cls.arrays)
        rospy.Subscriber("map", OccupancyGrid, cls._keep, callback_args=cls.grids)
        cls.truth = cls.play()

    @classmethod
    def _keep(cls, msg, into):
        with cls.lock:
            into.append(msg)

    @classmethod
    def subscribed(cls):
        state = rosgraph.Master("/rostest_robot_replay").getSystemState()
        subs = {t: set(nodes) for t, nodes in state[1]}
        return [(n, t) for n, t in SUBSCRIBERS if n not in subs.get(t, ())]

    @classmethod
    def play(cls):
        """rosbag play --clock once the stack listens; the bag's ground truth (world frame)."""
        missing = []
        if not wait_for(lambda: not cls.subscribed(), STACK_WAIT_S, 1.0):
            missing = cls.subscribed()
        assert not missing, f"not subscribed after {STACK_WAIT_S:.0f} s: {missing}"
        time.sleep(2.0)     # tf listeners connect to /tf and /tf_static on their own
        cmd = ["rosbag", "play", "--clock", "-q", "-r", str(PLAY_RATE), cls.bag]
        t0 = time.monotonic()
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=cls.rec.duration_s / PLAY_RATE + 300)
        assert proc.returncode == 0, f"{' '.join(cmd)} failed: {proc.stderr[-2000:]}"
        rospy.loginfo("robot_replay: played %.1f s of bag in %.0f s", cls.rec.duration_s, time.monotonic() - t0)
        with rosbag.Bag(cls.bag) as bag:
            truth = None
            for _, m, _ in bag.read_messages(topics=[TOPICS["gt_objects"]]):
                truth = m
        return [(o.pose.position.x, o.pose.position.y) for o in truth.objects]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_1_detections_near_true_objects(self):
        wait_for(lambda: any(a.objects for a in list(self.arrays)), 60.0)
        with self.lock:
            arrays = list(self.arrays)
        with_objects = [a for a in arrays if a.objects]
        self.assertTrue(with_objects, f"{len(arrays)} FloorObjectArrays, none with objects: "
                        f"{sorted({a.diagnostic for a in arrays})}")
        near = 0
        for a in with_objects:
            self.assertEqual(a.header.frame_id, "odom")
            for o in a.objects:
                p = o.ground_pose.pose.position
                d = min(math.hypot(p.x - gx, p.y - gy) for gx, gy in self.truth)
                near += d <= 0.1 * max(o.distance_m, 1.0) + 0.15    # as floor_bag.test
        rospy.loginfo("robot_replay: %d arrays, %d with objects, %d sightings near a true object",
                      len(arrays), len(with_objects), near)
        self.assertGreater(near, 0, "no detection lies near a true object")

    def test_2_map_built(self):
        self.assertTrue(wait_for(lambda: bool(self.grids), 60.0), "no map on 'map'")
        g = self.grids[-1]
        self.assertEqual(g.header.frame_id, "odom")
        free = sum(1 for v in g.data if v == 0)
        occupied = sum(1 for v in g.data if v > 50)
        rospy.loginfo("robot_replay: map %d x %d, %d free and %d occupied cells", g.info.width,
                      g.info.height, free, occupied)
        self.assertGreater(free, 200, "the map has almost no free floor (>= 0.5 m2 expected)")

    def test_3_find_objects_goal_accepted(self):
        # the bag's clock stands still once played: every wait here is in wall time
        client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        up = threading.Event()      # wait_for_server's own timeout is in ROS time
        threading.Thread(target=lambda: client.wait_for_server() and up.set(), daemon=True).start()
        self.assertTrue(up.wait(STACK_WAIT_S), "no find_objects server")
        phases = []
        client.send_goal(FindObjectsGoal(queries=QUERIES, time_budget_s=600.0),
                         feedback_cb=lambda fb: phases.append(fb.phase))
        started = wait_for(lambda: bool(phases) or client.get_state() not in
                           (GoalStatus.PENDING, GoalStatus.ACTIVE), GOAL_WAIT_S)
        state, result = client.get_state(), client.get_result()
        self.assertTrue(started, f"the goal neither started nor ended in {GOAL_WAIT_S:.0f} s")
        self.assertTrue(phases, f"the goal ended before its mission started: {STATES.get(state)}, "
                        f"{result.message if result else 'no result'}")
        self.assertEqual(phases[0], "detect")
        client.cancel_goal()     # the mission waits on the stopped clock: said, not required
        ended = wait_for(lambda: client.get_state() in (GoalStatus.PREEMPTED, GoalStatus.ABORTED,
                                                        GoalStatus.SUCCEEDED, GoalStatus.RECALLED), 10.0)
        rospy.loginfo("robot_replay: goal phases %s; after the cancel %s", phases[:4],
                      STATES.get(client.get_state()) if ended else "still active")


if __name__ == "__main__":
    rospy.init_node("rostest_robot_replay")
    rostest.rosrun("sos_bringup", "robot_replay", TestRobotReplay)
