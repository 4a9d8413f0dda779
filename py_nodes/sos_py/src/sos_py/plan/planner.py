"""The planner as a library: inputs in, a Plan with precomputed alternates out.

    plan = plan_search(robot_xy, candidates, viewpoints, path_lengths=grid_lengths)
    node = plan.root                      # a decision node
    chance = plan.next_chance(node)       # go to plan.nodes[chance].viewpoint_id, recognise
    node = plan.after(chance, {obj_id: "mug" or None for each object seen})
    ...                                   # until plan.nodes[node].kind == "leaf": replan

The plan carries the best continuation after every outcome (000 3.7: no replanning after a
failure); the executive replans when a new candidate appears or a leaf is reached.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from .model import (Candidate, PathLengths, PlannerConfig, PlanInputError, Problem, Viewpoint,
                    build_problem)
from .solver import (Model, State, brute_force, highest_ep_chooser,
                     myopic_chooser, nearest_chooser, solve)

DECISION, CHANCE, LEAF = 0, 1, 2          # as sos_msgs/PlanNode
KIND_NAMES = {DECISION: "decision", CHANCE: "chance", LEAF: "leaf"}


@dataclass
class PlanNode:
    id: int
    type: int                              # DECISION / CHANCE / LEAF
    utility: float                         # expected utility below (leaf: its reward)
    probability: float                     # chance: P(some object recognised); else P(edge in)
    viewpoint_id: int = 0                  # chance nodes
    object_ids: list[int] = field(default_factory=list)   # chance: objects judged there
    control_length_m: float = 0.0          # chance: length of the control edge into it
    children: list[int] = field(default_factory=list)     # decision: [chosen chance]; chance: per outcome
    outcome_labels: list[str] = field(default_factory=list)  # chance: "101=mug,102=fail" per child
    outcomes: list[dict[int, str | None]] = field(default_factory=list)  # chance: same, as dicts
    reach: float = 1.0                     # P(the search gets here)
    length_m: float = 0.0                  # path length driven to get here
    cost: float = 0.0                      # penalised length (the reward's denominator)
    found: list[str] = field(default_factory=list)  # queries found on the way here
    depth: int = 0                         # visits so far

    @property
    def kind(self) -> str:
        return KIND_NAMES[self.type]


@dataclass
class Plan:
    status: str                            # "plan", "explore" (nothing to visit) or "done"
    reason: str = ""
    expected_utility: float = 0.0
    optimal: bool = True
    utility_bound: float = 0.0             # upper bound on the optimum (== utility if optimal)
    root: int = -1
    nodes: list[PlanNode] = field(default_factory=list)
    planning_ms: float = 0.0
    queries: list[str] = field(default_factory=list)
    dropped: list[tuple[int, str]] = field(default_factory=list)   # (viewpoint id, reason)
    notes: list[str] = field(default_factory=list)
    alternatives: list[tuple[int, float, float]] = field(default_factory=list)  # root: (vp, m, U bound)
    stats: dict = field(default_factory=dict)

    # -- walking the plan -------------------------------------------------------------
    @property
    def first_viewpoint(self) -> int | None:
        if self.root < 0:
            return None
        c = self.next_chance(self.root)
        return None if c is None else self.nodes[c].viewpoint_id

    def next_chance(self, decision: int) -> int | None:
        """The chance node the plan chooses at a decision node (None at a leaf)."""
        n = self.nodes[decision]
        return n.children[0] if n.type == DECISION and n.children else None

    def after(self, chance: int, recognized: Mapping[int, str | None]) -> int:
        """The node that follows a chance node's outcome: ``recognized`` maps each object
        judged there to the query it was recognised as, or None (failure)."""
        n = self.nodes[chance]
        want = {int(k): (None if v is None else str(v)) for k, v in recognized.items()}
        for child, out in zip(n.children, n.outcomes):
            if all(want.get(o, None) == q for o, q in out.items()):
                return child
        raise PlanInputError(f"outcome {dict(recognized)} is not one of chance node {chance}'s "
                             f"outcomes {n.outcome_labels}")

    @property
    def chosen_viewpoints(self) -> list[int]:
        """Viewpoint ids along the path where every visit succeeds (the most likely success)."""
        out = []
        node = self.root
        while node >= 0:
            c = self.next_chance(node)
            if c is None:
                break
            n = self.nodes[c]
            out.append(n.viewpoint_id)
            best, nxt = None, -1
            for child, o in zip(n.children, n.outcomes):
                key = (sum(q is not None for q in o.values()), self.nodes[child].probability)
                if key[0] > 0 and (best is None or key > best):
                    best, nxt = key, child
            node = nxt
        return out

    # -- summaries --------------------------------------------------------------------
    def leaves(self) -> list[PlanNode]:
        return [n for n in self.nodes if n.type == LEAF]

    def expected_length_m(self) -> float:
        return sum(n.reach * n.length_m for n in self.leaves())

    def p_all_found(self) -> float:
        nq = len(self.queries)
        return sum(n.reach for n in self.leaves() if len(n.found) == nq)

    def expected_found(self) -> float:
        return sum(n.reach * len(n.found) for n in self.leaves())

    def to_msg_dict(self) -> dict:
        """Plain dict with the fields of sos_msgs/SearchPlan (header left to the node)."""
        from .export import plan_to_msg_dict
        return plan_to_msg_dict(self)

    def to_dot(self, **kw) -> str:
        from .export import plan_to_dot
        return plan_to_dot(self, **kw)


# ----------------------------------------------------------------------------- entry points
def plan_search(start: Sequence[float], candidates: Sequence[Candidate],
                viewpoints: Sequence[Viewpoint],
                path_lengths: PathLengths | np.ndarray | None = None,
                config: PlannerConfig | None = None, queries: Sequence[str] | None = None,
                method: str = "exact") -> Plan:
    """Plan the search. ``method``: "exact" (branch-and-bound, anytime past the limits),
    "brute" (whole tree, tests only), "nearest", "highest_ep", "myopic" (greedy baselines).
    Raises PlanInputError on bad input; no candidates or nothing reachable gives an
    ``explore`` plan (the executive explores frontiers)."""
    t0 = time.perf_counter()
    config = config or PlannerConfig()
    if queries is not None and len(queries) == 0:
        return Plan("done", "every query is found", queries=[])
    if not candidates:
        return Plan("explore", "no candidates: explore", queries=list(queries or []),
                    planning_ms=(time.perf_counter() - t0) * 1e3)
    prob = build_problem(start, candidates, viewpoints, path_lengths, config, queries)
    return plan_problem(prob, method, t0)


def plan_problem(prob: Problem, method: str = "exact", t0: float | None = None) -> Plan:
    t0 = time.perf_counter() if t0 is None else t0
    c0 = time.thread_time()
    base = dict(queries=list(prob.queries), dropped=list(prob.dropped), notes=list(prob.notes))
    model = Model(prob)
    s0 = model.start()
    if not model.available(s0):
        why = ("no candidates" if not prob.object_ids else
               "no viewpoint can be reached or recognises a candidate")
        return Plan("explore", f"{why}: explore", planning_ms=(time.perf_counter() - t0) * 1e3, **base)
    stats: dict = {}
    optimal, bound = True, math.nan
    if method == "exact":
        r = solve(model)
        choose = r.choose
        optimal = r.optimal
        bound = r.bound
        st = r.stats
        stats = dict(expanded=st.expanded, tt_hits=st.tt_hits, memo_prunes=st.memo_prunes,
                     bb_prunes=st.bb_prunes, greedy_fills=st.greedy_fills, stopped=st.stopped)
    elif method == "brute":
        u, v, count = brute_force(model)
        stats = dict(decision_nodes=count)
        choose = _brute_chooser(model)
    elif method in ("nearest", "highest_ep", "myopic"):
        choose = {"nearest": nearest_chooser, "highest_ep": highest_ep_chooser,
                  "myopic": myopic_chooser}[method](model)
        optimal = False
    else:
        raise PlanInputError(f"unknown planning method '{method}'")
    plan = build_plan(model, choose, s0)
    plan.optimal = optimal
    plan.utility_bound = plan.expected_utility if optimal else (bound if method == "exact" else math.nan)
    if method == "exact" and optimal and bound == bound:
        plan.utility_bound = max(plan.expected_utility, bound)
    plan.alternatives = _root_alternatives(model, s0)
    plan.stats = stats
    plan.queries, plan.dropped, plan.notes = base["queries"], base["dropped"], base["notes"]
    plan.planning_ms = (time.perf_counter() - t0) * 1e3
    plan.stats["cpu_ms"] = (time.thread_time() - c0) * 1e3
    return plan


def _brute_chooser(model: Model) -> Callable[[State], int | None]:
    """The brute-force argmax at every state (first best by viewpoint index)."""
    cache: dict[State, tuple[float, int | None]] = {}

    def value(s: State) -> tuple[float, int | None]:
        r = cache.get(s)
        if r is not None:
            return r
        avail = model.available(s)
        if not avail:
            r = (1.0 / s.cost, None)
        else:
            best, bv = -1.0, None
            for v, d, outs in avail:
                u = 0.0
                for o in outs:
                    u += o.prob * value(model.step(s, v, d, o))[0]
                if u > best:
                    best, bv = u, v
            r = (best, bv)
        cache[s] = r
        return r

    return lambda s: value(s)[1]


def _root_alternatives(model: Model, s0: State) -> list[tuple[int, float, float]]:
    """Every control at the root with an upper bound of its utility (for the drawings)."""
    out = []
    for v, d, outs in model.available(s0):
        u = sum(o.prob * model.one_step(model.step(s0, v, d, o)) for o in outs)
        out.append((model.p.vp_ids[v], d, u))
    out.sort(key=lambda a: -a[2])
    return out


def build_plan(model: Model, choose: Callable[[State], int | None], s0: State) -> Plan:
    """The policy tree of ``choose`` from s0, utilities bottom up (eq. 11-12)."""
    p = model.p
    nodes: list[PlanNode] = []

    def found_names(s: State) -> list[str]:
        return [q for i, q in enumerate(p.queries) if s.found >> i & 1]

    def decision(s: State, p_edge: float, reach: float) -> int:
        nid = len(nodes)
        avail = model.available(s)
        v = choose(s) if avail else None
        if v is not None and not any(a[0] == v for a in avail):
            raise RuntimeError(f"planner chose viewpoint index {v}, which is not available")
        node = PlanNode(nid, LEAF if v is None else DECISION, 0.0, p_edge, reach=reach,
                        length_m=s.length, cost=s.cost, found=found_names(s),
                        depth=model.p.config.horizon - s.depth)
        nodes.append(node)
        if v is None:
            node.utility = 1.0 / s.cost
            return nid
        d = model.D[s.pos][v]
        outs = model.outcomes(v, s.visited, s.active, s.found)
        cid = len(nodes)
        objs = sorted({p.object_ids[j] for o in outs for j, _ in o.label})
        ch = PlanNode(cid, CHANCE, 0.0, sum(o.prob for o in outs if o.recognized),
                      viewpoint_id=p.vp_ids[v], object_ids=objs, control_length_m=d, reach=reach,
                      length_m=s.length, cost=s.cost, found=node.found, depth=node.depth)
        nodes.append(ch)
        node.children = [cid]
        u = 0.0
        for o in outs:
            child = decision(model.step(s, v, d, o), o.prob, reach * o.prob)
            u += o.prob * nodes[child].utility
            ch.children.append(child)
            res = {p.object_ids[j]: (p.queries[q] if q >= 0 else None) for j, q in o.label}
            ch.outcomes.append(res)
            ch.outcome_labels.append(",".join(f"{k}={'fail' if q is None else q}"
                                              for k, q in res.items()))
        ch.utility = u
        node.utility = u
        return nid

    root = decision(s0, 1.0, 1.0)
    return Plan("plan", "", expected_utility=nodes[root].utility, root=root, nodes=nodes)
