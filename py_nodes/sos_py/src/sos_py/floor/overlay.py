"""Overlay image for rviz and ./sos segment: superpixel edges, non-floor tint, blobs with labels."""
from __future__ import annotations

import cv2
import numpy as np

from .segmenter import SegmentationResult


def draw_overlay(rgb: np.ndarray, res: SegmentationResult, show_superpixels: bool = True) -> np.ndarray:
    """RGB uint8 image: frame 2 with the segmentation drawn on it."""
    out = rgb.copy() if rgb.ndim == 3 else cv2.cvtColor(rgb, cv2.COLOR_GRAY2RGB)
    h, w = out.shape[:2]
    if res.labels is not None and show_superpixels:
        lab = res.labels
        if lab.shape != (h, w):
            lab = cv2.resize(lab.astype(np.float32), (w, h), interpolation=cv2.INTER_NEAREST).astype(np.int32)
        edge = np.zeros((h, w), bool)
        edge[:, 1:] |= lab[:, 1:] != lab[:, :-1]
        edge[1:, :] |= lab[1:, :] != lab[:-1, :]
        edge &= lab >= 0
        out[edge] = (0.6 * out[edge] + 0.4 * np.array([255, 255, 255])).astype(np.uint8)
    if res.object_mask is not None:
        m = res.object_mask
        out[m] = (0.5 * out[m] + 0.5 * np.array([255, 0, 255])).astype(np.uint8)
    for k, o in enumerate(res.objects):
        x0, y0, x1, y1 = o.bbox
        cv2.rectangle(out, (x0 - 2, y0 - 2), (x1 + 1, y1 + 1), (0, 255, 0), 1)
        if len(o.contour):
            cv2.polylines(out, [o.contour.reshape(-1, 1, 2).astype(np.int32)], True, (255, 255, 0), 1)
        name = f"#{o.track_id}" if o.track_id is not None else f"{k}"
        if o.distance_m is not None:
            name += f" {o.distance_m:.1f}m"
        cv2.putText(out, name, (x0, max(10, y0 - 4)), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 255, 0), 1,
                    cv2.LINE_AA)
    text = res.diagnostic or f"{len(res.objects)} objects, {res.ms:.0f} ms, H: {res.H_source}"
    cv2.putText(out, text[:90], (5, h - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 0), 1, cv2.LINE_AA)
    return out
