"""Blobs of non-floor superpixels -> detected objects with mask, contour and a ground-plane position."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera, ground_point


@dataclass
class FloorDetection:
    bbox: tuple[int, int, int, int]          # x0, y0, x1, y1 (inclusive-exclusive) in the image
    mask: np.ndarray                          # bool, bbox-sized
    contour: np.ndarray                       # K x 2 image pixels
    area_px: int
    peak_sigma: float                         # strongest superpixel error in noise units
    ground_xy: np.ndarray | None = None       # base frame of frame 2 (m)
    ground_cov: np.ndarray | None = None      # 2 x 2 (m^2)
    distance_m: float | None = None
    size_m: tuple[float, float, float] | None = None
    from_depth: bool = False
    n_depth_points: int = 0
    depth_agrees: bool | None = None
    world_xy: np.ndarray | None = None        # odom/map frame when the robot pose is given
    world_cov: np.ndarray | None = None
    track_id: int | None = None
    extra: dict = field(default_factory=dict)


def extract_blobs(obj_mask: np.ndarray, strength: np.ndarray, min_area: int) -> list[FloorDetection]:
    """Connected components of the object mask (8-connected), each with its contour."""
    n, lab, stats, _ = cv2.connectedComponentsWithStats(obj_mask.astype(np.uint8), connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, h, area = (int(s) for s in stats[k])
        if area < min_area:
            continue
        m = lab[y:y + h, x:x + w] == k
        cs, _ = cv2.findContours(m.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        c = max(cs, key=cv2.contourArea).reshape(-1, 2) + [x, y] if cs else np.zeros((0, 2), int)
        peak = float(np.max(strength[y:y + h, x:x + w][m]))
        out.append(FloorDetection((x, y, x + w, y + h), m, c, int(area), peak))
    return out


def merge_across_unmeasured(blobs: list[FloorDetection], labels: np.ndarray, floor_evidence: np.ndarray,
                            max_gap: int, strength: np.ndarray) -> list[FloorDetection]:
    """Join blobs one above the other when nothing between them says floor.

    A white bottle's cap and label stand out from a dark carpet, its smooth body between them
    does not (no texture for parallax, and near the camera it fills its own neighbourhood in the
    colour model).  Two blobs whose columns overlap by half the narrower one, at most
    ``max_gap`` px apart vertically, are one object when no superpixel in the gap between them
    (``labels``: superpixel per pixel, -1 outside; ``floor_evidence`` per superpixel) was
    measured to be floor."""
    out = sorted(blobs, key=lambda b: b.bbox[1])
    merged = True
    while merged:
        merged = False
        for i in range(len(out)):
            for j in range(i + 1, len(out)):
                a, b = out[i], out[j]
                top, bot = (a, b) if a.bbox[1] <= b.bbox[1] else (b, a)
                x0, x1 = max(a.bbox[0], b.bbox[0]), min(a.bbox[2], b.bbox[2])
                narrow = min(a.bbox[2] - a.bbox[0], b.bbox[2] - b.bbox[0])
                gap0, gap1 = top.bbox[3], bot.bbox[1]
                if x1 - x0 < 0.5 * narrow or gap1 - gap0 > max_gap:
                    continue
                if gap1 > gap0:
                    sp = np.unique(labels[gap0:gap1, x0:x1])
                    sp = sp[sp >= 0]
                    if len(sp) == 0 or floor_evidence[sp].any():
                        continue
                out[i] = _union(a, b, strength)
                del out[j]
                merged = True
                break
            if merged:
                break
    return out


def _union(a: FloorDetection, b: FloorDetection, strength: np.ndarray) -> FloorDetection:
    """One detection covering both blobs (their masks and the gap between them, column-wise)."""
    x0, y0 = min(a.bbox[0], b.bbox[0]), min(a.bbox[1], b.bbox[1])
    x1, y1 = max(a.bbox[2], b.bbox[2]), max(a.bbox[3], b.bbox[3])
    m = np.zeros((y1 - y0, x1 - x0), bool)
    for d in (a, b):
        m[d.bbox[1] - y0:d.bbox[3] - y0, d.bbox[0] - x0:d.bbox[2] - x0] |= d.mask
    # fill each column between its first and last mask pixel: the surface between the parts
    rows = np.arange(m.shape[0])[:, None]
    has = m.any(axis=0)
    first = np.where(has, m.argmax(axis=0), 0)
    last = np.where(has, m.shape[0] - 1 - m[::-1].argmax(axis=0), -1)
    m |= (rows >= first) & (rows <= last)
    cs, _ = cv2.findContours(m.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    c = max(cs, key=cv2.contourArea).reshape(-1, 2) + [x0, y0] if cs else np.zeros((0, 2), int)
    return FloorDetection((x0, y0, x1, y1), m, c, int(m.sum()), max(a.peak_sigma, b.peak_sigma))


def refine_by_colour(det: FloorDetection, rgb: np.ndarray, floor, scale: float, min_novelty: float,
                     min_keep: float = 0.25, grow_px: int = 4) -> None:
    """Fit the blob to its pixels whose colour differs from the floor around them.

    Superpixels spill over an object's edge into the floor and its contact shadow, or stop short
    of it (a superpixel seam, a diluted superpixel): then the lowest blob row is not where the
    object touches the floor and the pinhole range is off.  The novel pixels (``floor``:
    appearance.FloorColour at processing ``scale``) within ``grow_px`` of the blob that connect
    to it are taken instead; kept only when enough of the blob survives (a floor-coloured
    object keeps its superpixel mask).
    """
    H, W = rgb.shape[:2]
    det.extra["bbox_superpixels"] = det.bbox
    x0, y0, x1, y1 = det.bbox
    ex0, ey0 = max(0, x0 - grow_px), max(0, y0 - grow_px)
    ex1, ey1 = min(W, x1 + grow_px), min(H, y1 + grow_px)
    z = floor.image_novelty(rgb, (ex0, ey0, ex1, ey1), scale)
    seed = np.zeros(z.shape, bool)
    seed[y0 - ey0:y1 - ey0, x0 - ex0:x1 - ex0] = det.mask
    novel = z >= min_novelty
    _, cc = cv2.connectedComponents(novel.astype(np.uint8), connectivity=8)
    touch = np.unique(cc[seed & novel])
    touch = touch[touch > 0]
    m = np.isin(cc, touch) & novel
    if m.sum() < max(3, min_keep * det.mask.sum()) or m.sum() > 3 * det.mask.sum() + 20:
        return
    ys, xs = np.nonzero(m)
    nx0, ny0, nx1, ny1 = xs.min(), ys.min(), xs.max() + 1, ys.max() + 1
    det.mask = m[ny0:ny1, nx0:nx1]
    det.bbox = (ex0 + int(nx0), ey0 + int(ny0), ex0 + int(nx1), ey0 + int(ny1))
    det.area_px = int(det.mask.sum())
    cs, _ = cv2.findContours(det.mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if cs:
        det.contour = max(cs, key=cv2.contourArea).reshape(-1, 2) + [det.bbox[0], det.bbox[1]]


def floor_behind_fraction(det: FloorDetection, sp_labels: np.ndarray, sp_novelty: np.ndarray,
                          max_novelty: float, rows: int = 3) -> float:
    """Fraction of the pixels just above the blob (the floor behind it) in floor-coloured superpixels.

    An object on the open floor has floor behind it; a wall's baseboard, a cabinet's plinth or a
    furniture leg has the wall or the furniture.
    """
    x0, y0, x1, _ = det.extra.get("bbox_superpixels", det.bbox)
    ya = max(0, y0 - rows)
    if ya >= y0:
        return 1.0
    lab = sp_labels[ya:y0, x0:x1]
    ok = lab >= 0
    if not ok.any():
        return 0.0      # above the processed rows: nothing known to be floor
    return float(np.mean(sp_novelty[lab[ok]] < max_novelty) * ok.mean())


def behind_vs_front_change(det: FloorDetection, rgb: np.ndarray, floor, scale: float, rows: int = 3,
                           gap: int = 1) -> float:
    """Colour change (floor spread units) between the strip just behind (above) the blob and the
    strip just in front of (below) it.  On the open floor both are floor; at a wall's base or a
    cabinet's plinth the strip behind is the wall or the cabinet."""
    H = rgb.shape[0]
    x0, y0, x1, y1 = det.extra.get("bbox_superpixels", det.bbox)
    a0, a1 = max(0, y0 - gap - rows), max(0, y0 - gap)
    b0, b1 = min(H, y1 + gap), min(H, y1 + gap + rows)
    if a1 <= a0 or b1 <= b0:
        return 0.0
    above = rgb[a0:a1, x0:x1].reshape(-1, 3).astype(np.float64).mean(0)
    below = rgb[b0:b1, x0:x1].reshape(-1, 3).astype(np.float64).mean(0)
    return floor.difference(above, below, ((x0 + x1) / 2 + 0.5) * scale - 0.5, (y0 + 0.5) * scale - 0.5)


