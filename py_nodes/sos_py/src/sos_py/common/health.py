"""What a node did with its inputs: rejected messages counted per cause, one warning per cause,
and a status for diagnostics (ROS-free; ``sos_py.ros.diagnostics`` publishes it).

A node calls ``bad(topic, cause, message)`` for every message it refuses and logs the line it
returns: the first message of each cause at once, then a count of what was refused since, at
most every ``summary_s`` seconds, so a camera that sends grey images at 30 Hz says so once, with
the number, instead of flooding the log or going silent. ``ok(topic)`` counts accepted messages.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

OK, WARN, ERROR = 0, 1, 2        # diagnostic_msgs/DiagnosticStatus levels


@dataclass
class Cause:
    count: int = 0
    message: str = ""            # the latest message of this cause
    last: float = 0.0            # when it was last seen (clock)


@dataclass
class InputHealth:
    node: str
    summary_s: float = 30.0      # at most one summary line this often
    recent_s: float = 10.0       # a refusal this recent makes the status WARN
    clock: object = time.monotonic
    started: float = field(default_factory=time.time)    # wall time: tells a restarted node apart
    pid: int = field(default_factory=os.getpid)

    def __post_init__(self):
        self.causes: dict[tuple[str, str], Cause] = {}
        self.accepted: dict[str, int] = {}
        self.problem = ""                 # a standing problem (no model, no camera_info): ERROR
        self._since_summary = 0
        self._summary_at = self.clock()

    def ok(self, topic: str) -> None:
        self.accepted[topic] = self.accepted.get(topic, 0) + 1

    def bad(self, topic: str, cause: str, message: str) -> str | None:
        """Record one refused message; the line to log now, or None."""
        now = self.clock()
        c = self.causes.setdefault((topic, cause), Cause())
        c.count, c.message, c.last = c.count + 1, message, now
        if c.count == 1:
            return f"{self.node}: {topic}: {message} (refused; said once per cause, counted in diagnostics)"
        self._since_summary += 1
        if now - self._summary_at >= self.summary_s:
            n, self._since_summary, self._summary_at = self._since_summary, 0, now
            return f"{self.node}: {n} more message(s) refused in {self.summary_s:.0f} s: " + self.counts()
        return None

    def counts(self) -> str:
        return "; ".join(f"{t}: {c} x{v.count}" for (t, c), v in sorted(self.causes.items()))

    def status(self) -> tuple[int, str, dict]:
        """(level, message, values) for a diagnostic_msgs/DiagnosticStatus."""
        now = self.clock()
        recent = [(t, c) for (t, c), v in self.causes.items() if now - v.last <= self.recent_s]
        values = {"started": f"{self.started:.3f}", "pid": str(self.pid)}
        values |= {f"accepted {t}": str(n) for t, n in sorted(self.accepted.items())}
        values |= {f"refused {t}: {c}": str(v.count) for (t, c), v in sorted(self.causes.items())}
        if self.problem:
            return ERROR, self.problem, values
        if recent:
            t, c = max(recent, key=lambda k: self.causes[k].last)
            return WARN, f"refusing {t}: {self.causes[(t, c)].message}", values
        total = sum(self.accepted.values())
        return OK, f"{total} message(s) accepted" + (f", {sum(v.count for v in self.causes.values())} refused "
                                                    f"earlier" if self.causes else ""), values


class Restarts:
    """Node restarts seen in their statuses' ``started`` values (``InputHealth.status``)."""

    def __init__(self):
        self.started: dict[str, tuple[str, str]] = {}     # node -> (started, pid)
        self.count: dict[str, int] = {}

    def seen(self, node: str, started: str, pid: str = "") -> str | None:
        """A sentence when ``node`` runs another process than the one seen before, else None."""
        before = self.started.get(node)
        self.started[node] = (started, pid)
        if before is None or before[0] == started:
            return None
        self.count[node] = self.count.get(node, 0) + 1
        return f"{node} restarted (pid {before[1] or '?'} -> {pid or '?'}; restart {self.count[node]})"
