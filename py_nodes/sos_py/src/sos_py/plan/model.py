"""Inputs of the decision-analysis graph planner (001 III-F, 000 3.7) and their validation.

The executive calls the planner as a library with

* the robot position,
* candidates: a blob id with its existential probability (EP) for every query it may be,
* viewpoints: id, position, and for every object it serves the probability of recognising that
  object as a query from there *given that it is that query* (one number for every query, or
  one per query),
* a path-length function (grid shortest paths, see ``paths.py``) or a precomputed matrix,

and gets a ``Plan`` (``result.py``). The success probability of a chance node is
``P_s(v, o, q) = EP(o is q | failures of o so far, queries found) * p_recognize(v, o, q)``:
with EP = 1 it is the paper's fixed ``P_s`` (eq. 7); with EP < 1 a failure lowers the belief
that o is q by Bayes' rule, so another viewpoint of the same object is worth less after a
failure than before.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence, Union

import numpy as np

from sos_py.common.params import Param, params_dataclass


class PlanInputError(ValueError):
    """Bad planner input (the message says which value and why)."""


@dataclass(frozen=True)
class Candidate:
    """A blob that may be one or more of the queries (an interest object, 001 III-C)."""

    object_id: int
    ep: Mapping[str, float]          # query -> existential probability in [0, 1]


@dataclass(frozen=True)
class Viewpoint:
    """A chance node: where the robot goes to recognise the objects it serves (001 III-D)."""

    id: int
    position: tuple[float, float]    # map frame, m
    # object id -> P(recognised as q | it is q): a number for every query, or {query: number}
    p_recognize: Mapping[int, Union[float, Mapping[str, float]]]


# A path-length function takes points (m, 2) in metres and returns the (m, m) matrix of path
# lengths in metres (inf where there is no path).
PathLengths = Callable[[np.ndarray], np.ndarray]


def _check_prob(value: Any, what: str) -> float:
    try:
        p = float(value)
    except (TypeError, ValueError):
        raise PlanInputError(f"{what} must be a probability, got {value!r}") from None
    if math.isnan(p) or not (0.0 <= p <= 1.0):
        raise PlanInputError(f"{what} = {value!r} is not a probability in [0, 1]")
    return p


# ----------------------------------------------------------------------------- configuration
CONFIG_SPEC = [
    Param("penalty_gain", 3.0, "k: gain on the length of a control that led to a failure "
          "(eq. 10); > 1 so a failed visit costs more than a successful one", 1.0, 100.0),
    Param("penalty_growth", 1.0, "k_i = k * growth^(i-1) for the i-th failure on a path "
          "(1 = the same k for every failure)", 1.0, 10.0),
    Param("horizon", 4, "most chance nodes (visits) along any branch of the plan; leaves at the "
          "horizon get the reward of their path so far (the paper's R3)", 1, 100),
    Param("budget_m", 0.0, "most path length a plan may use (0 = no limit); a branch ends "
          "when no viewpoint is within the budget", 0.0, 1e6, unit="m"),
    Param("min_control_length_m", 0.05, "floor on every control length so a viewpoint at "
          "the robot's position does not give an infinite reward", 1e-3, 10.0, unit="m"),
    Param("exact_node_limit", 20000, "decision nodes the exact branch-and-bound may expand "
          "before it turns anytime (best plan so far + an optimality bound)", 1, 10_000_000),
    Param("time_limit_s", 0.8, "wall time after which the search turns anytime (60 % for the full "
          "horizon, the rest for the bound from shorter horizons)", 0.001, 600.0, unit="s"),
    Param("max_outcomes", 16, "most outcomes of one chance node; a viewpoint serving more "
          "objects keeps the ones it recognises best", 2, 256),
]


@params_dataclass(CONFIG_SPEC, error=PlanInputError, what="planner parameter", frozen=True)
class PlannerConfig:
    """Planner parameters: one field per ``CONFIG_SPEC`` entry (config/plan.yaml is made from it)."""

    def gains(self) -> tuple[float, ...]:
        """k_1, k_2, ... for successive failures; the last one repeats."""
        if self.penalty_growth == 1.0:
            return (self.penalty_gain,)
        return tuple(self.penalty_gain * self.penalty_growth ** i for i in range(self.horizon))


def load_config(path: str | None = None) -> PlannerConfig:
    """``py_nodes/sos_py/config/plan.yaml`` (or ``path``) as a PlannerConfig."""
    from sos_py.common.config import ConfigError, package_config, read_yaml

    if path is None:
        path = str(package_config("plan.yaml"))
    try:
        data = read_yaml(path, "planner parameters")
    except ConfigError as e:
        raise PlanInputError(str(e)) from None
    return PlannerConfig.from_dict(data.get("planner", data))


# ----------------------------------------------------------------------------- validation
@dataclass
class Problem:
    """Validated planner input in index form (what the solvers read).

    Objects are indexed ``0..n_obj-1``, queries ``0..n_q-1``, viewpoints ``0..n-1``; position
    index ``n`` is the robot's start. ``D[a][b]`` is the control length from a to b.
    """

    queries: list[str]
    object_ids: list[int]
    obj_q: list[tuple[int, ...]]          # query indices each object may be
    obj_prior: list[tuple[float, ...]]    # EP aligned with obj_q
    obj_none: list[float]                 # 1 - sum(EP): the object is none of the queries
    vp_ids: list[int]
    vp_xy: np.ndarray                     # (n, 2)
    start_xy: tuple[float, float]
    vp_objs: list[tuple[int, ...]]        # object indices served by each viewpoint
    rate: list[dict[int, tuple[float, ...]]]  # v -> object -> p_recognize aligned with obj_q
    D: list[list[float]]                  # (n+1) x (n+1), index n = start
    config: PlannerConfig
    dropped: list[tuple[int, str]] = field(default_factory=list)   # (viewpoint id, reason)
    notes: list[str] = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.vp_ids)


def build_problem(start: Sequence[float], candidates: Sequence[Candidate],
                  viewpoints: Sequence[Viewpoint],
                  path_lengths: PathLengths | np.ndarray | None = None,
                  config: PlannerConfig | None = None,
                  queries: Sequence[str] | None = None) -> Problem:
    """Check the inputs and put them in index form.

    ``path_lengths`` is a function of points (see ``PathLengths``), or an (n+1, n+1) matrix over
    ``[start, viewpoints...]`` in the given order, or None for straight lines. ``queries`` are the
    queries still to find (default: every query some candidate has EP > 0 for). Viewpoints
    that serve no candidate or have no path from the robot are dropped with a reason.
    Raises PlanInputError on malformed input.
    """
    from .paths import euclidean_lengths

    config = config or PlannerConfig()
    try:
        sx, sy = (float(start[0]), float(start[1]))
    except (TypeError, ValueError, IndexError):
        raise PlanInputError(f"robot position must be (x, y) in metres, got {start!r}") from None
    if not (math.isfinite(sx) and math.isfinite(sy)):
        raise PlanInputError(f"robot position must be finite, got {start!r}")
    notes: list[str] = []
    dropped: list[tuple[int, str]] = []

    # candidates
    cand_by_id: dict[int, dict[str, float]] = {}
    for c in candidates:
        if not isinstance(c, Candidate):
            raise PlanInputError(f"candidates must be plan.Candidate, got {type(c).__name__}")
        oid = int(c.object_id)
        if oid in cand_by_id:
            raise PlanInputError(f"candidate object id {oid} appears twice")
        eps = {str(q): _check_prob(p, f"EP of object {oid} for query '{q}'") for q, p in c.ep.items()}
        cand_by_id[oid] = eps
    if queries is None:
        qset = sorted({q for eps in cand_by_id.values() for q, p in eps.items() if p > 0})
    else:
        qset = [str(q) for q in queries]
        if len(set(qset)) != len(qset):
            raise PlanInputError(f"queries repeat: {qset}")
    qindex = {q: i for i, q in enumerate(qset)}

    object_ids: list[int] = []
    obj_q: list[tuple[int, ...]] = []
    obj_prior: list[tuple[float, ...]] = []
    obj_none: list[float] = []
    oindex: dict[int, int] = {}
    for oid, eps in cand_by_id.items():
        qs = [(qindex[q], p) for q, p in eps.items() if q in qindex and p > 0]
        if not qs:
            continue
        total = sum(p for _, p in qs)
        if total > 1.0 + 1e-9:
            notes.append(f"object {oid}: EPs sum to {total:.3f} > 1; scaled to sum to 1 "
                         f"(an object is at most one query)")
            qs = [(qi, p / total) for qi, p in qs]
            total = 1.0
        qs.sort()
        oindex[oid] = len(object_ids)
        object_ids.append(oid)
        obj_q.append(tuple(qi for qi, _ in qs))
        obj_prior.append(tuple(p for _, p in qs))
        obj_none.append(max(0.0, 1.0 - total))

    # viewpoints
    seen_vp: set[int] = set()
    kept: list[tuple[int, tuple[float, float], dict[int, tuple[float, ...]]]] = []
    for vp in viewpoints:
        if not isinstance(vp, Viewpoint):
            raise PlanInputError(f"viewpoints must be plan.Viewpoint, got {type(vp).__name__}")
        vid = int(vp.id)
        if vid in seen_vp:
            raise PlanInputError(f"viewpoint id {vid} appears twice")
        seen_vp.add(vid)
        try:
            x, y = float(vp.position[0]), float(vp.position[1])
        except (TypeError, ValueError, IndexError):
            raise PlanInputError(f"viewpoint {vid}: position must be (x, y), got {vp.position!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PlanInputError(f"viewpoint {vid}: position must be finite, got {vp.position!r}")
        rates: dict[int, tuple[float, ...]] = {}
        for oid, pr in vp.p_recognize.items():
            oid = int(oid)
            what = f"viewpoint {vid}: p_recognize of object {oid}"
            if isinstance(pr, Mapping):
                per = {str(q): _check_prob(p, f"{what} for query '{q}'") for q, p in pr.items()}
            else:
                p = _check_prob(pr, what)
                per = None
            if oid not in cand_by_id:
                raise PlanInputError(f"viewpoint {vid} serves object {oid}, which is not a candidate")
            if oid not in oindex:
                continue
            j = oindex[oid]
            vals = tuple((per.get(qset[qi], 0.0) if per is not None else p) for qi in obj_q[j])
            if any(r > 0 for r in vals):
                rates[j] = vals
        if not rates:
            dropped.append((vid, "serves no candidate it can recognise (EP or p_recognize is 0)"))
            continue
        if len(rates) > 1:
            rates = _cap_outcomes(vid, rates, obj_q, config.max_outcomes, notes)
        kept.append((vid, (x, y), rates))

    # path lengths over [start, viewpoints...]
    pts = np.array([(sx, sy)] + [p for _, p, _ in kept], dtype=float).reshape(-1, 2)
    if path_lengths is None:
        M = euclidean_lengths(pts)
    elif callable(path_lengths):
        try:
            M = np.asarray(path_lengths(pts), dtype=float)
        except PlanInputError:
            raise
        except (ValueError, TypeError) as e:
            raise PlanInputError(f"path-length function failed: {e}") from None
        if M.shape != (len(pts), len(pts)):
            raise PlanInputError(f"path-length function returned shape {M.shape}, "
                                 f"expected {(len(pts), len(pts))}")
    else:
        full = np.asarray(path_lengths, dtype=float)
        nall = len(viewpoints) + 1
        if full.shape != (nall, nall):
            raise PlanInputError(f"path-length matrix has shape {full.shape}, expected "
                                 f"{(nall, nall)} over [start] + viewpoints in input order")
        order = {int(vp.id): i + 1 for i, vp in enumerate(viewpoints)}
        idx = [0] + [order[vid] for vid, _, _ in kept]
        M = full[np.ix_(idx, idx)]
    if np.isnan(M).any():
        raise PlanInputError("path lengths contain NaN")
    if (M < 0).any():
        raise PlanInputError("path lengths must be >= 0")
    # index form: viewpoints 0..n-1, start n
    final = []
    for i, item in enumerate(kept):
        if not math.isfinite(M[0, i + 1]):
            dropped.append((item[0], "unreachable: no path from the robot on the occupancy grid"))
        else:
            final.append(i)
    n = len(final)
    order_idx = [i + 1 for i in final] + [0]
    Mi = np.array(M[np.ix_(order_idx, order_idx)], dtype=float)
    # metric closure: the robot may drive via another point, and the bounds of the exact
    # search rely on the triangle inequality
    before = Mi.copy()
    for k in range(n + 1):
        np.minimum(Mi, Mi[:, k:k + 1] + Mi[k:k + 1, :], out=Mi)
    fin = np.isfinite(before)
    if (before[fin] - Mi[fin] > 1e-9 * (1.0 + before[fin])).any():
        notes.append("path lengths were shortened to obey the triangle inequality (via other points)")
    lo = config.min_control_length_m
    D = [[(max(float(Mi[a, b]), lo) if a != b else 0.0) for b in range(n + 1)] for a in range(n + 1)]
    return Problem(
        queries=list(qset), object_ids=object_ids, obj_q=obj_q, obj_prior=obj_prior,
        obj_none=obj_none, vp_ids=[kept[i][0] for i in final],
        vp_xy=np.array([kept[i][1] for i in final], dtype=float).reshape(-1, 2),
        start_xy=(sx, sy), vp_objs=[tuple(sorted(kept[i][2])) for i in final],
        rate=[kept[i][2] for i in final], D=D, config=config, dropped=dropped, notes=notes)


def _cap_outcomes(vid: int, rates: dict[int, tuple[float, ...]], obj_q, max_outcomes: int,
                  notes: list[str]) -> dict[int, tuple[float, ...]]:
    """Keep the served objects best recognised from vid while the outcome count fits."""
    order = sorted(rates, key=lambda j: -max(rates[j]))
    out: dict[int, tuple[float, ...]] = {}
    count = 1
    for j in order:
        k = 1 + sum(1 for r in rates[j] if r > 0)
        if count * k > max_outcomes:
            notes.append(f"viewpoint {vid}: object index {j} left out of its chance node "
                         f"(more than {max_outcomes} outcomes)")
            continue
        count *= k
        out[j] = rates[j]
    return out
