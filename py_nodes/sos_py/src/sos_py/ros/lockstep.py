"""Lockstep on ROS: the simulator advances one control period only when asked, so a mission
through the ROS stack runs what the in-process lockstep ports run, step for step.

The simulator (``~lockstep`` "strict") publishes one tick (clock, odometry, tf, camera) and waits
for a ``lockstep/step`` (geometry_msgs/TwistStamped, stamp = the tick answered): the command for
the next control period. In strict mode every perception node publishes for every tick it
processed (the floor segmenter an empty array, the mapper its map), stamped with the tick, so a
consumer knows it has a tick's inputs when it has a message of that stamp on every input.
``Inputs`` keeps that bookkeeping; ``wait_for(stamp)`` is the barrier. The navigator steps once
per tick while a goal is active; the executive asks for a still step when a frame pair waits
for its second frame after a goal (as the in-process ports do).
"""
from __future__ import annotations

import threading
import time


class Inputs:
    """Newest stamp seen per input; thread-safe; wall-clock timeouts (sim time stands still)."""

    def __init__(self, names):
        self.stamps = {n: -1.0 for n in names}
        self._cv = threading.Condition()

    def saw(self, name: str, stamp: float) -> None:
        with self._cv:
            if stamp > self.stamps[name]:
                self.stamps[name] = stamp
                self._cv.notify_all()

    def complete(self) -> float:
        """The newest stamp every input has reached."""
        with self._cv:
            return min(self.stamps.values())

    def wait_for(self, stamp: float, timeout_s: float, stop=lambda: False, names=None) -> bool:
        """True once every input (of ``names``, default all) has a message stamped ``stamp`` or later."""
        end = time.monotonic() + timeout_s
        names = list(names or self.stamps)
        with self._cv:
            while min(self.stamps[n] for n in names) < stamp - 1e-9:
                left = end - time.monotonic()
                if left <= 0 or stop():
                    return False
                self._cv.wait(min(left, 0.1))
            return True

    def wait_past(self, stamp: float, timeout_s: float, stop=lambda: False) -> float | None:
        """The first complete stamp after ``stamp`` (the next tick), or None on timeout."""
        end = time.monotonic() + timeout_s
        with self._cv:
            while min(self.stamps.values()) <= stamp + 1e-9:
                left = end - time.monotonic()
                if left <= 0 or stop():
                    return None
                self._cv.wait(min(left, 0.1))
            return min(self.stamps.values())
