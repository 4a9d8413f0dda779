"""Pose from far: nearest training vector, refined by directional chamfer matching (001 III-C-2).

The papers take the orientation of the nearest stored training vector of the recognized object
(002 III-B, 000 3.4), then match the blob's edge map against the object's dictionary images with
Fast Directional Chamfer Matching (001 III-C-2, Liu et al. 2010). Here both cues become one
likelihood over the dictionary orientations, which the belief (``belief.py``) fuses over views.

Chamfer matching runs in a normalized frame: the blob's bounding box, squared and resampled to
``DICT_SIZE`` px, which is also how dictionary images are stored, so no scale search is needed.
The directional distance transform is the one of FDCM: per orientation channel the distance to
the nearest edge of that channel, plus ``lambda`` times the orientation difference, minimized
over channels.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .features import FeatureError
from .model import FarModel

DICT_SIZE = 32            # px, side of the normalized dictionary frame
N_ORIENT = 6              # edge orientation channels over [0, pi)
DCM_LAMBDA = 2.0          # px per orientation channel step (FDCM's orientation weight)
TRUNCATE = 6.0            # px, far-from-edge distances are capped (robust to clutter)


@dataclass
class PoseEstimate:
    yaws_deg: np.ndarray        # dictionary orientations of the object
    likelihood: np.ndarray      # normalized, same length: the per-view pose belief
    nn_yaw_deg: float           # orientation of the nearest training vector
    yaw_deg: float              # refined: maximum of the likelihood, sub-bin interpolated


def normalize_crop(rgb: np.ndarray, mask: np.ndarray, size: int = DICT_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Gray image and mask of the blob's squared bounding box, resampled to size x size."""
    m = np.asarray(mask) > 0
    if not m.any():
        raise FeatureError("empty mask")
    ys, xs = np.nonzero(m)
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    h, w = y1 - y0, x1 - x0
    side = max(h, w)
    gray = cv2.cvtColor(np.ascontiguousarray(rgb[y0:y1, x0:x1]), cv2.COLOR_RGB2GRAY).astype(np.float32)
    cm = m[y0:y1, x0:x1].astype(np.float32)
    med = float(np.median(gray[cm > 0])) or 1.0
    sq = np.zeros((side, side, 2), np.float32)
    py, px = (side - h) // 2, (side - w) // 2
    sq[py:py + h, px:px + w, 0] = np.clip(gray / med * 100.0, 0, 255) * cm   # gain-free brightness
    sq[py:py + h, px:px + w, 1] = cm
    interp = cv2.INTER_AREA if side > size else cv2.INTER_LINEAR
    out = cv2.resize(sq, (size, size), interpolation=interp)
    return out[..., 0].astype(np.uint8), (out[..., 1] > 0.5).astype(np.uint8)


