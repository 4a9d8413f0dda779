"""Tiny synthetic objects on a dark background, for tests and the bench (no data set needed).

Object k has a shape (box, ellipse or triangle), a main colour and a second-colour band; turning
it by ``yaw`` changes its width and moves the band across it, so pose is observable.
"""
from __future__ import annotations

import colorsys

import cv2
import numpy as np

from .train import Sample


def synthetic_image(k: int, yaw_deg: float, size: int = 64, background: int = 25) -> np.ndarray:
    """RGB uint8 image of synthetic object ``k`` at ``yaw_deg`` on a dark background."""
    img = np.full((size, size, 3), background, np.uint8)
    # evenly spread hues, three shapes, two band colours: 50 objects all differ
    h = (k * 0.618034) % 1.0
    main = tuple(int(255 * c) for c in colorsys.hsv_to_rgb(h, 0.75, 0.9))
    band = tuple(int(255 * c) for c in colorsys.hsv_to_rgb((h + 0.5) % 1.0, 0.6, 0.95 if k % 2 else 0.5))
    th = np.radians(yaw_deg)
    cx, cy = size // 2, size // 2
    hw = int(size * (0.18 + 0.16 * abs(np.cos(th)) + 0.04 * (k % 4)))
    hh = int(size * (0.18 + 0.05 * ((k // 3) % 4)))
    shape = np.zeros((size, size), np.uint8)
    kind = k % 3
    if kind == 0:
        cv2.rectangle(shape, (cx - hw, cy - hh), (cx + hw, cy + hh), 255, -1)
    elif kind == 1:
        cv2.ellipse(shape, (cx, cy), (hw, hh), 0, 0, 360, 255, -1)
    else:
        pts = np.array([[cx - hw, cy + hh], [cx + hw, cy + hh], [cx + int(hw * np.sin(th)), cy - hh]])
        cv2.fillPoly(shape, [pts.astype(np.int32)], 255)
    img[shape > 0] = main
    # the band slides with sin(yaw) and is only on the front half (cos > 0): no two yaws alike
    bx = int(cx + 0.7 * hw * np.sin(th))
    bw = max(2, int(hw * 0.35 * (0.3 + max(0.0, np.cos(th)))))
    band_mask = np.zeros_like(shape)
    cv2.rectangle(band_mask, (bx - bw, 0), (bx + bw, size), 255, -1)
    img[(shape > 0) & (band_mask > 0)] = band
    return img


def synthetic_samples(n_objects: int = 6, n_yaws: int = 18, seed: int = 0, size: int = 64) -> list[Sample]:
    """Training samples of objects ``synthN`` (N = 1..n_objects) at n_yaws equally spaced yaws."""
    del seed  # the images are deterministic; the argument keeps call sites explicit
    out = []
    for k in range(1, n_objects + 1):
        for t in range(n_yaws):
            yaw = 360.0 * t / n_yaws
            out.append(Sample(f"synth{k}", yaw, synthetic_image(k, yaw, size)))
    return out
