"""What a node knows of its own health, for diagnostics (ROS-free; ``sos_py.ros.diagnostics``
publishes it on /diagnostics, ``sos_cpp/diagnostics.h`` is the C++ twin with the same rules).

A node reports facts: ``ok(topic)`` for every accepted message (counted, and its rate measured
over ``rate_window_s``), ``bad(topic, cause, message)`` for every refused one (it returns the line
to log: the first message of each cause at once, then a count at most every ``summary_s``, so a
camera that sends grey images at 30 Hz says so once, with the number), ``expect(topic, min_hz)``
for an input that must keep coming, ``model_loaded(name, path)`` / ``problem``, ``tf_seen`` /
``tf_failed`` for its tf lookups and ``error(message)`` for anything else that went wrong.

``status()`` turns them into one level by these rules (``decide``), first match wins:

- ERROR: a standing problem (no model, a camera_info that is no camera model ...).
- WARN: a message refused, an error or a failed tf lookup within ``recent_s``; a tf older than
  ``tf_max_age_s`` when last looked up; an expected input silent for ``stale_s`` (or never seen
  ``stale_s`` after the start); an expected input slower than its ``min_hz`` once a whole
  ``rate_window_s`` has passed.
- OK otherwise.
"""
from __future__ import annotations

import os
import socket
import time
from collections import deque
from dataclasses import dataclass, field

OK, WARN, ERROR = 0, 1, 2        # diagnostic_msgs/DiagnosticStatus levels


@dataclass
class Cause:
    count: int = 0
    message: str = ""            # the latest message of this cause
    last: float = 0.0            # when it was last seen (clock)


@dataclass
class Seen:
    """One tf lookup's outcome: the transform's age (node clock s) or the error."""
    at: float                     # when (health clock)
    age_s: float | None = None
    error: str = ""


