"""How long a node waits for tf at a message's stamp."""
from __future__ import annotations


def tf_wait_s(stamp_s: float, now_s: float, timeout_s: float) -> float:
    """Seconds to wait so that the clock passes the stamp by ``timeout_s``, and never less.

    tf2 counts a lookup's timeout from the node's clock. Under /use_sim_time that clock can lag
    the message by a whole step (the image came before the /clock tick naming its time), so a
    0.1 s timeout at 10 Hz ended at the next tick, before the transform at the stamp arrived: in
    about one floor_sim run in four a whole frame of objects had no ground pose. On a robot the
    clock is past the stamp and this is the plain timeout.
    """
    return max(float(timeout_s), float(stamp_s) + float(timeout_s) - float(now_s))
