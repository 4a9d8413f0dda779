"""Scoring detections against an object-id mask: recall, false positives, pixel IoU, localisation."""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class ObjectScore:
    obj_id: int
    detected: bool
    iou: float
    loc_error_m: float | None     # |estimated - true| ground position, when localised


@dataclass
class FrameScore:
    objects: list[ObjectScore]
    false_positives: int
    pixel_iou: float


def score_frame(blob_masks: list[tuple[tuple[int, int, int, int], np.ndarray]],
                blob_xy: list[np.ndarray | None], ids: np.ndarray, truth_xy: dict[int, np.ndarray],
                min_cover: float = 0.25, dilate_px: int = 2) -> FrameScore:
    """Match blobs to the objects of ``ids`` (0 = not an object) that are listed in ``truth_xy``.

    An object is found when one blob covers ``min_cover`` of its visible pixels; a blob that does
    not touch any object's mask (grown by ``dilate_px``: superpixel edges are not pixel-exact) is a
    false positive.  Blobs on objects not in ``truth_xy`` (e.g. furniture) are neither.
    """
    h, w = ids.shape
    full = np.zeros((h, w), bool)
    blob_full = []
    for (x0, y0, x1, y1), m in blob_masks:
        b = np.zeros((h, w), bool)
        b[y0:y1, x0:x1] = m
        blob_full.append(b)
        full |= b
    k = np.ones((2 * dilate_px + 1, 2 * dilate_px + 1), np.uint8)
    any_obj = cv2.dilate((ids > 0).astype(np.uint8), k) > 0
    fps = sum(1 for b in blob_full if not (b & any_obj).any())
    scores = []
    truth_mask = np.zeros((h, w), bool)
    for oid, xy in truth_xy.items():
        m = ids == oid
        area = int(m.sum())
        if area == 0:
            continue
        truth_mask |= m
        best, best_i = 0.0, -1
        for i, b in enumerate(blob_full):
            cover = float((b & m).sum()) / area
            if cover > best:
                best, best_i = cover, i
        found = best >= min_cover
        iou = 0.0
        err = None
        if found:
            b = blob_full[best_i]
            iou = float((b & m).sum()) / float((b | m).sum())
            if blob_xy[best_i] is not None and xy is not None:
                err = float(np.linalg.norm(np.asarray(blob_xy[best_i])[:2] - np.asarray(xy)[:2]))
        scores.append(ObjectScore(int(oid), found, iou, err))
    union = (full | truth_mask).sum()
    piou = float((full & truth_mask).sum()) / float(union) if union else 1.0
    return FrameScore(scores, fps, piou)
