"""A node's health (``common.health.NodeHealth``: input rates, model, tf age, last error, the
level rules) on ``/diagnostics`` (diagnostic_msgs/DiagnosticArray, one status named
``<node>: inputs``, hardware_id the host), every ``period_s`` of wall time (in strict lockstep
the simulated clock stands still) and at once when a new cause of refusal or a standing problem
appears; refusals are logged as ``NodeHealth.bad`` says (once per cause, then counts). The
status' ``started`` and ``pid`` values tell a respawned node from the one before. Debian has no
diagnostic_updater; this is its part that sos needs (``sos_cpp/diagnostics.h`` for C++ nodes)."""
from __future__ import annotations

import threading
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from sos_py.common.health import NodeHealth


class Diagnostics:
    def __init__(self, period_s: float = 2.0, **rules):
        """``rules``: NodeHealth's thresholds (recent_s, rate_window_s, stale_s, tf_max_age_s)."""
        node = rospy.get_name().lstrip("/")
        self.health = NodeHealth(node, **rules)
        self.name = f"{node}: inputs"
        self.lock = threading.Lock()
        self.pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=10)
        self.period_s = period_s
        threading.Thread(target=self._loop, daemon=True).start()

    def ok(self, topic: str) -> None:
        with self.lock:
            self.health.ok(topic)

    def expect(self, topic: str, min_hz: float = 0.0) -> None:
        with self.lock:
            self.health.expect(topic, min_hz)

    def model(self, name: str, path: str) -> None:
        with self.lock:
            self.health.model_loaded(name, str(path))

    def tf(self, target: str, source: str, transform) -> None:
        """A successful lookup (geometry_msgs/TransformStamped): its age on the node's clock."""
        age = (rospy.Time.now() - transform.header.stamp).to_sec() if transform.header.stamp else 0.0
        with self.lock:
            self.health.tf_seen(target, source, age)

    def tf_failed(self, target: str, source: str, error) -> None:
        with self.lock:
            self.health.tf_failed(target, source, str(error) or type(error).__name__)

    def error(self, message: str) -> None:
        with self.lock:
            self.health.error(message)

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
        st = DiagnosticStatus(level=level, name=self.name, message=message, hardware_id=self.health.host,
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
