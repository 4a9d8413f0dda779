"""PyBullet, imported without its banners on stdout.

PyBullet's C code prints 'pybullet build time ...' at import and 'argv[0]=' at connect; on
stdout they would spoil command output and JSON, so fd 1 is silenced around both.
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import sys

_libc = ctypes.CDLL(None)


@contextlib.contextmanager
def quiet_stdout():
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        _libc.fflush(None)  # C stdio buffers go to /dev/null, not to the restored stdout
        os.dup2(saved, 1)
        os.close(saved)


with quiet_stdout():
    import pybullet
    from pybullet_utils import bullet_client


def connect_direct():
    """A new PyBullet DIRECT client (its own simulation and TinyRenderer)."""
    with quiet_stdout():
        return bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
