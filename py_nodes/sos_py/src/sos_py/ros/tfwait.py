"""tf lookups that never block for ever: bounded by the node's clock and by wall time
(sos_py.common.tfwait.wait_until; the C++ nodes' sos::lookupAt)."""
from __future__ import annotations

import rospy

from sos_py.common.tfwait import wait_until


def lookup_at(buf, target: str, source: str, stamp, timeout_s: float):
    """``source`` in ``target`` at ``stamp`` (rospy.Time; Time(0) = the latest), waiting as
    wait_until says. Raises the tf2 exceptions lookup_transform raises."""
    wait_until(lambda: buf.can_transform(target, source, stamp), rospy.get_time, stamp.to_sec(), timeout_s,
               stop=rospy.is_shutdown)
    return buf.lookup_transform(target, source, stamp)


def lookup_exact(buf, target: str, source: str, stamp, timeout_s: float):
    """lookup_at, but the stored transform itself when ``stamp`` is the newest one: tf2 returns a
    lookup at a stamp interpolated (an ulp off in the yaw), a lookup at Time(0) the record as it
    came (what the lockstep ports compute with)."""
    t = lookup_at(buf, target, source, stamp, timeout_s)
    latest = buf.lookup_transform(target, source, rospy.Time(0))
    return latest if latest.header.stamp == stamp else t
