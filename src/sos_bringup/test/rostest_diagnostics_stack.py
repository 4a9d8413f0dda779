#!/usr/bin/env python3
"""rostest (issue 23): /diagnostics carries a status of every node of the stack within a bounded
time, each with a sensible level (sos_py.common.health's rules; sos_cpp/health.h for C++)."""
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped

# node -> (its input whose rate it must report, a tf it must report the age of, a model or None)
NODES = {
    "simulator": (None, None, "arena seed 1"),
    "floor_segmenter": ("image", "tf odom -> base_footprint", None),
    "far_guess": ("image", "tf odom -> base_footprint", "objects"),
    "near_recognizer": ("cloud", "tf odom -> camera", "classes"),
    "octomap_mapper": ("cloud_in", "tf odom -> base_footprint", None),
    "navigator": ("map", None, None),
    "executive": ("odom", None, None),
    "standalone/viewpoint_planner": ("map", None, "VOPs of"),
    "standalone/planner": ("map", None, None),
    "pixel_to_ground": ("camera_info", None, None),
}
# these get a steady input: each must be OK at least once (a WARN at the start is a fact: the
# camera mount's tf comes after the first frames)
STEADY = ("floor_segmenter", "far_guess", "near_recognizer", "octomap_mapper", "navigator", "executive")


class Statuses:
    def __init__(self):
        self.latest, self.ever_ok, self.levels = {}, set(), {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)

    def on_diag(self, msg):
        for st in msg.status:
            node = st.name.rsplit(": ", 1)[0]
            self.latest[node] = st
            self.levels.setdefault(node, set()).add(st.level)
            if st.level == DiagnosticStatus.OK:
                self.ever_ok.add(node)

    def values(self, node):
        return {kv.key: kv.value for kv in self.latest[node].values}

    def complete(self) -> bool:
        if not set(NODES) <= set(self.latest) or not set(STEADY) <= self.ever_ok:
            return False
        for node, (topic, tf, _) in NODES.items():
            v = self.values(node)
            if topic and float(v.get(f"rate {topic} (Hz)", "0")) <= 0 and node in STEADY:
                return False
            if tf and not any(k.startswith(tf) and k.endswith("age (s)") for k in v):
                return False
        return True


class DiagnosticsStack(unittest.TestCase):
    def test_every_node_reports(self):
        s = Statuses()
        timeout = float(rospy.get_param("~timeout_s", 180.0))
        pixel = rospy.Publisher("pixel", PointStamped, queue_size=5)
        end = time.monotonic() + timeout              # wall time: the simulated clock may run fast or slow
        while time.monotonic() < end and not rospy.is_shutdown() and not s.complete():
            pixel.publish(self._above_horizon())
            time.sleep(1.0)
        missing = sorted(set(NODES) - set(s.latest))
        self.assertFalse(missing, f"no status on /diagnostics within {timeout:.0f} s of: {missing}")
        for node, (topic, tf, model) in NODES.items():
            st, v = s.latest[node], s.values(node)
            with self.subTest(node=node):
                self.assertNotIn(DiagnosticStatus.ERROR, s.levels[node], f"{node}: {st.message} {v}")
                self.assertTrue(v.get("pid") and v.get("started") and v.get("host"), v)
                if model:
                    self.assertIn(model, v.get("model", ""), v)
                    self.assertTrue(v.get("model path"), v)
                if node in STEADY:
                    self.assertIn(node, s.ever_ok, f"{node} never OK; last: {st.message}")
                    self.assertGreater(float(v.get(f"rate {topic} (Hz)", "0")), 0.0, v)
                if tf:
                    self.assertTrue(any(k.startswith(tf) and k.endswith("age (s)") for k in v), v)
        # a bad input is a WARN naming it, and the node goes on
        p2g = s.latest["pixel_to_ground"]
        self.assertEqual(p2g.level, DiagnosticStatus.WARN, p2g.message)
        self.assertIn("above the horizon", p2g.message)

    @staticmethod
    def _above_horizon():
        msg = PointStamped()
        msg.point.x, msg.point.y = 320.0, 5.0        # the top row of a camera tilted down: sky
        return msg


if __name__ == "__main__":
    rospy.init_node("rostest_diagnostics_stack")
    rostest.rosrun("sos_bringup", "diagnostics_stack", DiagnosticsStack)
