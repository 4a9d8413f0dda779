"""Simulated time on the nanosecond grid of ROS stamps.

A ROS stamp is integer seconds and nanoseconds, and a node reads it back as
``secs + nsecs / 1e9`` (genpy's to_sec). The simulator keeps its clock in integer nanoseconds and
reports exactly that float, so the in-process ports and the ROS nodes see the same times to the
last bit (a clock summed in float seconds read 0.7999999999999999 where /clock said 0.799999999:
controllers fed those times parted by 1e-11 m within 2 s and took other decisions within 20 s).
"""
from __future__ import annotations

NS = 1_000_000_000


def ns_of_s(seconds: float) -> int:
    """Nanoseconds of a duration in seconds, rounded to the nearest."""
    return int(round(float(seconds) * NS))


def seconds_of_ns(ns: int) -> float:
    """What a ROS node reads for the stamp ``ns`` (genpy's Time.to_sec)."""
    secs, nsecs = divmod(int(ns), NS)
    return float(secs) + float(nsecs) / 1e9


def stamp_parts(ns: int) -> tuple[int, int]:
    """(secs, nsecs) of the stamp ``ns``, for rospy.Time(secs, nsecs)."""
    return divmod(int(ns), NS)
