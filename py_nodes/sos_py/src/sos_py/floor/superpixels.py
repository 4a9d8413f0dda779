"""Superpixels (cv2.ximgproc SLIC / SLICO / SEEDS / LSC, or a plain grid) and their adjacency graph."""
from __future__ import annotations

import cv2
import numpy as np

METHODS = ("slic", "slico", "seeds", "lsc", "grid")


def superpixels(rgb: np.ndarray, method: str = "slic", region_size: int = 10, iterations: int = 3,
                ruler: float = 10.0) -> np.ndarray:
    """Label image (int32, 0..n-1, contiguous) of an RGB uint8 image."""
    h, w = rgb.shape[:2]
    if method == "grid":
        rows = np.arange(h) // region_size
        cols = np.arange(w) // region_size
        labels = rows[:, None] * ((w + region_size - 1) // region_size) + cols[None, :]
        return relabel(labels.astype(np.int32))
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2Lab)
    if method in ("slic", "slico"):
        algo = cv2.ximgproc.SLIC if method == "slic" else cv2.ximgproc.SLICO
        sp = cv2.ximgproc.createSuperpixelSLIC(lab, algo, int(region_size), float(ruler))
        sp.iterate(int(iterations))
    elif method == "seeds":
        n = max(4, (h * w) // (region_size * region_size))
        sp = cv2.ximgproc.createSuperpixelSEEDS(w, h, 3, n, 4, 2, 5, False)
        sp.iterate(lab, int(iterations))
    elif method == "lsc":
        sp = cv2.ximgproc.createSuperpixelLSC(lab, int(region_size))
        sp.iterate(int(iterations))
    else:
        raise ValueError(f"unknown superpixel method '{method}' (one of {', '.join(METHODS)})")
    return relabel(sp.getLabels().astype(np.int32))


def relabel(labels: np.ndarray) -> np.ndarray:
    """Make labels contiguous 0..n-1 (SLIC leaves gaps after its connectivity step)."""
    _, inv = np.unique(labels, return_inverse=True)
    return inv.reshape(labels.shape).astype(np.int32)


def adjacency(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (M x 2, i < j) of 4-connected neighbouring superpixels and their shared boundary length (px)."""
    a = np.concatenate([labels[:, :-1].ravel(), labels[:-1, :].ravel()])
    b = np.concatenate([labels[:, 1:].ravel(), labels[1:, :].ravel()])
    diff = a != b
    a, b = a[diff], b[diff]
    lo, hi = np.minimum(a, b).astype(np.int64), np.maximum(a, b).astype(np.int64)
    n = int(labels.max()) + 1
    key, counts = np.unique(lo * n + hi, return_counts=True)
    pairs = np.stack([key // n, key % n], axis=1)
    return pairs, counts.astype(np.float64)
