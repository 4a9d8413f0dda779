"""Numbers as ROS messages carry them: float32 fields. The in-process ports and the nodes must
see the same values to the last bit (the lockstep agreement), so both read a float32 field's
value through these."""
from __future__ import annotations

import numpy as np


def f32(x: float) -> float:
    """The value a float32 field carries of ``x``."""
    return float(np.float32(x))


def decimal_of_f32(x: float) -> float:
    """The shortest decimal a float32 field holds (0.05000000074505806 -> 0.05): a map's
    resolution as it was configured (a float32 0.05 m put 1e-8 m errors in every path)."""
    return float(str(np.float32(x)))          # numpy prints a float32's shortest round trip
