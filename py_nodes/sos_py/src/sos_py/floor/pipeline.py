"""Floor detection as the robot runs it: when to take a frame pair, the segmentation, the tracks.

``FloorPipeline.on_frame(t, T_odom_base, frame)`` is called for every camera frame (the
``floor_segmenter`` node) or every control step (the lockstep ports, with ``frame`` a function
that renders on demand). Frames are considered every ``consider_every_m`` of travel or
``turn_rad`` of turn; a considered frame starts a pair once the robot moved ``detect_every_m`` or
turned ``turn_rad`` since the last detection. The pair's second frame is taken ``pair_gap_s``
later if the base moved at least ``min_parallax_m`` (the homography needs translation), else the
pair starts again from there (at most ``max_pair_restarts`` times). Each segmented pair's objects
within ``max_range_m`` join their tracks (``tracker.BlobTracker``); each is reported as a
``Sighting``: the detection and its track right after it joined.

Frames are the camera's raw images; a segmenter made with the camera's distortion
(``FloorSegmenter(..., distortion=D)``) rectifies them, and ``FloorUpdate.frame`` is then the
rectified second frame, the one whose pixels the detections' bbox and mask refer to.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .objects import FloorDetection
from .tracker import BlobTracker


@dataclass(frozen=True)
class PipelineParams:
    consider_every_m: float = 0.3     # m of travel between considered frames
    detect_every_m: float = 0.5       # m of travel between detections
    turn_rad: float = 0.35            # rad of turn that also counts as "moved" for both
    pair_gap_s: float = 0.2           # s between the two frames of a pair
    min_parallax_m: float = 0.02      # m the base must move between them
    max_pair_restarts: int = 30
    max_range_m: float = 6.5          # objects farther than this are not tracked
    default_var_m2: float = 0.05      # position variance of a detection without one
    min_var_m2: float = 1e-4
    tracker_gate_m: float = 0.35
    tracker_gate_sigmas: float = 2.5

    @classmethod
    def from_floor(cls, fp) -> "PipelineParams":
        """From FloorParams' ``pipeline_*`` and ``tracker_*`` values."""
        kw = {f: getattr(fp, "pipeline_" + f) for f in cls.__dataclass_fields__ if hasattr(fp, "pipeline_" + f)}
        kw.update({f: getattr(fp, f) for f in ("tracker_gate_m", "tracker_gate_sigmas") if hasattr(fp, f)})
        return cls(**kw)


@dataclass
class Frame:
    """What the floor detector needs of a camera frame."""
    rgb: np.ndarray                  # H x W x 3 uint8
    depth: np.ndarray | None         # H x W float32 m, NaN = no return (registered to rgb)


@dataclass
class Sighting:
    """One detection of a frame and its track right after it joined (fused position)."""
    detection: FloorDetection
    track_id: int
    x: float
    y: float
    var: float
    n_views: int


@dataclass
class Pair:
    """Two frames of a moving camera, with the base poses (odom) they were taken at."""
    f1: Frame
    T1: np.ndarray
    f2: Frame
    T2: np.ndarray
    t: float                         # s, stamp of the second frame


@dataclass
class FloorUpdate:
    """The result of one segmented pair."""
    t: float
    T_odom_base: np.ndarray          # base pose at the pair's second frame
    frame: Frame                     # the second frame as segmented (rectified with the camera's D):
                                     # crop detections (bbox, mask) from this one
    result: object                   # segmenter.SegmentationResult (every blob, diagnostic, timing)
    sightings: list = field(default_factory=list)


def _moved(a, b) -> tuple[float, float]:
    """Distance and absolute turn between two base poses (4 x 4)."""
    d = float(math.hypot(a[0, 3] - b[0, 3], a[1, 3] - b[1, 3]))
    turn = math.atan2(a[1, 0], a[0, 0]) - math.atan2(b[1, 0], b[0, 0])
    return d, abs(math.remainder(turn, 2 * math.pi))