@dataclass
class NodeHealth:
    node: str
    summary_s: float = 30.0      # at most one summary line this often
    recent_s: float = 10.0       # a refusal, error or failed tf lookup this recent: WARN
    rate_window_s: float = 10.0  # input rates are counts over this window
    stale_s: float = 10.0        # an expected input silent this long: WARN
    tf_max_age_s: float = 1.0    # a transform older than this when looked up: WARN
    clock: object = time.monotonic
    started: float = field(default_factory=time.time)    # wall time: tells a restarted node apart
    pid: int = field(default_factory=os.getpid)
    host: str = field(default_factory=socket.gethostname)

    def __post_init__(self):
        self.causes: dict[tuple[str, str], Cause] = {}
        self.accepted: dict[str, int] = {}
        self.times: dict[str, deque] = {}        # accepted messages' clock times within the window
        self.last_ok: dict[str, float] = {}
        self.expected: dict[str, float] = {}     # topic -> min rate, Hz (0: only not silent)
        self.tfs: dict[tuple[str, str], Seen] = {}
        self.model: tuple[str, str] | None = None
        self.last_error: tuple[str, float] | None = None
        self.problem = ""                 # a standing problem (no model, no camera_info): ERROR
        self.born = self.clock()
        self._since_summary = 0
        self._summary_at = self.born

    # ------------------------------------------------------------- facts
    def ok(self, topic: str) -> None:
        now = self.clock()
        self.accepted[topic] = self.accepted.get(topic, 0) + 1
        self.last_ok[topic] = now
        q = self.times.setdefault(topic, deque())
        q.append(now)
        self._trim(q, now)

    def expect(self, topic: str, min_hz: float = 0.0) -> None:
        """``topic`` must keep coming (at ``min_hz`` at least, when > 0)."""
        self.expected[topic] = float(min_hz)

    def model_loaded(self, name: str, path: str) -> None:
        self.model = (name, path)

    def tf_seen(self, target: str, source: str, age_s: float) -> None:
        self.tfs[(target, source)] = Seen(self.clock(), age_s=float(age_s))

    def tf_failed(self, target: str, source: str, error: str) -> None:
        self.tfs[(target, source)] = Seen(self.clock(), error=error)
        self.error(f"tf {target} -> {source}: {error}")

    def error(self, message: str) -> None:
        self.last_error = (message, self.clock())

    def bad(self, topic: str, cause: str, message: str) -> str | None:
        """Record one refused message; the line to log now, or None."""
        now = self.clock()
        c = self.causes.setdefault((topic, cause), Cause())
        c.count, c.message, c.last = c.count + 1, message, now
        self.last_error = (f"{topic}: {message}", now)
        if c.count == 1:
            return f"{self.node}: {topic}: {message} (refused; said once per cause, counted in diagnostics)"
        self._since_summary += 1
        if now - self._summary_at >= self.summary_s:
            n, self._since_summary, self._summary_at = self._since_summary, 0, now
            return f"{self.node}: {n} more message(s) refused in {self.summary_s:.0f} s: " + self.counts()
        return None

    # ------------------------------------------------------------- status
    def counts(self) -> str:
        return "; ".join(f"{t}: {c} x{v.count}" for (t, c), v in sorted(self.causes.items()))

    def rate(self, topic: str) -> float:
        """Accepted messages of ``topic`` per clock second over the window (or since the start)."""
        now = self.clock()
        q = self.times.get(topic, deque())
        self._trim(q, now)
        span = min(self.rate_window_s, now - self.born)
        return len(q) / span if span > 0 else 0.0

    def _trim(self, q: deque, now: float) -> None:
        while q and now - q[0] >= self.rate_window_s:
            q.popleft()

    def decide(self) -> tuple[int, str]:
        """The level and its reason, by the rules of the module's docstring."""
        now = self.clock()
        if self.problem:
            return ERROR, self.problem
        recent = [(v.last, f"refusing {t}: {v.message}") for (t, _), v in self.causes.items()
                  if now - v.last <= self.recent_s]
        if recent:
            return WARN, max(recent)[1]
        for (target, source), s in sorted(self.tfs.items()):
            if s.error and now - s.at <= self.recent_s:
                return WARN, f"no tf {target} -> {source}: {s.error}"
            if s.age_s is not None and s.age_s > self.tf_max_age_s:
                return WARN, f"tf {target} -> {source} {s.age_s:.2f} s old (> {self.tf_max_age_s:g} s)"
        if self.last_error and now - self.last_error[1] <= self.recent_s:
            return WARN, self.last_error[0]
        for topic, min_hz in sorted(self.expected.items()):
            silent = now - self.last_ok.get(topic, self.born)
            if silent > self.stale_s:
                return WARN, (f"no {topic} for {silent:.0f} s" if topic in self.last_ok
                              else f"no {topic} yet ({silent:.0f} s)")
            if min_hz > 0 and now - self.born >= self.rate_window_s and self.rate(topic) < min_hz:
                return WARN, f"{topic} at {self.rate(topic):.2f} Hz (< {min_hz:g} Hz)"
        return OK, ""

    def values(self) -> dict:
        now = self.clock()
        v = {"started": f"{self.started:.3f}", "pid": str(self.pid), "host": self.host}
        if self.model:
            v |= {"model": self.model[0], "model path": self.model[1]}
        for t in sorted(set(self.accepted) | set(self.expected)):
            v[f"rate {t} (Hz)"] = f"{self.rate(t):.2f}"
            v[f"accepted {t}"] = str(self.accepted.get(t, 0))
        v |= {f"refused {t}: {c}": str(n.count) for (t, c), n in sorted(self.causes.items())}
        for (target, source), s in sorted(self.tfs.items()):
            v[f"tf {target} -> {source} age (s)"] = f"{s.age_s:.3f}" if s.age_s is not None else "failed"
        if self.last_error:
            v["last error"] = self.last_error[0]
            v["last error age (s)"] = f"{now - self.last_error[1]:.1f}"
        return v

    def status(self) -> tuple[int, str, dict]:
        """(level, message, values) for a diagnostic_msgs/DiagnosticStatus."""
        level, why = self.decide()
        if level == OK:
            total = sum(self.accepted.values())
            why = f"{total} message(s) accepted" + (f", {sum(c.count for c in self.causes.values())} "
                                                    "refused earlier" if self.causes else "")
        return level, why, self.values()


class Restarts:
    """Node restarts seen in their statuses' ``started`` values (``NodeHealth.status``)."""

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
