"""Far perception from ground truth, to measure what a mission's path owes to far perception.

``true_blobs``: every object a frame shows (at least ``min_px`` pixels, within range) becomes a
blob at its true place, one track per object however near another it lies; the far GMMs still
guess it from its own pixels. ``true_ids``: the same, and each blob's EP is its identity. Near
recognition, mapping, planning and exploration stay as they are. Evaluation only, like the
oracle: it reads the simulator's segmentation and object poses.
"""
from __future__ import annotations

import math

import numpy as np

from sos_py.floor.tracker import BlobTracker
from sos_py.sim.kinematics import pose_matrix

PERCEPTIONS = ("camera", "true_blobs", "true_ids")


class TruePerception:
    def __init__(self, world, mode: str, queries, max_range_m: float, depth_max_m: float, min_px: int = 6):
        if mode not in PERCEPTIONS[1:]:
            raise ValueError(f"ground-truth perception {mode!r}: one of {', '.join(PERCEPTIONS[1:])}")
        self.w, self.mode, self.queries = world, mode, list(queries)
        self.max_range, self.depth_max, self.min_px = max_range_m, depth_max_m, min_px
        self.tracker = BlobTracker()
        self.track_of: dict[int, int] = {}     # object id -> track id
        self.class_of: dict[int, str] = {}     # track id -> class
        self.world_xy: dict[int, tuple] = {}   # track id -> true world position

    def detect(self, frame, pose, t: float) -> list:
        """The objects ``frame`` (taken at odom ``pose``) shows: [(track, rgb crop, mask crop)]."""
        T_odom_world = pose_matrix(*pose) @ np.linalg.inv(pose_matrix(*self.w.robot_pose()))
        out = []
        for o in self.w.object_truth():
            mask = frame.seg == o.id
            if int(mask.sum()) < self.min_px:
                continue
            x, y = (T_odom_world @ np.array([o.x, o.y, 0.0, 1.0]))[:2]
            dist = math.hypot(x - pose[0], y - pose[1])
            if dist > self.max_range:
                continue
            z = frame.depth[mask]      # C_s counted as the segmenter counts it
            n_depth = int((np.isfinite(z) & (z > 0.1) & (z < self.depth_max)).sum())
            tr = self._track(o, (x, y), n_depth, dist, t)
            self.world_xy[tr.id] = (o.x, o.y)
            vs, us = np.nonzero(mask)
            y0, y1, x0, x1 = vs.min(), vs.max() + 1, us.min(), us.max() + 1
            out.append((tr, (x0, y0, x1, y1), mask[y0:y1, x0:x1]))
        return out

    def _track(self, o, xy, n_depth, dist, t):
        tid = self.track_of.get(o.id)
        if tid is None:                        # one track per object, however near another
            tr = self.tracker.add(xy, 1e-4, n_depth, dist, t)
            self.track_of[o.id], self.class_of[tr.id] = tr.id, o.class_name
            return tr
        tr = self.tracker.tracks[tid]
        tr.x, tr.y = float(xy[0]), float(xy[1])
        tr.n_views += 1
        tr.n_depth_points, tr.distance_m, tr.last_seen = n_depth, dist, t
        return tr

    def eps(self, track_id: int) -> dict | None:
        """``true_ids``: the identity as EP; None for ``true_blobs`` (the far guess's)."""
        if self.mode != "true_ids":
            return None
        return {q: (0.99 if self.class_of.get(track_id) == q else 0.01) for q in self.queries}