def horizon_row(cam: PinholeCamera, T_base_optical: np.ndarray) -> float:
    """Image row of the horizon at the image centre column (the floor is below it)."""
    # a far point straight ahead on the floor plane, level with the camera
    fwd = T_base_optical[:3, :3].T @ np.array([1.0, 0.0, 0.0])
    if fwd[2] <= 1e-6:
        return -math.inf if fwd[1] < 0 else math.inf
    return cam.cy + cam.fy * fwd[1] / fwd[2]


def localize_pinhole(det: FloorDetection, cam: PinholeCamera, T_base_optical: np.ndarray,
                     pixel_sigma: float, tilt_sigma_deg: float) -> None:
    """Ground position from the blob's lowest pixels (where it touches the floor) and its covariance.

    The contact point seen is the object's front edge; half the blob's metric width is added along
    the viewing ray to move it to the object's centre.  With H the camera height and theta the angle
    below the horizon, range r = H / tan(theta) and dr/dtheta = -(H^2 + r^2) / H, so the range
    uncertainty grows with the square of the distance; the lateral one with the distance.
    """
    x0, y0, x1, y1 = det.bbox
    ys, xs = np.nonzero(det.mask)
    ys, xs = ys + y0, xs + x0
    v_bot = ys.max()
    low = ys >= v_bot - 1
    u_c = float(np.mean(xs[low]))
    p = ground_point(cam, np.array([[u_c, v_bot + 0.5]]), T_base_optical)[0]
    if not np.isfinite(p).all():
        return
    o = T_base_optical[:3, 3]
    dxy = p[:2] - o[:2]
    rng = float(np.hypot(*dxy))
    if rng < 1e-6:
        return
    H = float(o[2])
    width_m = (x1 - x0) * rng / cam.fx
    height_m = max(0.0, (v_bot - y0)) * rng / cam.fy
    bearing = dxy / rng
    centre = p[:2] + bearing * width_m / 2.0
    theta = math.atan2(H, rng)
    s_theta = math.hypot(pixel_sigma / cam.fy, math.radians(tilt_sigma_deg))
    s_r = (H * H + rng * rng) / H * s_theta
    s_l = rng * pixel_sigma / cam.fx + 0.25 * width_m
    R = np.array([[bearing[0], -bearing[1]], [bearing[1], bearing[0]]])
    det.ground_xy = centre
    det.ground_cov = R @ np.diag([s_r ** 2 + (width_m / 2) ** 2 / 3, s_l ** 2]) @ R.T
    det.distance_m = float(np.hypot(*(centre - o[:2])))
    det.size_m = (width_m, width_m, height_m)
    det.extra["theta_deg"] = math.degrees(theta)


