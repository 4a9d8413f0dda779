"""Belief over views: existential probability and pose of each tracked blob (001 III-C, 000 3.6).

For a blob o_v and a query o_q, E is binary ("o_v is o_q"). Each view I_k gives P(E | I_k), the
GMM score of the blob (``model.FarModel.scores``). With the views independent given E (the
papers' Bayes net), eq. 4 of 001 is

    P(E | I_1..I_n) = eta * prod_k P(E | I_k),

eta normalizing over E in {0, 1}, i.e. the log-odds of the views add up. Scores are clipped to
[p_clip, 1 - p_clip] first, so one view can never rule an object in or out for good.

The pose belief is the same product over the dictionary orientations of the object, in the map
frame: a view's pose likelihood is relative to the camera's line of sight, so it is turned by the
bearing of that line before it is multiplied in. A blob whose EP is below ``ep_threshold`` for
every query leaves the candidate set (S_q^v is empty).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .model import UnknownQueryError


@dataclass
class QueryState:
    log_odds: float = 0.0
    yaw_bins_deg: np.ndarray | None = None
    yaw_log_belief: np.ndarray | None = None

    @property
    def ep(self) -> float:
        return float(1.0 / (1.0 + np.exp(-np.clip(self.log_odds, -700, 700))))

    @property
    def yaw_belief(self) -> np.ndarray | None:
        if self.yaw_log_belief is None:
            return None
        b = np.exp(self.yaw_log_belief - self.yaw_log_belief.max())
        return b / b.sum()

    @property
    def yaw_deg(self) -> float | None:
        if self.yaw_log_belief is None:
            return None
        return float(self.yaw_bins_deg[int(np.argmax(self.yaw_log_belief))])


@dataclass
class BlobBelief:
    blob_id: int
    queries: dict[str, QueryState]
    n_views: int = 0
    last_reason: str = ""            # why the last view did not update the belief ("" if it did)
    eps_history: list = field(default_factory=list)

    def ep(self, query: str) -> float:
        return self.queries[query].ep


@dataclass
class UpdateResult:
    updated: bool
    reason: str = ""


class FarBelief:
    """Existential-probability and pose beliefs of every tracked blob for a fixed set of queries.

    ``ep_threshold`` (0.45 in 001 III-A) decides membership of S_q^v; ``p_clip`` bounds each
    view's score away from 0 and 1 (0.03: one view moves the log-odds by at most 3.5; a view
    is an outlier - a partial mask, two objects in one blob - now and then, and the views of
    one blob are not independent).
    """

    def __init__(self, queries, known_objects=None, ep_threshold: float = 0.45, p_clip: float = 0.03,
                 yaw_floor: float = 1e-3):
        queries = list(queries)
        if not queries:
            raise ValueError("no queries: name at least one object to search for")
        if known_objects is not None:
            known = list(known_objects)
            bad = [q for q in queries if q not in known]
            if bad:
                raise UnknownQueryError(f"unknown quer{'y' if len(bad) == 1 else 'ies'} "
                                        f"{', '.join(map(repr, bad))}; known objects: {', '.join(known)}")
        if not 0.0 < ep_threshold < 1.0:
            raise ValueError(f"ep_threshold must be in (0, 1), got {ep_threshold}")
        self.queries = queries
        self.ep_threshold = ep_threshold
        self.p_clip = p_clip
        self.yaw_floor = yaw_floor
        self.blobs: dict[int, BlobBelief] = {}

    def blob(self, blob_id: int) -> BlobBelief:
        if blob_id not in self.blobs:
            self.blobs[blob_id] = BlobBelief(blob_id, {q: QueryState() for q in self.queries})
        return self.blobs[blob_id]

    def update(self, blob_id: int, scores, yaw_likelihoods=None, view_bearing_deg: float = 0.0,
               yaw_bins_deg=None) -> UpdateResult:
        """Fuse one view. ``scores``: P(E_q | I) per query (sequence in query order or dict).

        ``yaw_likelihoods``: per query, a likelihood over ``yaw_bins_deg[q]`` relative to the line
        of sight; ``view_bearing_deg`` turns it into the map frame. Invalid input leaves the belief
        unchanged and says why.
        """
        b = self.blob(blob_id)
        p = self._score_vector(scores)
        if p is None or not np.all(np.isfinite(p)):
            b.last_reason = "scores are missing or not finite"
            return UpdateResult(False, b.last_reason)
        if np.any((p < 0) | (p > 1)):
            b.last_reason = "scores outside [0, 1]"
            return UpdateResult(False, b.last_reason)
        pc = np.clip(p, self.p_clip, 1.0 - self.p_clip)
        for q, pq in zip(self.queries, pc):
            b.queries[q].log_odds += float(np.log(pq) - np.log1p(-pq))
        if yaw_likelihoods is not None:
            for q in self.queries:
                lik = yaw_likelihoods.get(q) if isinstance(yaw_likelihoods, dict) else None
                bins = (yaw_bins_deg or {}).get(q) if isinstance(yaw_bins_deg, dict) else yaw_bins_deg
                if lik is None or bins is None:
                    continue
                self._update_yaw(b.queries[q], np.asarray(bins, float), np.asarray(lik, float),
                                 view_bearing_deg)
        b.n_views += 1
        b.last_reason = ""
        b.eps_history.append([b.queries[q].ep for q in self.queries])
        return UpdateResult(True)

    def reject(self, blob_id: int, reason: str) -> UpdateResult:
        """Record a view that gave no usable evidence (bad mask, NaN features, ...)."""
        b = self.blob(blob_id)
        b.last_reason = reason
        return UpdateResult(False, reason)

    def _score_vector(self, scores):
        if scores is None:
            return None
        if isinstance(scores, dict):
            missing = [q for q in self.queries if q not in scores]
            if missing:
                return None
            return np.array([scores[q] for q in self.queries], float)
        p = np.asarray(scores, float).ravel()
        return p if len(p) == len(self.queries) else None

    def _update_yaw(self, st: QueryState, bins, lik, bearing):
        if len(bins) != len(lik) or len(bins) == 0 or not np.all(np.isfinite(lik)) or lik.sum() <= 0:
            return
        lik = lik / lik.sum()
        if st.yaw_bins_deg is None:
            st.yaw_bins_deg = bins % 360.0
            st.yaw_log_belief = np.zeros(len(bins))
        # map-frame yaw of bin i is bins[i] + bearing: sample the view's likelihood there
        rel = (st.yaw_bins_deg - bearing) % 360.0
        shifted = _circular_interp(rel, bins % 360.0, lik)
        # floor: a view that misses the true bin must not zero it for good
        st.yaw_log_belief = st.yaw_log_belief + np.log(shifted + self.yaw_floor / len(bins))
        st.yaw_log_belief -= st.yaw_log_belief.max()

    # -----------------------------------------------------------------------------------------
    def eps(self, blob_id: int) -> dict[str, float]:
        b = self.blob(blob_id)
        return {q: b.queries[q].ep for q in self.queries}

    def similar_queries(self, blob_id: int) -> list[str]:
        """S_q^v: the queries this blob may be (EP at or above the threshold)."""
        if blob_id not in self.blobs:
            return list(self.queries)        # never seen well: nothing ruled out yet
        return [q for q, e in self.eps(blob_id).items() if e >= self.ep_threshold]

    def is_candidate(self, blob_id: int) -> bool:
        return bool(self.similar_queries(blob_id))

    def candidates(self) -> list[int]:
        return [i for i in self.blobs if self.is_candidate(i)]

    def forget(self, blob_id: int) -> None:
        self.blobs.pop(blob_id, None)


def fuse_eps(score_rows: np.ndarray, p_clip: float = 0.03) -> np.ndarray:
    """EP after the views in ``score_rows`` (n_views, n_queries): eq. 4 of 001, vectorized."""
    p = np.clip(np.asarray(score_rows, float), p_clip, 1.0 - p_clip)
    lo = (np.log(p) - np.log1p(-p)).sum(axis=0)
    return 1.0 / (1.0 + np.exp(-lo))


def _circular_interp(x, xp, fp):
    order = np.argsort(xp)
    xp, fp = xp[order], fp[order]
    xp_ext = np.concatenate([xp[-1:] - 360.0, xp, xp[:1] + 360.0])
    fp_ext = np.concatenate([fp[-1:], fp, fp[:1]])
    return np.interp(x, xp_ext, fp_ext)
