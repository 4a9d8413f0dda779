"""Colour evidence per superpixel: how unlike the floor around it a superpixel looks.

A 5 cm object at 5 m moves less than half a pixel against the floor between frames, below the
noise there, but it usually differs in colour from the floor around it.  Each superpixel is
compared with the floor superpixels nearest to it in the image (``FloorColour``), in log
brightness and rg chromaticity: a camera's auto exposure, vignetting and pools of lamp light
change brightness smoothly and leave chromaticity alone; planks, tiles and carpet tiles change
the floor's colour from place to place, which a model of the nearby floor follows and one
colour per band of image rows does not (the measured difference is in ``README.md``).  The same
model scores pixels for the blob tests.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def superpixel_means(img: np.ndarray, labels: np.ndarray, n: int, cnt: np.ndarray) -> np.ndarray:
    """n x C mean of ``img`` (H x W x C) over each superpixel label 0..n-1."""
    lab = labels.ravel()
    flat = img.reshape(len(lab), -1).astype(np.float64)
    return np.stack([np.bincount(lab, weights=flat[:, c], minlength=n) for c in range(flat.shape[1])],
                    1) / cnt[:, None]


def chroma_features(mean_rgb: np.ndarray) -> np.ndarray:
    """Log brightness and rg chromaticity (a gain on all channels moves only the first; both
    scaled to ~1 unit per visible step on a mid-grey floor)."""
    s = mean_rgb.sum(1, keepdims=True) + 1e-3
    return np.concatenate([30.0 * np.log(s / 3.0 + 1.0), 300.0 * mean_rgb[:, :2] / s], 1)


def band_novelty(feats: np.ndarray, row: np.ndarray, floorish: np.ndarray, per_band: int = 120,
                 min_spread: float = 0.5) -> np.ndarray:
    """RMS difference (robust spread units) of each superpixel's features from the median of the
    floor-like superpixels in its band of image rows (``per_band`` of them per band): the
    floor's broad look, which a large object near the camera does not take over."""
    n = len(feats)
    idx = np.nonzero(floorish)[0]
    if len(idx) < 8:
        return np.zeros(n)
    order = idx[np.argsort(row[idx])]
    chunks = np.array_split(order, max(1, len(order) // max(per_band, 1)))
    cen = np.array([np.median(row[c]) for c in chunks])
    med = np.array([np.median(feats[c], axis=0) for c in chunks])
    spread = np.array([np.maximum(1.4826 * np.median(np.abs(feats[c] - m), axis=0), min_spread)
                       for c, m in zip(chunks, med)])
    m = np.stack([np.interp(row, cen, med[:, j]) for j in range(feats.shape[1])], 1)
    s = np.stack([np.interp(row, cen, spread[:, j]) for j in range(feats.shape[1])], 1)
    return np.sqrt(np.mean(((feats - m) / s) ** 2, axis=1))


class FloorColour:
    """The floor's look around every point of the image: median and robust spread of the
    chromaticity features of the ``k`` floor-like superpixels nearest to each of a grid of
    anchors (columns ``anchor_px`` apart, rows a quarter of that), interpolated bilinearly.
    Pixel coordinates are those of the superpixels it was fitted to (processing scale)."""

    def __init__(self, ax, ay, med, spread, brightness_weight: float):
        self.ax, self.ay, self.med, self.spread = ax, ay, med, spread
        self.brightness_weight = brightness_weight

    @classmethod
    def fit(cls, mean_rgb, cu, cv, floorish, k: int = 30, row_weight: float = 6.0,
            min_spread: float = 0.5, anchor_px: float = 24.0, brightness_weight: float = 0.5):
        """The model, or None where the floor has too few superpixels (< max(8, k/2))."""
        idx = np.nonzero(floorish)[0]
        if len(idx) < max(8, k // 2) or len(mean_rgb) == 0:
            return None
        k = min(k, len(idx))
        f = chroma_features(mean_rgb)
        ax = np.arange(cu.min(), cu.max() + anchor_px, anchor_px)
        ay = np.arange(cv.min(), cv.max() + anchor_px / 4, anchor_px / 4)
        gx, gy = np.meshgrid(ax, ay)
        tree = cKDTree(np.stack([cu[idx], cv[idx] * row_weight], 1))
        _, nn = tree.query(np.stack([gx.ravel(), gy.ravel() * row_weight], 1), k=k)
        ref = f[idx[nn.reshape(-1, k)]]
        med = np.median(ref, axis=1)
        spread = np.maximum(1.4826 * np.median(np.abs(ref - med[:, None, :]), axis=1), min_spread)
        shape = (len(ay), len(ax), f.shape[1])
        return cls(ax, ay, med.reshape(shape), spread.reshape(shape), brightness_weight)

    def at(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(median, spread) of the floor's features at pixels (u, v): N x 3 each."""
        fx = (np.asarray(u, float) - self.ax[0]) / (self.ax[1] - self.ax[0] if len(self.ax) > 1 else 1.0)
        fy = (np.asarray(v, float) - self.ay[0]) / (self.ay[1] - self.ay[0] if len(self.ay) > 1 else 1.0)
        return _bilinear(self.med, fx, fy), _bilinear(self.spread, fx, fy)

    def novelty(self, feats: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """RMS difference (spread units) of features (N x 3) from the floor at (u, v); the
        brightness difference counts ``brightness_weight`` (seams, grout and shadows are darker
        floor)."""
        m, s = self.at(u, v)
        r = (feats - m) / s
        r[:, 0] *= self.brightness_weight
        return np.sqrt(np.sum(r ** 2, axis=1) / (2.0 + self.brightness_weight ** 2))

    def image_novelty(self, rgb: np.ndarray, box: tuple, scale: float) -> np.ndarray:
        """Per-pixel novelty of ``rgb[y0:y1, x0:x1]`` (full resolution, ``scale`` = processing /
        full) against the floor at the box's centre (a blob's box is small against the model's
        anchors), after a 3x3 mean so a pixel's noise is nearer a superpixel's."""
        import cv2
        x0, y0, x1, y1 = box
        patch = cv2.blur(rgb[y0:y1, x0:x1], (3, 3)).reshape(-1, 3).astype(np.float64)
        m, s = self.at(np.array([((x0 + x1) / 2 + 0.5) * scale - 0.5]),
                       np.array([((y0 + y1) / 2 + 0.5) * scale - 0.5]))
        r = (chroma_features(patch) - m) / s
        r[:, 0] *= self.brightness_weight
        z = np.sqrt(np.sum(r ** 2, axis=1) / (2.0 + self.brightness_weight ** 2))
        return z.reshape(y1 - y0, x1 - x0)

    def difference(self, rgb_a: np.ndarray, rgb_b: np.ndarray, u: float, v: float) -> float:
        """Colour difference of two mean RGBs in the floor's spread units at (u, v)."""
        _, s = self.at(np.array([u]), np.array([v]))
        r = (chroma_features(np.asarray(rgb_a, float).reshape(1, 3))
             - chroma_features(np.asarray(rgb_b, float).reshape(1, 3))) / s
        r[:, 0] *= self.brightness_weight
        return float(np.sqrt(np.sum(r ** 2) / (2.0 + self.brightness_weight ** 2)))


def _bilinear(grid: np.ndarray, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    """grid (rows x cols x C) at fractional (col, row) positions, clamped to the grid."""
    ny, nx = grid.shape[:2]
    fx = np.clip(fx, 0, nx - 1)
    fy = np.clip(fy, 0, ny - 1)
    ix, iy = np.minimum(fx.astype(int), max(nx - 2, 0)), np.minimum(fy.astype(int), max(ny - 2, 0))
    ix1, iy1 = np.minimum(ix + 1, nx - 1), np.minimum(iy + 1, ny - 1)
    tx, ty = (fx - ix)[:, None], (fy - iy)[:, None]
    return (grid[iy, ix] * (1 - tx) * (1 - ty) + grid[iy, ix1] * tx * (1 - ty)
            + grid[iy1, ix] * (1 - tx) * ty + grid[iy1, ix1] * tx * ty)
