#!/usr/bin/env python3
"""rostest: rviz with rviz/mission.rviz under Xvfb during a short live simulated mission, up to its
first find (the goal is then cancelled). The screenshot must show the map and the path, a camera
image in the camera panel (not "No Image") and no display in error (the RobotModel needs
robot_description and its tf).
With ~readme_screenshot set, the picture is written there as a small PNG (the README's)."""
import os
import select
import shutil
import subprocess
import tempfile
import time
import unittest
from pathlib import Path

import actionlib
import numpy as np
import rosgraph
import rospy
import rostest
import yaml

from sos_msgs.msg import FindObjectsAction, FindObjectsGoal, FoundObject
from sos_py.report import rviz_shot

README_MAX_BYTES = 300_000
README_LOSSLESS_BYTES = 200_000     # above it the picture is stored in 256 colours
# what rviz must have subscribed to before the mission starts (lockstep: no frame is lost)
VIEWED = ("/floor_overlay", "/map", "/odom", "/tf", "/candidates")


class Xvfb:
    """An X server on a free display (Xvfb -displayfd picks it), its messages to ``log``."""

    def __init__(self, log):
        self.log = log

    def __enter__(self):
        self.r, w = os.pipe()
        self.proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1400x900x24",
                                      "-nolisten", "tcp"], pass_fds=(w,), stdout=self.log, stderr=self.log)
        os.close(w)
        line, end = b"", time.monotonic() + 30.0
        while not line.endswith(b"\n") and time.monotonic() < end:      # "N\n", maybe in two writes
            if select.select([self.r], [], [], 1.0)[0]:
                chunk = os.read(self.r, 16)
                if not chunk:
                    break
                line += chunk
        if not line.strip():
            self.__exit__()
            raise AssertionError("Xvfb did not report a display within 30 s")
        self.display = ":" + line.decode().strip()
        return self

    def __exit__(self, *exc):
        self.proc.terminate()
        self.proc.wait(10)
        os.close(self.r)          # open until Xvfb ends: it writes the display number to it


def rviz_subscribed(topics) -> list:
    """The topics of ``topics`` no rviz node subscribes to yet."""
    _, subs, _ = rosgraph.Master("/rostest_mission_rviz").getSystemState()
    have = {t for t, nodes in subs if any(n.startswith("/rviz") for n in nodes)}
    return [t for t in topics if t not in have]


def settled_grab(display: str, timeout_s: float, every_s: float = 3.0) -> np.ndarray:
    """The screen once rviz has drawn what it received: two grabs ``every_s`` apart that agree
    (software GL on a loaded machine works off a backlog of maps and images for a while), or
    the last grab after ``timeout_s``."""
    from PIL import ImageGrab
    end, last = time.monotonic() + timeout_s, None
    while True:
        time.sleep(every_s)
        img = np.asarray(ImageGrab.grab(xdisplay=display).convert("RGB"))
        if last is not None and np.array_equal(img[rviz_shot.VIEW], last[rviz_shot.VIEW]):
            return img
        if time.monotonic() > end:
            rospy.logwarn("mission_rviz: the picture still changes after %.0f s", timeout_s)
            return img
        last = img


def tail(log, n: int = 1500) -> str:
    log.flush()
    log.seek(0)
    return log.read()[-n:]


class MissionRviz(unittest.TestCase):
    def test_live_mission_in_rviz(self):
        client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(120)), "no find_objects action server")
        with tempfile.NamedTemporaryFile("a+", prefix="sos_rviz_", suffix=".log") as log:
            try:
                img = self._run(client, log)
            except AssertionError as e:
                raise AssertionError(f"{e}\nXvfb and rviz said:\n{tail(log)}") from None
            with open(rospy.get_param("~rviz_config")) as f:
                names = rviz_shot.display_names(yaml.safe_load(f))
            bad = rviz_shot.problems(img, names)
            self._save(img, ok=not bad)
            self.assertFalse(bad, "; ".join(bad) + f"\nXvfb and rviz said:\n{tail(log)}")

    def _run(self, client, log) -> np.ndarray:
        with Xvfb(log) as x:
            rviz = subprocess.Popen(["rviz", "-d", rospy.get_param("~rviz_config")], stdout=log,
                                    stderr=subprocess.STDOUT,
                                    env=dict(os.environ, DISPLAY=x.display, LIBGL_ALWAYS_SOFTWARE="1"))
            try:
                return self._mission_shot(client, rviz, x.display)
            finally:
                rviz.terminate()
                rviz.wait(20)

    def _mission_shot(self, client, rviz, display) -> np.ndarray:
        end = time.monotonic() + 90.0
        while rviz_subscribed(VIEWED) and rviz.poll() is None and time.monotonic() < end:
            time.sleep(0.5)
        self.assertIsNone(rviz.poll(), f"rviz exited ({rviz.returncode})")
        self.assertFalse(rviz_subscribed(VIEWED), "rviz did not subscribe within 90 s")
        found = []
        rospy.Subscriber("mission/found", FoundObject, found.append, queue_size=5)
        client.send_goal(FindObjectsGoal(queries=rospy.get_param("~queries").split(","), strategy="full",
                                         time_budget_s=900.0))
        wait_s = rospy.get_param("~mission_timeout_s")
        end = time.monotonic() + wait_s
        while not found and client.simple_state != actionlib.SimpleGoalState.DONE:    # the first find, or the end
            self.assertLess(time.monotonic(), end, f"no find and no result in {wait_s:.0f} s "
                                                   f"(simulated time {rospy.get_time():.1f} s)")
            time.sleep(0.2)
        if client.simple_state != actionlib.SimpleGoalState.DONE:
            client.cancel_goal()                 # the lockstep stops with the mission: rviz settles
            client.wait_for_result(rospy.Duration(30))
        rospy.loginfo("mission_rviz: found %s at %.1f s simulated", [f.query for f in found], rospy.get_time())
        self.assertTrue(found, "the mission found nothing: the picture would show no find")
        return settled_grab(display, rospy.get_param("~settle_s"))

    def _save(self, img, ok: bool):
        from PIL import Image
        Image.fromarray(img).save(rospy.get_param("~screenshot"))
        readme = rospy.get_param("~readme_screenshot", "")
        if readme and ok:
            n = rviz_shot.save_small_png(img, Path(readme), README_LOSSLESS_BYTES)
            rospy.loginfo("mission_rviz: wrote %s (%d bytes)", readme, n)
            self.assertLess(n, README_MAX_BYTES, f"{readme} is {n} bytes")


if __name__ == "__main__":
    rospy.init_node("rostest_mission_rviz")
    if shutil.which("Xvfb") is None or shutil.which("rviz") is None:
        raise SystemExit("rostest_mission_rviz needs Xvfb and rviz (Debian: xvfb, rviz)")
    rostest.rosrun("sos_bringup", "mission_rviz", MissionRviz)
