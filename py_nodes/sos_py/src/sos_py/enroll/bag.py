"""Read an enrollment capture bag into plain frames (the adapter: rosbag in, numpy out).

Topics are the Kinect driver's and the base's (``sim.record_bag.TOPICS``, what
``./sos sim capture`` and ``enroll.launch`` write): RGB (rgb8/bgr8), registered depth (32FC1 m
or 16UC1 mm), the RGB camera_info, and the camera pose from /tf_static (base -> optical) and
odom -> base from /odom (the nearest message within 0.2 s); an RGB image and the depth image
nearest its stamp within ``PAIR_GAP_S`` make a frame. Lens distortion in camera_info.D is ignored (a few pixels at the
image border; the object is at the centre).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sos_py.common.camera import PinholeCamera
from sos_py.common.transforms import matrix_of


class CaptureError(ValueError):
    """The bag cannot be an enrollment capture; the message says what is missing."""


@dataclass
class CapFrame:
    stamp: float
    rgb: np.ndarray            # HxWx3 uint8
    depth: np.ndarray          # HxW float32 m, NaN = no return
    camera: PinholeCamera
    T_odom_optical: np.ndarray  # 4x4


RGB, DEPTH, INFO = "/camera/rgb/image_raw", "/camera/depth_registered/image_raw", "/camera/rgb/camera_info"
GT = "/sim_ground_truth/objects"


def _image(msg) -> np.ndarray:
    enc = msg.encoding.lower()
    if enc in ("rgb8", "bgr8"):
        a = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)[:, :msg.width * 3]
        a = a.reshape(msg.height, msg.width, 3)
        return a[..., ::-1].copy() if enc == "bgr8" else a.copy()
    if enc == "32fc1":
        return np.frombuffer(msg.data, np.float32).reshape(msg.height, msg.width).copy()
    if enc in ("16uc1", "mono16"):
        d = np.frombuffer(msg.data, np.uint16).reshape(msg.height, msg.width).astype(np.float32) / 1000.0
        d[d == 0] = np.nan
        return d
    raise CaptureError(f"image encoding '{msg.encoding}' is not supported (rgb8, bgr8, 32FC1, 16UC1)")


def _static_chain(static: dict, base: str, child: str) -> np.ndarray:
    """base -> child through /tf_static (parent links of the child up to the base)."""
    T, frame = np.eye(4), child
    for _ in range(20):
        if frame == base:
            return T
        if frame not in static:
            break
        parent, Tp = static[frame]
        T, frame = Tp @ T, parent
    raise CaptureError(f"/tf_static has no chain from '{base}' to the camera frame '{child}'")


PAIR_GAP_S = 0.015   # s, an RGB image and a depth image this close are one frame (a 30 Hz Kinect: 33 ms apart)


def pair_stamps(rgb_ns: list[int], depth_ns: list[int], gap_s: float = PAIR_GAP_S) -> list[tuple[int, int]]:
    """(RGB, depth) stamps in ns of one frame each: the nearest depth image within ``gap_s``.
    The simulator stamps both alike; a live driver's streams may be a few ms apart."""
    if not depth_ns:
        return []
    d = np.asarray(depth_ns, np.int64)
    out = []
    for r in rgb_ns:
        i = int(np.searchsorted(d, r))
        j = min((k for k in (i - 1, i) if 0 <= k < len(d)), key=lambda k: abs(int(d[k]) - r))
        if abs(int(d[j]) - r) <= gap_s * 1e9:
            out.append((r, int(d[j])))
    return out


def read_capture(path, every: int = 1) -> tuple[list[CapFrame], dict]:
    """Frames (every ``every``-th RGB-D pair) and a summary; CaptureError on a bad bag."""
    import rosbag
    try:
        bag = rosbag.Bag(str(path))
    except (OSError, rosbag.ROSBagException) as e:
        raise CaptureError(f"cannot read bag {path}: {e}") from None
    with bag:
        topics = bag.get_type_and_topic_info().topics
        missing = [t for t, what in ((RGB, "RGB images"), (DEPTH, "depth images"), (INFO, "camera_info"))
                   if t not in topics]
        if missing:
            raise CaptureError(f"bag {path} has no {', '.join(missing)}: an enrollment capture needs "
                               f"{RGB}, {DEPTH} and {INFO} (enroll.launch / ./sos sim capture)")
        static, odom, rgbs, depths, info, sim = {}, [], {}, {}, None, []
        for topic, msg, _ in bag.read_messages(topics=[RGB, DEPTH, INFO, "/tf_static", "/odom", GT]):
            if topic == GT and not sim:
                # a simulated capture names the class it drew: how the simulator draws the
                # enrolled object later (never used by the segmentation or the models)
                sim = [(o.class_name, o.pose.position.x, o.pose.position.y) for o in msg.objects]
            elif topic == "/tf_static":
                for tr in msg.transforms:
                    static[tr.child_frame_id] = (tr.header.frame_id, matrix_of(tr.transform))
            elif topic == "/odom":
                odom.append((msg.header.stamp.to_sec(), msg.pose.pose, msg.child_frame_id))
            elif topic == INFO and info is None:
                info = msg
            elif topic == RGB:
                rgbs[msg.header.stamp.to_nsec()] = msg
            elif topic == DEPTH:
                depths[msg.header.stamp.to_nsec()] = msg
    if not odom:
        raise CaptureError(f"bag {path} has no /odom: the camera's pose is needed to place the views")
    pairs = pair_stamps(sorted(rgbs), sorted(depths))
    if not pairs:
        raise CaptureError(f"bag {path}: no RGB image has a depth image within {PAIR_GAP_S * 1e3:.0f} ms "
                           "of its stamp")
    stamps = [r for r, _ in pairs]
    depths = {r: depths[d] for r, d in pairs}
    cam = PinholeCamera(info.width, info.height, info.K[0], info.K[4], info.K[2], info.K[5])
    T_base_opt = _static_chain(static, odom[0][2], rgbs[stamps[0]].header.frame_id)
    ot = np.array([o[0] for o in odom])
    frames = []
    for ns in stamps[::max(1, every)]:
        t = ns * 1e-9
        i = int(np.argmin(np.abs(ot - t)))
        if abs(ot[i] - t) > 0.2:
            continue
        p = odom[i][1]
        Tb = matrix_of(p)
        frames.append(CapFrame(t, _image(rgbs[ns]), _image(depths[ns]).astype(np.float32), cam, Tb @ T_base_opt))
    if not frames:
        raise CaptureError(f"bag {path}: no image has an odometry pose within 0.2 s")
    return frames, {"images": len(stamps), "frames": len(frames), "sim_objects": sim,
                    "duration_s": (stamps[-1] - stamps[0]) * 1e-9}
