"""One track per physical object on the floor: detections joined by their ground position.

Objects on the floor do not move, so a track is a static position fused by inverse-variance
weighting (a Kalman update without motion). A detection joins the nearest track within the
gate ``max(gate_m, gate_sigmas * sqrt(var_track + var_detection))``; several detections of one
frame may join one track (an object split in two blobs). Tracks are never dropped: an object
out of view is still there, and the mission keeps its evidence by track id.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class Track:
    id: int
    x: float                  # fused position (odom/map frame), m
    y: float
    var: float                # m^2, per axis
    n_views: int = 1          # detections joined
    n_depth_points: int = 0   # C_s of the latest detection
    distance_m: float = math.inf   # camera to object at the latest detection
    last_seen: float = 0.0    # s, stamp of the latest detection

    @property
    def sigma_m(self) -> float:
        return math.sqrt(self.var)


class BlobTracker:
    def __init__(self, gate_m: float = 0.35, gate_sigmas: float = 2.5, first_id: int = 1):
        self.tracks: dict[int, Track] = {}
        self.gate_m, self.gate_sigmas = gate_m, gate_sigmas
        self.next_id = int(first_id)

    def add(self, xy, var, n_depth, dist, t) -> Track:
        """A new track (also for callers that know detections are distinct objects)."""
        tr = Track(self.next_id, float(xy[0]), float(xy[1]), float(var), 1, int(n_depth), float(dist), float(t))
        self.tracks[tr.id] = tr
        self.next_id += 1
        return tr

    def update(self, xy, var, n_depth, dist, t) -> Track:
        """Join one detection (position, variance m^2) to its track, or start one."""
        best, bd = None, math.inf
        for tr in self.tracks.values():
            d = math.hypot(tr.x - xy[0], tr.y - xy[1])
            g = max(self.gate_m, self.gate_sigmas * math.sqrt(tr.var + var))
            if d < g and d < bd:
                best, bd = tr, d
        if best is None:
            return self.add(xy, var, n_depth, dist, t)
        k = best.var / (best.var + var)
        best.x += k * (xy[0] - best.x)
        best.y += k * (xy[1] - best.y)
        best.var = best.var * var / (best.var + var)
        best.n_views += 1
        best.n_depth_points = int(n_depth)
        best.distance_m = float(dist)
        best.last_seen = float(t)
        return best
