"""How long a node waits for tf at a message's stamp (the C++ nodes: sos_cpp/tf_wait.h)."""
from __future__ import annotations

import time

# in a strict lockstep the simulated clock stands still until every node has answered the tick:
# a transform that is not there would block a sim-time wait for ever
WALL_CAP_S = 2.0


def tf_wait_s(stamp_s: float, now_s: float, timeout_s: float) -> float:
    """Seconds to wait so that the clock passes the stamp by ``timeout_s``, and never less.

    tf2 counts a lookup's timeout from the node's clock. Under /use_sim_time that clock can lag
    the message by a whole step (the image came before the /clock tick naming its time), so a
    0.1 s timeout at 10 Hz ended at the next tick, before the transform at the stamp arrived: in
    about one floor_sim run in four a whole frame of objects had no ground pose. On a robot the
    clock is past the stamp and this is the plain timeout.
    """
    return max(float(timeout_s), float(stamp_s) + float(timeout_s) - float(now_s))


def wait_until(ready, clock_now, stamp_s: float, timeout_s: float, wall_cap_s: float = WALL_CAP_S,
               poll_s: float = 0.002, stop=lambda: False) -> bool:
    """Poll ``ready()`` until it holds (True), the node's clock ``clock_now()`` passes the stamp
    by ``timeout_s``, or ``timeout_s + wall_cap_s`` of wall time went by (False)."""
    until = max(float(clock_now()), float(stamp_s)) + float(timeout_s)
    give_up = time.monotonic() + float(timeout_s) + float(wall_cap_s)
    while not ready():
        if clock_now() >= until or time.monotonic() >= give_up or stop():
            return False
        time.sleep(poll_s)
    return True
