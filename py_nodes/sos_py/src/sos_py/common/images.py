"""sensor_msgs/Image buffers to numpy, checked before they are converted (ROS-free: any object
with the Image fields will do). A bad image raises ``ImageError`` naming what is wrong, so a
node can warn once per cause and keep running."""
from __future__ import annotations

import numpy as np

COLOUR = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True)}


class ImageError(ValueError):
    pass


def _check(msg, camera, channels: int, itemsize: int) -> None:
    if msg.height == 0 or msg.width == 0:
        raise ImageError(f"{msg.encoding} image is empty ({msg.width} x {msg.height})")
    if camera is not None and (msg.width, msg.height) != (camera.width, camera.height):
        raise ImageError(f"{msg.encoding} image is {msg.width} x {msg.height} but camera_info says "
                         f"{camera.width} x {camera.height}")
    if msg.step < msg.width * channels * itemsize:
        raise ImageError(f"{msg.encoding} image step {msg.step} is less than {msg.width} px x "
                         f"{channels * itemsize} bytes")
    if len(msg.data) < msg.height * msg.step:
        raise ImageError(f"{msg.encoding} image data has {len(msg.data)} bytes, {msg.height} rows of "
                         f"{msg.step} need {msg.height * msg.step}")


def _rows(msg, dtype, channels: int) -> np.ndarray:
    a = np.frombuffer(bytes(msg.data), np.uint8, msg.height * msg.step).reshape(msg.height, msg.step)
    a = a[:, :msg.width * channels * np.dtype(dtype).itemsize].copy().view(dtype)
    if msg.is_bigendian and np.dtype(dtype).itemsize > 1:
        a = a.byteswap()
    return a.reshape(msg.height, msg.width, channels) if channels > 1 else a.reshape(msg.height, msg.width)


def rgb8(msg, camera=None) -> np.ndarray:
    """H x W x 3 uint8 RGB from a colour image; a grey (mono8) or other image is an error: the
    floor and far detectors need colour, and three equal channels would hide that."""
    if msg.encoding not in COLOUR:
        raise ImageError(f"image encoding '{msg.encoding}' is not a colour image (rgb8, bgr8, rgba8 "
                         f"or bgra8 expected)")
    channels, bgr = COLOUR[msg.encoding]
    _check(msg, camera, channels, 1)
    a = _rows(msg, np.uint8, channels)[..., :3]
    return np.ascontiguousarray(a[..., ::-1] if bgr else a)


def depth_m(msg, camera=None) -> np.ndarray:
    """H x W float32 depth in metres, NaN where there is no return (32FC1 in m, or 16UC1 in mm
    as the openni driver publishes it, 0 = no return)."""
    if msg.encoding in ("32FC1",):
        _check(msg, camera, 1, 4)
        z = _rows(msg, np.float32, 1)
    elif msg.encoding in ("16UC1", "mono16"):
        _check(msg, camera, 1, 2)
        z = _rows(msg, np.uint16, 1).astype(np.float32) / 1000.0
    else:
        raise ImageError(f"depth encoding '{msg.encoding}' is not 32FC1 (m) or 16UC1 (mm)")
    z = z.astype(np.float32)
    z[~(z > 0)] = np.nan
    return z