class FloorPipeline:
    def __init__(self, segmenter, T_base_optical: np.ndarray, params: PipelineParams | None = None,
                 first_id: int = 1):
        self.segmenter = segmenter
        self.T_base_optical = np.asarray(T_base_optical, float)
        self.p = params or PipelineParams()
        self.tracker = BlobTracker(self.p.tracker_gate_m, self.p.tracker_gate_sigmas, first_id)
        self._considered = None      # base pose of the last considered frame
        self._detected = None        # base pose of the last detection
        self._pending = None         # (frame, T_odom_base, t) of a pair's first frame
        self._check_t = None         # when the pending pair is checked next
        self._restarts = 0
        self.n_detections = 0
        self.seg_ms: list[float] = []

    @property
    def pending(self) -> bool:
        """A pair waits for its second frame."""
        return self._pending is not None

    def considers(self, t: float, T_odom_base) -> bool:
        """Whether a frame at this pose would be considered (cheap: no frame needed)."""
        if self._considered is None:
            return True
        d, turn = _moved(T_odom_base, self._considered)
        return d >= self.p.consider_every_m or turn >= self.p.turn_rad

    def on_frame(self, t: float, T_odom_base, frame: Frame | Callable[[], Frame]) -> FloorUpdate | None:
        """One frame (or step); the update when a pair was segmented. ``frame`` may be a
        function that makes the frame: it is called only when the frame is needed, once."""
        pair = self.next_pair(t, T_odom_base, frame)
        return self.segment(pair) if pair is not None else None

    def next_pair(self, t: float, T_odom_base, frame) -> Pair | None:
        """The schedule alone: the pair this frame completes, if any (see the module docstring)."""
        T = np.asarray(T_odom_base, float)
        get = _once(frame)
        out = self._check_pair(t, T, get)
        if self.considers(t, T):
            self._considered = T
            self._maybe_start(t, T, get)
        return out

    def _check_pair(self, t, T, get) -> Pair | None:
        if self._pending is None or t < self._check_t - 1e-6:
            return None
        self._check_t = t + self.p.pair_gap_s
        f1, T1, _ = self._pending
        if _moved(T, T1)[0] < self.p.min_parallax_m:
            # turning on the spot gives no parallax: start the pair again from here and wait
            # (a while) for the base to drive
            self._restarts += 1
            self._pending = (get(), T, t) if self._restarts < self.p.max_pair_restarts else None
            return None
        self._pending = None
        self._detected = T
        return Pair(f1, T1, get(), T, t)

    def _maybe_start(self, t, T, get) -> None:
        if self._detected is not None:
            d, turn = _moved(T, self._detected)
            if d < self.p.detect_every_m and turn < self.p.turn_rad:
                return
        if self._pending is None:
            self._check_t = t + self.p.pair_gap_s
        self._pending = (get(), T, t)
        self._restarts = 0

    def segment(self, pair: Pair) -> FloorUpdate:
        """Segment one pair and track what it found."""
        Tb = self.T_base_optical
        T_c2_c1 = np.linalg.inv(pair.T2 @ Tb) @ (pair.T1 @ Tb)
        res = self.segmenter.segment(pair.f1.rgb, pair.f2.rgb, T_c2_c1, Tb, pair.f2.depth, pair.T2)
        self.seg_ms.append(res.ms)
        self.n_detections += 1
        # the frame the detections' pixels belong to: rectified when the camera has distortion
        frame = Frame(res.rgb2, res.depth2) if res.rgb2 is not None else pair.f2
        up = FloorUpdate(pair.t, pair.T2, frame, res)
        for det in res.objects:
            if det.world_xy is None or det.distance_m is None or det.distance_m > self.p.max_range_m:
                continue
            var = float(np.trace(det.world_cov) / 2) if det.world_cov is not None else self.p.default_var_m2
            tr = self.tracker.update(det.world_xy, max(var, self.p.min_var_m2), det.n_depth_points,
                                     det.distance_m, pair.t)
            det.track_id = tr.id
            up.sightings.append(Sighting(det, tr.id, tr.x, tr.y, tr.var, tr.n_views))
        return up


def _once(frame):
    if not callable(frame):
        return lambda: frame
    box = []

    def get():
        if not box:
            box.append(frame())
        return box[0]
    return get