def rng_of(pb: np.ndarray) -> np.ndarray:
    return np.hypot(pb[:, 0], pb[:, 1])


def localize_depth(det: FloorDetection, cam: PinholeCamera, T_base_optical: np.ndarray,
                   depth: np.ndarray, depth_max: float, min_points: int, check_sigma: float) -> None:
    """Replace the pinhole position by the median of the blob's depth returns where there are enough."""
    x0, y0, x1, y1 = det.bbox
    z = depth[y0:y1, x0:x1][det.mask]
    ok = np.isfinite(z) & (z > 0.1) & (z < depth_max)
    det.n_depth_points = int(ok.sum())
    if det.n_depth_points < min_points:
        return
    ys, xs = np.nonzero(det.mask)
    uv = np.stack([xs[ok] + x0, ys[ok] + y0], 1).astype(float)
    pts = cam.rays(uv) * z[ok][:, None]
    pb = pts @ T_base_optical[:3, :3].T + T_base_optical[:3, 3]
    # the blob's floor pixels lie around and behind the object: use the returns above the floor
    up = pb[:, 2] > 0.008 + 0.0024 * rng_of(pb) ** 2      # 8 mm + 2 sigma of the Kinect
    det.extra["depth_above_floor"] = int(up.sum())
    if up.sum() >= min_points:
        pb = pb[up]
    xy = np.median(pb[:, :2], axis=0)
    o = T_base_optical[:3, 3]
    rng = float(np.hypot(*(xy - o[:2])))
    if det.ground_xy is not None and det.ground_cov is not None:
        d = xy - det.ground_xy
        try:
            m2 = float(d @ np.linalg.solve(det.ground_cov, d))
        except np.linalg.LinAlgError:
            m2 = float("inf")
        det.depth_agrees = bool(m2 <= check_sigma ** 2)
    s = 0.0012 * rng * rng + 0.01      # Kinect sigma_z = k z^2, plus the object's own extent
    det.ground_xy = xy
    det.ground_cov = np.eye(2) * s * s
    det.distance_m = rng
    det.from_depth = True
    h = float(np.max(pb[:, 2]))
    if det.size_m is not None:
        det.size_m = (det.size_m[0], det.size_m[1], h)


