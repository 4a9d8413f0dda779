"""Associate floor detections over frames by their ground position, so one object keeps one id."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .objects import FloorDetection


@dataclass
class Track:
    id: int
    xy: np.ndarray            # fused position (odom/map frame), m
    cov: np.ndarray           # 2 x 2, m^2
    hits: int = 1
    misses: int = 0
    last: FloorDetection | None = field(default=None, repr=False)


class GroundTracker:
    """Nearest-neighbour association in the world frame with a range-dependent gate.

    Objects on the floor do not move, so a track is a static position fused by inverse-covariance
    weighting (a Kalman update without motion).  A track is published after ``min_hits`` frames
    and dropped after ``max_misses`` frames in a row without a match.
    """

    def __init__(self, gate_m: float = 0.35, gate_fraction: float = 0.08, min_hits: int = 2,
                 max_misses: int = 10):
        self.gate_m, self.gate_fraction = gate_m, gate_fraction
        self.min_hits, self.max_misses = min_hits, max_misses
        self.tracks: list[Track] = []
        self._next = 1

    def update(self, dets: list[FloorDetection]) -> list[FloorDetection]:
        """Give each located detection a track id; returns the detections of confirmed tracks."""
        located = [d for d in dets if d.world_xy is not None]
        pairs = []
        for i, d in enumerate(located):
            gate = self.gate_m + self.gate_fraction * (d.distance_m or 0.0)
            for j, t in enumerate(self.tracks):
                dist = float(np.linalg.norm(d.world_xy - t.xy))
                if dist <= gate:
                    pairs.append((dist, i, j))
        pairs.sort()
        used_d, used_t = set(), set()
        for _dist, i, j in pairs:
            if i in used_d or j in used_t:
                continue
            used_d.add(i)
            used_t.add(j)
            t, d = self.tracks[j], located[i]
            P, R = t.cov, d.world_cov if d.world_cov is not None else np.eye(2) * 0.04
            K = P @ np.linalg.inv(P + R)
            t.xy = t.xy + K @ (d.world_xy - t.xy)
            t.cov = (np.eye(2) - K) @ P
            t.hits += 1
            t.misses = 0
            t.last = d
            d.track_id = t.id
        for j, t in enumerate(self.tracks):
            if j not in used_t:
                t.misses += 1
        for i, d in enumerate(located):
            if i not in used_d:
                cov = d.world_cov if d.world_cov is not None else np.eye(2) * 0.04
                t = Track(self._next, d.world_xy.copy(), cov.copy(), last=d)
                self._next += 1
                d.track_id = t.id
                self.tracks.append(t)
        self.tracks = [t for t in self.tracks if t.misses <= self.max_misses]
        confirmed = {t.id for t in self.tracks if t.hits >= self.min_hits}
        return [d for d in located if d.track_id in confirmed]
