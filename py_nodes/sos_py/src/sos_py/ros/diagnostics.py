"""A node's input health (``common.health.InputHealth``) on ``/diagnostics``
(diagnostic_msgs/DiagnosticArray, one status named ``<node>: inputs``), every ``period_s`` of
wall time (in strict lockstep the simulated clock stands still) and at once when a new cause of
refusal appears; refusals are logged as ``InputHealth.bad`` says (once per cause, then counts).
The status' ``started`` and ``pid`` values tell a respawned node from the one before."""
from __future__ import annotations

import threading
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from sos_py.common.health import InputHealth


class Diagnostics:
    def __init__(self, period_s: float = 2.0):
        node = rospy.get_name().lstrip("/")
        self.health = InputHealth(node)
        self.name = f"{node}: inputs"
        self.lock = threading.Lock()
        self.pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=10)
        self.period_s = period_s
        threading.Thread(target=self._loop, daemon=True).start()

    def ok(self, topic: str) -> None:
        with self.lock:
            self.health.ok(topic)

    def refuse(self, topic: str, cause: str, message: str) -> None:
        """One refused message of ``topic``: logged once per cause (then counted), and a status."""
        with self.lock:
            first = (topic, cause) not in self.health.causes
            line = self.health.bad(topic, cause, message)
        if line:
            rospy.logwarn(line)
        if first:
            self.publish()

    def set_problem(self, problem: str) -> None:
        with self.lock:
            self.health.problem = problem
        self.publish()

    def publish(self) -> None:
        with self.lock:
            level, message, values = self.health.status()
        st = DiagnosticStatus(level=level, name=self.name, message=message, hardware_id="",
                              values=[KeyValue(k, v) for k, v in values.items()])
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = rospy.Time.now()
        self.pub.publish(arr)

    def _loop(self) -> None:
        time.sleep(0.5)          # let subscribers connect before the first status
        while not rospy.is_shutdown():
            try:
                self.publish()
            except rospy.ROSException:      # shutting down
                return
            time.sleep(self.period_s)
