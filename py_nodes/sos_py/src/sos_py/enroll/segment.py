"""Find the captured object in every frame: floor plane + the cluster at the capture's centre.

The capture's centre is where the camera's headings meet (the robot, or the person carrying
the Kinect, faces the object): the least-squares intersection of the ground-plane lines
through each camera along its optical axis. In each frame the depth returns standing above
the floor by the floor module's noise band (``floor.depth_objects._above_floor``: 8 mm +
2 sigma of the Kinect's k z^2) within ``radius`` of the centre are the object; its pixels are
the mask, its azimuth and distance as seen from the camera are the view's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from sos_py.floor.depth_objects import _above_floor

from .bag import CapFrame, CaptureError


@dataclass
class View:
    index: int
    azimuth_deg: float         # around the centre, 0 = the first frame's side
    distance_m: float          # horizontal camera -> centre
    mask: np.ndarray           # HxW bool, the object's pixels
    points: np.ndarray         # (N, 3) odom frame, the object's returns
    frame: CapFrame


def capture_centre(frames: list[CapFrame], max_spread_m: float = 0.25) -> np.ndarray:
    """(x, y) in odom where the cameras' headings meet; CaptureError when they do not."""
    A, b, dirs = np.zeros((2, 2)), np.zeros(2), []
    for f in frames:
        c = f.T_odom_optical[:2, 3]
        d = f.T_odom_optical[:2, 2]
        n = np.linalg.norm(d)
        if n < 0.3:
            continue                                  # looking at the floor or ceiling
        d = d / n
        P = np.eye(2) - np.outer(d, d)
        A += P
        b += P @ c
        dirs.append((c, d))
    if len(dirs) < 3 or np.linalg.cond(A) > 1e6:
        raise CaptureError("the object was never centred: the camera's headings do not meet at one "
                           "place (drive around the object, facing it)")
    x = np.linalg.solve(A, b)
    miss = [np.linalg.norm((np.eye(2) - np.outer(d, d)) @ (x - c)) for c, d in dirs]
    if np.median(miss) > max_spread_m:
        raise CaptureError(f"the object was never centred: the camera's headings pass the best common "
                           f"point {np.median(miss):.2f} m away (median; at most {max_spread_m} m)")
    return x


def segment_frame(f: CapFrame, centre: np.ndarray, radius: float = 0.25, max_height: float = 0.6,
                  min_points: int = 40) -> tuple[np.ndarray, np.ndarray] | None:
    """(mask, odom points) of the object in one frame, or None when it is not seen."""
    from sos_py.sim.sensor import organized_cloud
    xyz = organized_cloud(f.depth, f.camera).reshape(-1, 3)
    ok = np.isfinite(xyz).all(axis=1)
    po = np.full_like(xyz, np.nan)
    po[ok] = xyz[ok] @ f.T_odom_optical[:3, :3].T + f.T_odom_optical[:3, 3]
    cam_xy = f.T_odom_optical[:2, 3]
    rel = np.zeros_like(po)
    rel[ok] = po[ok] - np.array([cam_xy[0], cam_xy[1], 0.0])
    _, above = _above_floor(np.nan_to_num(rel))
    near = np.hypot(po[:, 0] - centre[0], po[:, 1] - centre[1]) < radius
    sel = ok & above & near & (po[:, 2] < max_height)
    if sel.sum() < min_points:
        return None
    H, W = f.depth.shape
    mask = sel.reshape(H, W).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n < 2:
        return None
    big = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    mask = lab == big
    keep = mask.reshape(-1) & sel
    if keep.sum() < min_points:
        return None
    return mask, po[keep]


def segment_capture(frames: list[CapFrame], radius: float = 0.25, min_share: float = 0.3,
                    progress=None) -> tuple[list[View], np.ndarray]:
    """The views where the object was found, and the centre; CaptureError when it is found in
    fewer than ``min_share`` of the frames."""
    centre = capture_centre(frames)
    views, az0 = [], None
    it = progress(frames, desc="enroll: segment", unit="frame") if progress else frames
    for i, f in enumerate(it):
        seg = segment_frame(f, centre, radius)
        if seg is None:
            continue
        c = f.T_odom_optical[:2, 3]
        az = math.degrees(math.atan2(c[1] - centre[1], c[0] - centre[0]))
        az0 = az if az0 is None else az0
        views.append(View(i, (az - az0) % 360.0, float(np.hypot(*(c - centre))), seg[0], seg[1], f))
    if len(views) < max(3, min_share * len(frames)):
        raise CaptureError(f"the object was never centred: found in {len(views)} of {len(frames)} frames "
                           f"within {radius} m of the capture's centre ({centre[0]:.2f}, {centre[1]:.2f})")
    return views, centre


def angle_gaps(azimuths, bin_deg: float = 30.0) -> list[tuple[float, float]]:
    """Ranges of ``bin_deg`` bins (merged, wrapping) with no view: [(from, to) deg]."""
    nb = int(round(360.0 / bin_deg))
    seen = np.zeros(nb, bool)
    for a in azimuths:
        seen[int((a % 360.0) // bin_deg) % nb] = True
    if seen.all():
        return []
    if not seen.any():
        return [(0.0, 360.0)]
    start = int(np.argmax(seen))                     # walk from a seen bin so gaps do not split
    gaps, run = [], None
    for k in range(1, nb + 1):
        i = (start + k) % nb
        if not seen[i] and run is None:
            run = i
        if seen[i] and run is not None:
            gaps.append((run * bin_deg, (i * bin_deg) if i else 360.0))
            run = None
    return gaps
