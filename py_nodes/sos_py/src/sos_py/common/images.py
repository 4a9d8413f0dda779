"""sensor_msgs/Image buffers to numpy, checked before they are converted (ROS-free: any object
with the Image fields will do). A bad image raises ``ImageError`` naming what is wrong, with a
short ``cause`` (the same for every image wrong the same way), so a node can warn once per
cause, count them and keep running (``common.health.NodeHealth``).

``check(msg, kind, camera)`` is the whole check (encoding, size against camera_info, step,
buffer length) without converting anything; ``rgb8`` and ``depth_m`` check, then convert."""
from __future__ import annotations

import numpy as np

COLOUR = {"rgb8": (3, False), "bgr8": (3, True), "rgba8": (4, False), "bgra8": (4, True)}
# the Kinect's openni driver publishes rgb/image_raw as its sensor's mosaic: demosaiced here,
# bilinear as image_proc's debayer (OpenCV names a pattern by its second row: GRBG -> BayerGB)
BAYER = {"bayer_grbg8": "COLOR_BayerGB2RGB", "bayer_rggb8": "COLOR_BayerBG2RGB",
         "bayer_bggr8": "COLOR_BayerRG2RGB", "bayer_gbrg8": "COLOR_BayerGR2RGB"}
DEPTH = {"32FC1": (np.float32, 1.0), "16UC1": (np.uint16, 1000.0), "mono16": (np.uint16, 1000.0)}  # units per m


class ImageError(ValueError):
    def __init__(self, message: str, cause: str):
        super().__init__(message)
        self.cause = cause          # e.g. "encoding mono8", "size 320x240 (camera_info 640x480)"


def check(msg, kind: str = "rgb", camera=None) -> None:
    """ImageError unless ``msg`` is a colour (``kind`` "rgb") or depth ("depth") image of the
    camera's size (when ``camera``, a PinholeCamera from camera_info, is given) whose buffer
    holds height x step bytes of at least width pixels."""
    if kind == "rgb" and msg.encoding not in COLOUR and msg.encoding not in BAYER:
        raise ImageError(f"image encoding '{msg.encoding}' is not a colour image (rgb8, bgr8, rgba8, "
                         f"bgra8 or a bayer_*8 mosaic expected): a grey camera would give three "
                         f"equal channels", f"encoding {msg.encoding or '(none)'}")
    if kind == "depth" and msg.encoding not in DEPTH:
        raise ImageError(f"depth encoding '{msg.encoding}' is not 32FC1 (m) or 16UC1 (mm)",
                         f"depth encoding {msg.encoding or '(none)'}")
    nbytes = (1 if msg.encoding in BAYER else COLOUR[msg.encoding][0]) if kind == "rgb" else np.dtype(DEPTH[msg.encoding][0]).itemsize
    if msg.height == 0 or msg.width == 0:
        raise ImageError(f"{msg.encoding} image is empty ({msg.width} x {msg.height})", "empty image")
    if camera is not None and (msg.width, msg.height) != (camera.width, camera.height):
        raise ImageError(f"{msg.encoding} image is {msg.width} x {msg.height} but camera_info says "
                         f"{camera.width} x {camera.height}",
                         f"size {msg.width}x{msg.height} (camera_info {camera.width}x{camera.height})")
    if msg.step < msg.width * nbytes:
        raise ImageError(f"{msg.encoding} image step {msg.step} is less than {msg.width} px x {nbytes} bytes",
                         "step shorter than a row")
    if len(msg.data) < msg.height * msg.step:
        raise ImageError(f"{msg.encoding} image data has {len(msg.data)} bytes, {msg.height} rows of "
                         f"{msg.step} need {msg.height * msg.step}", "data shorter than height x step")


def _rows(msg, dtype, channels: int) -> np.ndarray:
    a = np.frombuffer(bytes(msg.data), np.uint8, msg.height * msg.step).reshape(msg.height, msg.step)
    a = a[:, :msg.width * channels * np.dtype(dtype).itemsize].copy().view(dtype)
    if msg.is_bigendian and np.dtype(dtype).itemsize > 1:
        a = a.byteswap()
    return a.reshape(msg.height, msg.width, channels) if channels > 1 else a.reshape(msg.height, msg.width)


def rgb8(msg, camera=None) -> np.ndarray:
    """H x W x 3 uint8 RGB from a colour image or a Bayer mosaic (demosaiced bilinear); a grey
    (mono8) or other image is an error: the floor and far detectors need colour, and three
    equal channels would hide that."""
    check(msg, "rgb", camera)
    if msg.encoding in BAYER:
        import cv2
        if msg.height % 2 or msg.width % 2:
            raise ImageError(f"{msg.encoding} mosaic is {msg.width} x {msg.height}: a Bayer image has "
                             "an even width and height", "odd-sized Bayer mosaic")
        return cv2.cvtColor(_rows(msg, np.uint8, 1), getattr(cv2, BAYER[msg.encoding]))
    channels, bgr = COLOUR[msg.encoding]
    a = _rows(msg, np.uint8, channels)[..., :3]
    return np.ascontiguousarray(a[..., ::-1] if bgr else a)


def depth_m(msg, camera=None) -> np.ndarray:
    """H x W float32 depth in metres, NaN where there is no return (32FC1 in m, or 16UC1 in mm
    as the openni driver publishes it, 0 = no return)."""
    check(msg, "depth", camera)
    dtype, per_m = DEPTH[msg.encoding]
    z = _rows(msg, dtype, 1).astype(np.float32)
    if per_m != 1.0:
        z = z / per_m
    z[~(z > 0)] = np.nan
    return z