def edge_map(gray: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edge pixels (bool) and their orientation channel: the outline plus strong inner edges."""
    g = cv2.GaussianBlur(gray.astype(np.float32), (0, 0), 1.0)
    # the mask outline is an edge even where the object is as dark as the floor
    g = g + 60.0 * cv2.GaussianBlur(mask.astype(np.float32), (0, 0), 1.0)
    gx = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3)
    mag = np.hypot(gx, gy)
    edges = cv2.Canny(np.clip(g, 0, 255).astype(np.uint8), 40, 90) > 0
    ang = (np.arctan2(gy, gx) + np.pi) % np.pi                     # edge direction mod pi
    chan = np.minimum((ang / np.pi * N_ORIENT).astype(int), N_ORIENT - 1)
    edges &= mag > 1e-3
    return edges, chan


def directional_dt(edges: np.ndarray, chan: np.ndarray) -> np.ndarray:
    """FDCM's directional distance transform (N_ORIENT, H, W)."""
    h, w = edges.shape
    dts = np.empty((N_ORIENT, h, w), np.float32)
    for c in range(N_ORIENT):
        src = np.ones((h, w), np.uint8)
        src[edges & (chan == c)] = 0
        if src.all():
            dts[c] = TRUNCATE
        else:
            dts[c] = np.minimum(cv2.distanceTransform(src, cv2.DIST_L2, 3), TRUNCATE)
    out = np.empty_like(dts)
    for c in range(N_ORIENT):
        d = np.abs(np.arange(N_ORIENT) - c)
        d = np.minimum(d, N_ORIENT - d).astype(np.float32)       # orientation is circular mod pi
        out[c] = (dts + DCM_LAMBDA * d[:, None, None]).min(axis=0)
    return np.minimum(out, TRUNCATE + DCM_LAMBDA)


def chamfer_cost(edges_a, chan_a, ddt_b) -> float:
    """Mean directional distance of a's edge pixels to b (inf if a has no edges)."""
    ys, xs = np.nonzero(edges_a)
    if len(ys) == 0:
        return float("inf")
    return float(ddt_b[chan_a[ys, xs], ys, xs].mean())


class PoseEstimator:
    """Pose of a blob with respect to one object of a model, as a likelihood over dictionary yaws.

    ``sigma_feat`` and ``sigma_chamfer`` set how sharply each cue prefers its best orientation
    (in PCA units and pixels); ``use_chamfer`` turns the refinement off (the papers' 002 method).
    """

    def __init__(self, model: FarModel, sigma_feat: float = 0.3, sigma_chamfer: float = 1.0,
                 use_chamfer: bool = True):
        self.model = model
        self.sigma_feat = sigma_feat
        self.sigma_chamfer = sigma_chamfer
        self.use_chamfer = use_chamfer and len(model.dict_object) > 0
        self._ddt: dict[int, tuple[np.ndarray, list]] = {}

    def _dictionary(self, obj: int):
        if obj not in self._ddt:
            sel = np.nonzero(self.model.dict_object == obj)[0]
            order = sel[np.argsort(self.model.dict_yaw[sel])]
            entries = []
            for i in order:
                e, c = edge_map(self.model.dict_images[i], self.model.dict_masks[i])
                entries.append((e, c, directional_dt(e, c)))
            self._ddt[obj] = (self.model.dict_yaw[order].astype(float), entries)
        return self._ddt[obj]

    def estimate(self, z: np.ndarray, obj: int, rgb: np.ndarray | None = None,
                 mask: np.ndarray | None = None) -> PoseEstimate:
        yaws, dist = self.model.nearest_training(np.asarray(z, float).ravel(), obj)
        nn_yaw = float(yaws[int(np.argmin(dist))])
        logl = -(dist - dist.min()) / self.sigma_feat
        if self.use_chamfer and rgb is not None and mask is not None:
            dyaws, entries = self._dictionary(obj)
            gray, m = normalize_crop(rgb, mask)
            e, c = edge_map(gray, m)
            ddt = directional_dt(e, c)
            cost = np.array([0.5 * (chamfer_cost(e, c, de) + chamfer_cost(ee, ce, ddt))
                             for ee, ce, de in entries])
            if np.all(np.isfinite(cost)):
                lc = -(cost - cost.min()) / self.sigma_chamfer
                # both cues live on the dictionary yaws; align by value (the model stores both)
                idx = np.searchsorted(dyaws, yaws)
                ok = (idx < len(dyaws)) & (dyaws[np.minimum(idx, len(dyaws) - 1)] == yaws)
                logl = logl + np.where(ok, lc[np.minimum(idx, len(dyaws) - 1)], lc.min())
        lik = np.exp(logl - logl.max())
        lik /= lik.sum()
        return PoseEstimate(yaws_deg=yaws, likelihood=lik, nn_yaw_deg=nn_yaw,
                            yaw_deg=refine_peak(yaws, np.log(lik + 1e-300)))


def refine_peak(yaws_deg: np.ndarray, logl: np.ndarray) -> float:
    """Sub-bin maximum of a circular log-likelihood by a parabola through the peak's neighbours."""
    n = len(yaws_deg)
    i = int(np.argmax(logl))
    if n < 3:
        return float(yaws_deg[i])
    step = 360.0 / n
    a, b, c = logl[(i - 1) % n], logl[i], logl[(i + 1) % n]
    den = a - 2 * b + c
    off = 0.0 if den >= -1e-9 else 0.5 * (a - c) / den
    return float((yaws_deg[i] + np.clip(off, -0.5, 0.5) * step) % 360.0)


def angle_diff_deg(a, b) -> np.ndarray:
    """Absolute circular difference in degrees."""
    d = np.abs((np.asarray(a, float) - np.asarray(b, float)) % 360.0)
    return np.minimum(d, 360.0 - d)
