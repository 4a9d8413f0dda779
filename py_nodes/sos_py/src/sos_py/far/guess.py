"""The far guess for a stream of tracked blobs: score, pose, fuse (ROS-free core of ``far_guess``).

``FarGuesser.observe(blob)`` takes one view of one tracked blob (its pixels and mask, or a
descriptor the floor segmenter already computed), scores it against every query, estimates its
pose with respect to each query it may be, and fuses both into the blob's belief. A view that
cannot be described (mask < 20 px, empty or open contour, NaN features, a descriptor of another
type) changes nothing and says why.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import features as F
from .belief import FarBelief
from .model import FarModel
from .pose import PoseEstimator


@dataclass
class Blob:
    id: int
    rgb: np.ndarray | None = None              # bbox crop, RGB uint8
    mask: np.ndarray | None = None             # same size, nonzero = object
    contour: np.ndarray | None = None          # Nx2 px in the crop, optional
    features: np.ndarray | None = None         # precomputed descriptor, optional
    feature_type: str = ""
    bearing_deg: float | None = 0.0            # map-frame direction of the camera-to-blob ray; None:
                                               # unknown (no pose belief from this view, EP only)


@dataclass
class Observation:
    updated: bool
    reason: str = ""
    scores: dict = field(default_factory=dict)     # P(E_q | this view)
    eps: dict = field(default_factory=dict)        # P(E_q | all views so far)
    yaw_deg: dict = field(default_factory=dict)    # per query, this view, map frame


@dataclass
class FarSummary:
    """A blob's fused far belief, as the far_guess node publishes it (ExistenceBelief)."""
    n_views: int
    eps: dict = field(default_factory=dict)            # query -> EP
    yaw: dict = field(default_factory=dict)            # query -> most likely map-frame yaw, rad
    yaw_bins: dict = field(default_factory=dict)       # query -> the model's orientations, rad
    yaw_belief: dict = field(default_factory=dict)     # query -> belief over them


class FarGuesser:
    """Far-guess state for one mission: a model, the queries, and every tracked blob's belief.

    ``pose_min_score``: the pose is estimated only for queries whose score in this view reaches
    it (pose w.r.t. an object the blob is clearly not is meaningless, and costs time).
    """

    def __init__(self, model: FarModel, queries, ep_threshold: float = 0.45, p_clip: float = 0.03,
                 use_chamfer: bool = True, pose_min_score: float = 0.05):
        self.model = model
        self.queries = list(queries)
        self.query_index = model.object_index(self.queries)        # unknown names fail here
        self.belief = FarBelief(self.queries, model.objects, ep_threshold, p_clip)
        self.pose = PoseEstimator(model, use_chamfer=use_chamfer)
        self.pose_min_score = pose_min_score
        self.yaw_bins = {q: np.unique(model.train_yaw[model.train_object == j]).astype(float)
                         for q, j in zip(self.queries, self.query_index)}

    def describe(self, blob: Blob) -> np.ndarray:
        """The blob's descriptor; raises FeatureError with the reason if there is none."""
        if blob.features is not None and len(blob.features) and blob.feature_type == self.model.descriptor:
            f = np.asarray(blob.features, float)
            if not np.all(np.isfinite(f)):
                raise F.FeatureError(f"{blob.feature_type} features have NaN/inf values")
            return f
        if blob.rgb is None or blob.mask is None:
            have = f" (got '{blob.feature_type}' features)" if blob.feature_type else ""
            raise F.FeatureError(f"no image crop and no '{self.model.descriptor}' features{have}")
        return F.describe(blob.rgb, blob.mask, self.model.descriptor, blob.contour)

    def observe(self, blob: Blob) -> Observation:
        try:
            f = self.describe(blob)
            z = self.model.project(f)
        except (F.FeatureError, ValueError) as e:
            r = self.belief.reject(blob.id, str(e))
            return Observation(False, r.reason, eps=self.belief.eps(blob.id))
        post = self.model.posterior(self.model.log_likelihood(z))
        scores = self.model.existence(post)[0, self.query_index]
        yaw_lik, yaw_now = {}, {}
        if blob.rgb is not None and blob.mask is not None and blob.bearing_deg is not None:
            for q, j, s in zip(self.queries, self.query_index, scores):
                if s >= self.pose_min_score:
                    est = self.pose.estimate(z, int(j), blob.rgb, blob.mask)
                    yaw_lik[q] = np.interp(self.yaw_bins[q], est.yaws_deg, est.likelihood)
                    yaw_now[q] = float((est.yaw_deg + blob.bearing_deg) % 360.0)
        res = self.belief.update(blob.id, scores, yaw_lik or None, blob.bearing_deg or 0.0, self.yaw_bins)
        return Observation(res.updated, res.reason, dict(zip(self.queries, map(float, scores))),
                           self.belief.eps(blob.id), yaw_now)

    def observe_crop(self, track_id: int, rgb: np.ndarray, bbox, mask: np.ndarray, blob_xy,
                     base_xy) -> Observation:
        """One view of a tracked blob from a full image: its ``bbox`` (x0, y0, x1, y1) crop and
        mask, the view's bearing from the base position ``base_xy`` to the track's fused
        position ``blob_xy`` (both in the map frame; ``base_xy`` None: the EP alone, no pose). What
        the node and the lockstep ports call."""
        x0, y0, x1, y1 = (int(v) for v in bbox)
        bearing = (math.degrees(math.atan2(blob_xy[1] - base_xy[1], blob_xy[0] - base_xy[0]))
                   if base_xy is not None else None)
        return self.observe(Blob(int(track_id), np.ascontiguousarray(rgb[y0:y1, x0:x1]),
                                 np.asarray(mask).astype(np.uint8), None, bearing_deg=bearing))

    def summary(self, blob_id: int) -> FarSummary | None:
        """What the mission needs of a blob's far belief; None before any view described it."""
        bb = self.belief.blobs.get(blob_id)
        if bb is None or bb.n_views == 0:
            return None
        out = FarSummary(bb.n_views)
        for q, st in bb.queries.items():
            out.eps[q] = st.ep
            if st.yaw_log_belief is not None:
                out.yaw[q] = math.radians(st.yaw_deg)
                out.yaw_bins[q] = np.radians(np.asarray(st.yaw_bins_deg, float))
                out.yaw_belief[q] = np.asarray(st.yaw_belief, float)
        return out

    def similar_queries(self, blob_id: int) -> list[str]:
        """S_q^v of the papers: the queries the blob may be."""
        return self.belief.similar_queries(blob_id)

    def candidates(self) -> list[int]:
        return self.belief.candidates()