def tall_structure_above(det: FloorDetection, cam: PinholeCamera, T_base_optical: np.ndarray,
                         depth: np.ndarray, max_height: float, radius: float, min_points: int,
                         depth_max: float, stride: int = 2) -> bool:
    """Whether the depth image shows something taller than ``max_height`` standing where the
    blob is: returns in the blob's image columns, above its bottom row, within ``radius`` (plus
    half the blob's width) of its ground position.  A small object has nothing but floor and
    itself there; the foot of a chair or table leg, a cabinet's plinth or a wall's baseboard has
    the rest of the structure above it (which the floor region of the image may cut off)."""
    if det.ground_xy is None or det.distance_m is None:
        return False
    x0, y0, x1, y1 = det.bbox
    sub = depth[:y1:stride, x0:x1:stride]
    vs, us = np.mgrid[0:y1:stride, x0:x1:stride]
    z = sub.ravel().astype(float)
    ok = np.isfinite(z) & (z > 0.1) & (z < depth_max)
    if ok.sum() < min_points:
        return False
    uv = np.stack([us.ravel()[ok], vs.ravel()[ok]], 1).astype(float)
    pb = (cam.rays(uv) * z[ok][:, None]) @ T_base_optical[:3, :3].T + T_base_optical[:3, 3]
    half_w = 0.5 * (det.size_m[0] if det.size_m is not None else 0.0)
    near = np.hypot(*(pb[:, :2] - det.ground_xy).T) <= radius + half_w
    return int((near & (pb[:, 2] > max_height)).sum()) * stride * stride >= min_points
