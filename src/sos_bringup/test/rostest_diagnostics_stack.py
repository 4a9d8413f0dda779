#!/usr/bin/env python3
"""rostest (issue 23): /diagnostics carries a status of every node of the stack within a bounded
time, each with a sensible level (sos_py.common.health's rules; sos_cpp/health.h for C++)."""
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped

# node -> (an input it must have counted, with its rate; a tf it must report the age of; words of its model)
NODES = {
    "simulator": (None, None, "arena seed 1"),
    "floor_segmenter": ("image", "tf odom -> base_footprint", None),
    "far_guess": ("image", None, "objects"),     # its tf lookup comes with the first blob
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

    def problems(self) -> list[str]:
        """What is not (yet) as it must be; empty: every node reports, sensibly."""
        out = [f"no status of {n}" for n in sorted(set(NODES) - set(self.latest))]
        for node, (topic, tf, model) in NODES.items():
            if node not in self.latest:
                continue
            st, v = self.latest[node], self.values(node)
            if DiagnosticStatus.ERROR in self.levels[node]:
                out.append(f"{node} in ERROR: {st.message}")
            if not (v.get("pid") and v.get("started") and v.get("host")):
                out.append(f"{node}: no pid/started/host in {v}")
            if model and (model not in v.get("model", "") or not v.get("model path")):
                out.append(f"{node}: model {v.get('model')!r} ({v.get('model path')!r}), expected {model!r}")
            if node in STEADY and node not in self.ever_ok:
                out.append(f"{node} never OK (last level {st.level}: {st.message})")
            if node in STEADY and not (int(v.get(f"accepted {topic}", "0")) > 0 and f"rate {topic} (Hz)" in v):
                out.append(f"{node}: no {topic} counted in {v}")
            if tf and not any(k.startswith(tf) and k.endswith("age (s)") for k in v):
                out.append(f"{node}: no age of {tf} in {v}")
        p2g = self.latest.get("pixel_to_ground")
        if p2g and not (p2g.level == DiagnosticStatus.WARN and "above the horizon" in p2g.message):
            out.append(f"pixel_to_ground is not WARN for a pixel above the horizon: {p2g.level} {p2g.message}")
        return out


class DiagnosticsStack(unittest.TestCase):
    def test_every_node_reports(self):
        s = Statuses()
        timeout = float(rospy.get_param("~timeout_s", 180.0))
        pixel = rospy.Publisher("pixel", PointStamped, queue_size=5)
        end = time.monotonic() + timeout              # wall time: the simulated clock may run fast or slow
        t0 = time.monotonic()
        while time.monotonic() < end and not rospy.is_shutdown() and s.problems():
            pixel.publish(self._above_horizon())
            time.sleep(1.0)
        rospy.loginfo("diagnostics_stack: %d statuses after %.0f s wall", len(s.latest), time.monotonic() - t0)
        self.assertEqual(s.problems(), [], f"within {timeout:.0f} s")

    @staticmethod
    def _above_horizon():
        msg = PointStamped()
        msg.point.x, msg.point.y = 320.0, 5.0        # the top row of a camera tilted down: sky
        return msg


if __name__ == "__main__":
    rospy.init_node("rostest_diagnostics_stack")
    rostest.rosrun("sos_bringup", "diagnostics_stack", DiagnosticsStack)
