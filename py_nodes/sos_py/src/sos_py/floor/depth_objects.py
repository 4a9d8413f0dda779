"""Objects standing on the floor found in the depth image, where the Kinect has depth (< ~4 m).

The parallax test needs an object to cover a few superpixels: a tool pack seen edge-on from
3.5 m is 2 cm wide, a handful of pixels, and the MRF loses it. Its depth returns still stand
12 cm above the floor. Returns above the floor (2 sigma of the Kinect's k z^2 noise plus 8 mm),
binned on a ground grid and grouped 8-connected, are objects when they are small and low;
groups touching anything taller (walls, furniture, legs) are structure, as in the mission's
own structure test.
"""
from __future__ import annotations

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera

from .objects import FloorDetection


def _above_floor(pb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(range on the ground, whether the point stands above the floor by 8 mm + 2 sigma of the
    Kinect's depth noise) for base-frame points."""
    r = np.hypot(pb[:, 0], pb[:, 1])
    return r, pb[:, 2] > 0.008 + 0.0024 * r ** 2


def depth_objects(depth: np.ndarray, cam: PinholeCamera, T_base_optical: np.ndarray,
                  max_range_m: float = 3.5, cell_m: float = 0.03, min_points: int = 40,
                  max_extent_m: float = 0.3, max_height_m: float = 0.3,
                  stride: int = 2) -> list[FloorDetection]:
    """Detections (base frame of this frame) of small objects standing on the floor.

    ``depth``: metres along the optical axis, NaN or 0 where there is no return. ``stride``
    subsamples the image for the grid (the masks are at full resolution)."""
    h, w = depth.shape[:2]
    if (w, h) != (cam.width, cam.height):
        cam = cam.scaled(w / cam.width)
    # ground grid around the camera: x forward, y left
    n = int(np.ceil(2 * max_range_m / cell_m)) + 3

    def base_points(us, vs):
        """Base-frame points of the pixels with a return, and which pixels those are."""
        z = depth[vs, us].astype(float)
        ok = np.isfinite(z) & (z > 0.3)
        pts = cam.rays(np.stack([us[ok], vs[ok]], 1).astype(float)) * z[ok][:, None]
        return pts @ T_base_optical[:3, :3].T + T_base_optical[:3, 3], ok

    def cell(pb):
        return (np.clip(((pb[:, 0] + max_range_m) / cell_m).astype(int) + 1, 0, n - 1),
                np.clip(((pb[:, 1] + max_range_m) / cell_m).astype(int) + 1, 0, n - 1))

    vs, us = np.mgrid[0:h:stride, 0:w:stride]
    pb, ok = base_points(us.ravel(), vs.ravel())
    if not ok.any():
        return []
    us, vs = us.ravel()[ok], vs.ravel()[ok]
    rng, up = _above_floor(pb)
    up &= rng <= max_range_m
    if not up.any():
        return []
    tall = up & (pb[:, 2] > max_height_m)
    ix, iy = cell(pb)
    occ = np.zeros((n, n), np.uint8)
    occ[ix[up], iy[up]] = 1
    high = np.zeros((n, n), np.uint8)
    high[ix[tall], iy[tall]] = 1
    high = cv2.dilate(high, np.ones((3, 3), np.uint8))
    k, lab = cv2.connectedComponents(occ, connectivity=8)
    if k <= 1:
        return []
    touches = np.zeros(k, bool)
    touches[np.unique(lab[high > 0])] = True
    plab = np.where(up, lab[ix, iy], 0)
    out = []
    for c in range(1, k):
        if touches[c]:
            continue
        sel = plab == c
        cnt = int(sel.sum())
        if cnt * stride * stride < min_points:
            continue
        p = pb[sel]
        ext = max(np.ptp(p[:, 0]), np.ptp(p[:, 1]))
        if ext > max_extent_m:
            continue
        # mask at full resolution: every pixel whose return falls in this group's cells
        x0, x1 = int(us[sel].min()), int(min(w, us[sel].max() + stride))
        y0, y1 = int(vs[sel].min()), int(min(h, vs[sel].max() + stride))
        yy, xx = np.mgrid[y0:y1, x0:x1]
        qb, good = base_points(xx.ravel(), yy.ravel())
        qi, qj = cell(qb)
        inside = (lab[qi, qj] == c) & _above_floor(qb)[1]
        mask = np.zeros((y1 - y0) * (x1 - x0), bool)
        mask[np.flatnonzero(good)[inside]] = True
        mask = mask.reshape(y1 - y0, x1 - x0)
        if mask.sum() < min_points:
            continue
        pin = qb[inside]
        xy = np.median(pin[:, :2], axis=0)
        r = float(np.hypot(*xy))
        s = 0.0012 * r * r + 0.01
        cs, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        contour = (max(cs, key=cv2.contourArea).reshape(-1, 2) + [x0, y0]) if cs else np.zeros((0, 2), int)
        det = FloorDetection((x0, y0, x1, y1), mask, contour, int(mask.sum()), 0.0,
                             ground_xy=xy, ground_cov=np.eye(2) * s * s, distance_m=r,
                             size_m=(float(np.ptp(pin[:, 0])), float(np.ptp(pin[:, 1])),
                                     float(pin[:, 2].max())),
                             from_depth=True, n_depth_points=int(inside.sum()), depth_agrees=True)
        det.extra["source"] = "depth"
        det.extra["depth_above_floor"] = int(inside.sum())
        out.append(det)
    return out
