"""Expected utility over the decision-analysis graph: brute force, exact branch-and-bound, anytime.

The decision tree (000 Fig. 5, 001 Fig. 4): at a decision node the robot picks a viewpoint (a
control edge weighted by its path length); the chance node there has one outcome per way its
objects can be recognised (success as a query or failure; four outcomes for a viewpoint that
serves two objects, 000 Fig. 6). A leaf's reward is

    R = 1 / (sum of the lengths of controls that led to a success
             + sum_i k_i * length of the i-th control that led to a failure)        (eq. 8-10)

and U = sum_outcomes P(outcome) U(next decision node) bottom up (eq. 11-12), the best control at
every decision node. A branch ends when every query is found, no viewpoint is left (or within
the budget), or at the horizon.

The state of a decision node, and why each part is there (brute force and the exact search
must see the same numbers):

* position (last viewpoint, or the start) - the next control lengths;
* visited viewpoints of the objects still in play - a viewpoint is visited at most once, and
  the failures of an object decide its belief (Bayes over the product of (1 - p_recognize) is
  order-free, so the set is enough);
* objects still in play and queries found - a success removes the object and its query (the
  query's other candidates lose it and renormalise over what is left);
* number of failures so far (capped where k_i stops changing) - which k_i the next failure pays;
* visits left (horizon) and, with a budget, the length driven;
* the penalised length so far ``c``: R is not additive, so the best continuation depends on it.

The exact search keys its transposition table on all of it (a hit needs an equal ``c``), and
keeps a second table on everything but ``c``: for one discrete state, V(c') <= V(c) (c + a) /
(c' + a) with a the most (c' > c) or least (c' < c) future penalised length, which gives upper
bounds for branch-and-bound from earlier visits of the same state at another ``c``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

from .model import Problem

NEG = -1.0          # below every utility (utilities are > 0)
# The search's time limit counts this thread's CPU time: on a shared machine the limit (and so
# the plan) does not depend on what else runs; on an idle one it is the wall time.
_clock = time.thread_time
_SAFE = 1.0 + 1e-12  # upper bounds are inflated by this so float rounding never prunes the optimum


@dataclass(frozen=True)
class Outcome:
    prob: float
    recognized: int      # bit mask of objects recognised
    found: int           # bit mask of queries found
    label: tuple         # ((object index, query index or -1), ...)


@dataclass(frozen=True)
class State:
    pos: int
    visited: int
    active: int
    found: int
    nfail: int
    depth: int           # visits left
    length: float        # m driven
    cost: float          # penalised length (the reward's denominator)


class Model:
    """Transitions and probabilities of one Problem, with caches shared by every solver."""

    def __init__(self, prob: Problem) -> None:
        self.p = prob
        self.n = prob.n
        self.D = prob.D
        self.nq = len(prob.queries)
        self.nobj = len(prob.object_ids)
        self.allq = 0
        for qs in prob.obj_q:
            for q in qs:
                self.allq |= 1 << q
        self.gains = prob.config.gains()
        self.kcap = len(self.gains) - 1
        self.kmax = max(self.gains)
        self.budget = prob.config.budget_m if prob.config.budget_m > 0 else math.inf
        self.obj_vmask = [0] * self.nobj
        self.obj_qmask = [0] * self.nobj
        for j, qs in enumerate(prob.obj_q):
            for q in qs:
                self.obj_qmask[j] |= 1 << q
        self.vp_objmask = [0] * self.n
        for v, objs in enumerate(prob.vp_objs):
            for j in objs:
                self.obj_vmask[j] |= 1 << v
                self.vp_objmask[v] |= 1 << j
        self.vp_relmask = [0] * self.n
        for v, objs in enumerate(prob.vp_objs):
            for j in objs:
                self.vp_relmask[v] |= self.obj_vmask[j]
        finite = [d for row in self.D for d in row if math.isfinite(d)]
        self.dmax = max(finite) if finite else 0.0
        self._post: dict = {}
        self._outs: dict = {}
        self._info: dict = {}
        # viewpoints in order of distance from each position (bounds look for the nearest)
        self.nbr = [sorted((v for v in range(self.n) if v != a and math.isfinite(self.D[a][v])),
                           key=lambda v, a=a: (self.D[a][v], v)) for a in range(self.n + 1)]

    # -- beliefs and outcomes -------------------------------------------------------------
    def posterior(self, j: int, failed: int, found: int) -> tuple[float, ...]:
        """EP of object j for each of its queries, given failures at ``failed`` and ``found``."""
        key = (j, failed, found & self.obj_qmask[j])
        r = self._post.get(key)
        if r is not None:
            return r
        p = self.p
        w = []
        for idx, q in enumerate(p.obj_q[j]):
            if found >> q & 1:
                w.append(0.0)
                continue
            x = p.obj_prior[j][idx]
            f, v = failed, 0
            while f:     # increasing viewpoint index: the same float product for every order
                if f & 1:
                    x *= 1.0 - p.rate[v][j][idx]
                f >>= 1
                v += 1
            w.append(x)
        tot = sum(w) + p.obj_none[j]
        r = tuple(x / tot for x in w) if tot > 0 else tuple(0.0 for _ in w)
        self._post[key] = r
        return r

    def outcomes(self, v: int, visited: int, active: int, found: int) -> tuple[Outcome, ...]:
        """Outcomes of visiting v (empty: v can recognise nothing now)."""
        key = (v, visited & self.vp_relmask[v], active & self.vp_objmask[v], found)
        r = self._outs.get(key)
        if r is not None:
            return r
        per = []
        for j in self.p.vp_objs[v]:
            if not active >> j & 1:
                continue
            post = self.posterior(j, visited & self.obj_vmask[j], found)
            rates = self.p.rate[v][j]
            opts = []
            s_tot = 0.0
            for idx, q in enumerate(self.p.obj_q[j]):
                s = post[idx] * rates[idx]
                if s > 0:
                    opts.append((s, 1 << j, 1 << q, (j, q)))
                    s_tot += s
            if not opts:
                continue
            fail = 1.0 - s_tot
            if fail > 1e-15:
                opts.insert(0, (fail, 0, 0, (j, -1)))
            per.append(opts)
        if not per:
            r = ()
        else:
            combos = [(1.0, 0, 0, ())]
            for opts in per:
                combos = [(pa * pb, ra | rb, fa | fb, la + (lb,))
                          for pa, ra, fa, la in combos for pb, rb, fb, lb in opts]
            r = tuple(Outcome(pr, rc, fd, lab) for pr, rc, fd, lab in combos if pr > 0)
        self._outs[key] = r
        return r

    def p_success(self, v: int, s: State) -> float:
        """P(at least one object recognised at v)."""
        return sum(o.prob for o in self.outcomes(v, s.visited, s.active, s.found) if o.recognized)

    # -- transitions ----------------------------------------------------------------------
    def start(self, horizon: int | None = None) -> State:
        active = (1 << self.nobj) - 1
        h = self.p.config.horizon if horizon is None else horizon
        return State(self.n, 0, active, 0, 0, h, 0.0, 0.0)

    def terminal(self, s: State) -> bool:
        return s.found == self.allq or s.depth == 0

    def available(self, s: State) -> list[tuple[int, float, tuple[Outcome, ...]]]:
        """(viewpoint, control length, outcomes) for every viewpoint the robot may go to next."""
        if self.terminal(s):
            return []
        return self.info(s)[0]

    def info(self, s: State) -> tuple[list, int]:
        """(available, their bit mask) of a state, cached on everything but depth and cost."""
        length = s.length if self.budget < math.inf else 0.0
        key = (s.pos, s.visited, s.active, s.found, length)
        r = self._info.get(key)
        if r is not None:
            return r
        out = []
        mask = 0
        row = self.D[s.pos]
        for v in range(self.n):
            if s.visited >> v & 1:
                continue
            d = row[v]
            if not s.length + d <= self.budget:   # also drops inf (no path)
                continue
            outs = self.outcomes(v, s.visited, s.active, s.found)
            if outs:
                out.append((v, d, outs))
                mask |= 1 << v
        r = (out, mask)
        self._info[key] = r
        return r

    def usable(self, u: int, t: State) -> bool:
        """Whether viewpoint u is available in t."""
        return (not t.visited >> u & 1 and t.length + self.D[t.pos][u] <= self.budget
                and bool(self.outcomes(u, t.visited, t.active, t.found)))

    def future_lb(self, t: State, superset: int = -1) -> float:
        """Least length still to come on any leaf below t: 0 at a leaf, else its shortest next
        control (the search never stops while a viewpoint is left). ``superset``: a bit mask
        known to contain t's available viewpoints (the parent's), to find it without a scan."""
        if self.terminal(t):
            return 0.0
        if superset >= 0:
            for u in self.nbr[t.pos]:
                if superset >> u & 1 and not t.visited >> u & 1:
                    if self.usable(u, t):
                        return self.D[t.pos][u]
                    break
        avail = self.info(t)[0]
        return min(d for _, d, _ in avail) if avail else 0.0

    def one_step(self, t: State) -> float:
        """max over next controls of sum_outcomes P / (cost after that control): the value of the
        horizon-1 truncation, an upper bound on the value of t (exact when one visit is left)."""
        if self.terminal(t):
            return 1.0 / t.cost
        avail = self.info(t)[0]
        if not avail:
            return 1.0 / t.cost
        g = self.gains[t.nfail]
        c = t.cost
        best = 0.0
        for _, d, outs in avail:
            u = 0.0
            for o in outs:
                u += o.prob * (1.0 / ((c + d) if o.recognized else (c + g * d)))
            if u > best:
                best = u
        return best

    def step(self, s: State, v: int, d: float, o: Outcome) -> State:
        found = s.found | o.found
        active = s.active & ~o.recognized
        if o.found:
            a, j = active, 0
            while a:
                if a & 1 and not (self.obj_qmask[j] & ~found):
                    active &= ~(1 << j)
                a >>= 1
                j += 1
        if o.recognized:
            cost, nf = s.cost + d, s.nfail
        else:
            cost, nf = s.cost + self.gains[s.nfail] * d, min(s.nfail + 1, self.kcap)
        return State(v, s.visited | (1 << v), active, found, nf, s.depth - 1, s.length + d, cost)

    def dkey(self, s: State) -> tuple:
        """Everything of the state but the penalised length (canonical)."""
        rel = 0
        a, j = s.active, 0
        while a:
            if a & 1:
                rel |= self.obj_vmask[j]
            a >>= 1
            j += 1
        length = s.length if self.budget < math.inf else 0.0
        return (s.pos, s.visited & rel, s.active, s.found, s.nfail, s.depth, length)


# ----------------------------------------------------------------------------- brute force
class TreeTooLarge(RuntimeError):
    """Brute force gave up (more decision nodes than allowed)."""


def brute_force(model: Model, max_nodes: int | None = None) -> tuple[float, int | None, int]:
    """Enumerate the whole tree: (utility, first viewpoint index, decision nodes visited).

    For tests and the benchmark; factorial in the number of viewpoints. Raises TreeTooLarge
    past ``max_nodes`` decision nodes.
    """
    count = [0]
    cap = math.inf if max_nodes is None else max_nodes

    def value(s: State) -> float:
        avail = model.available(s)
        if not avail:
            return 1.0 / s.cost
        count[0] += 1
        if count[0] > cap:
            raise TreeTooLarge(f"more than {max_nodes} decision nodes")
        best = NEG
        for v, d, outs in avail:
            u = 0.0
            for o in outs:
                u += o.prob * value(model.step(s, v, d, o))
            if u > best:
                best = u
        return best

    s0 = model.start()
    avail = model.available(s0)
    if not avail:
        return NEG, None, 0
    count[0] += 1
    best, best_v = NEG, None
    for v, d, outs in avail:
        u = 0.0
        for o in outs:
            u += o.prob * value(model.step(s0, v, d, o))
        if u > best:
            best, best_v = u, v
    return best, best_v, count[0]


# ----------------------------------------------------------------------------- exact / anytime
@dataclass
class SearchStats:
    expanded: int = 0
    tt_hits: int = 0
    memo_prunes: int = 0
    bb_prunes: int = 0
    greedy_fills: int = 0
    stopped: bool = False
    ms: float = 0.0


@dataclass
class SearchResult:
    utility: float                 # value of the returned policy
    bound: float                   # upper bound on the optimum (== utility when optimal)
    optimal: bool
    choose: Callable[[State], int | None]
    stats: SearchStats = field(default_factory=SearchStats)


class BranchAndBound:
    """Depth-first expectimax with branch-and-bound (Star1 at chance nodes), a transposition
    table on the full state and a bound table on the discrete state. Past the node or time
    limit it turns anytime: unexplored subtrees are filled with the myopic policy and their
    one-step bounds, so the result is a valid plan with an upper bound on the optimum."""

    def __init__(self, model: Model, node_limit: int | None = None,
                 time_limit_s: float | None = None, horizon: int | None = None) -> None:
        self.m = model
        self.horizon = model.p.config.horizon if horizon is None else horizon
        cfg = model.p.config
        self.node_limit = cfg.exact_node_limit if node_limit is None else node_limit
        self.time_limit = cfg.time_limit_s if time_limit_s is None else time_limit_s
        self.tt: dict[State, tuple[float, float, int | None]] = {}
        self.bm: dict[tuple, list[tuple[float, float]]] = {}
        self.stats = SearchStats()
        self._t_end = 0.0

    # bounds ---------------------------------------------------------------------------
    def _amax(self, s: State) -> float:
        a = s.depth * self.m.kmax * self.m.dmax
        if self.m.budget < math.inf:
            a = min(a, self.m.kmax * (self.m.budget - s.length))
        return a

    def _memo_bound(self, dk: tuple, s: State, amin: float) -> float:
        entries = self.bm.get(dk)
        if not entries:
            return math.inf
        c2 = s.cost
        amax = self._amax(s)
        best = math.inf
        for c, ub in entries:
            if c2 >= c:
                b = ub * (c + amax) / (c2 + amax) if amax < math.inf else ub
            else:
                b = ub * (c + amin) / (c2 + amin)
            if b < best:
                best = b
        return best * _SAFE

    def _remember(self, dk: tuple, cost: float, ub: float) -> None:
        e = self.bm.setdefault(dk, [])
        if len(e) >= 4:
            e.pop(0)
        e.append((cost, ub))

    # search ---------------------------------------------------------------------------
    def solve(self) -> SearchResult:
        t0 = _clock()
        self._t_end = t0 + self.time_limit
        s0 = self.m.start(self.horizon)
        lo, hi = self._decide(s0, NEG)
        self.stats.ms = (_clock() - t0) * 1e3
        optimal = (not self.stats.stopped) or lo >= hi
        tt = self.tt
        greedy = myopic_chooser(self.m)

        def choose(s: State) -> int | None:
            e = tt.get(s)
            if e is not None and e[2] is not None:
                return e[2]
            return greedy(s)
        return SearchResult(lo, max(hi, lo), optimal, choose, self.stats)

    def _out_of_budget(self) -> bool:
        if self.stats.stopped:
            return True
        if self.stats.expanded >= self.node_limit or (
                _clock() > self._t_end):
            self.stats.stopped = True
        return self.stats.stopped

    def _decide(self, s: State, alpha: float) -> tuple[float, float]:
        """(lo, hi): lo = value of the policy stored for s (NEG if none: then hi <= alpha)."""
        m = self.m
        e = self.tt.get(s)
        if e is not None:
            if e[0] >= e[1] or e[1] <= alpha:
                self.stats.tt_hits += 1
                return e[0], e[1]
        if m.terminal(s):
            r = 1.0 / s.cost
            return r, r
        avail, amask = m.info(s)
        if not avail:
            r = 1.0 / s.cost
            return r, r
        g = m.gains[s.nfail]
        c = s.cost
        if s.depth == 1:       # the children are leaves: exact in one step
            best, bv = NEG, None
            for v, d, outs in avail:
                u = 0.0
                for o in outs:
                    u += o.prob * (1.0 / ((c + d) if o.recognized else (c + g * d)))
                if u > best:
                    best, bv = u, v
            self.tt[s] = (best, best, bv)
            return best, best
        # upper bound of each control, cheap first: the value of stopping right after it
        kids = []
        for v, d, outs in avail:
            u = 0.0
            for o in outs:
                u += o.prob * (1.0 / ((c + d) if o.recognized else (c + g * d)))
            kids.append((u * _SAFE, v, d, outs))
        kids.sort(key=lambda k: -k[0])
        dk = m.dkey(s)
        mb = self._memo_bound(dk, s, min(d for _, d, _ in avail))
        if mb <= alpha:
            self.stats.memo_prunes += 1
            return NEG, mb
        if self._out_of_budget():
            return self._fill(s, kids, mb)
        self.stats.expanded += 1
        best_lo, best_v, hi_max = NEG, None, 0.0
        for ub, v, d, outs in kids:
            thr = alpha if alpha > best_lo else best_lo
            if ub <= thr:
                self.stats.bb_prunes += 1
                if ub > hi_max:
                    hi_max = ub
                break          # sorted: every later one is no better
            if best_v is not None and self.stats.stopped:
                ub2 = self._ub2(s, v, d, outs)
                if ub2 > hi_max:
                    hi_max = ub2
                continue
            # then tighter: the horizon-1 value below each outcome
            steps = []
            ub2 = 0.0
            for o in outs:
                t = m.step(s, v, d, o)
                b = m.one_step(t)
                steps.append((o.prob, t, b))
                ub2 += o.prob * b
            ub2 *= _SAFE
            if ub2 <= thr:
                self.stats.bb_prunes += 1
                if ub2 > hi_max:
                    hi_max = ub2
                continue
            lo, hi = self._chance(steps, thr)
            if hi > hi_max:
                hi_max = hi
            if lo > best_lo:
                best_lo, best_v = lo, v
        hi = min(hi_max, mb)
        if best_v is None:
            self._remember(dk, s.cost, hi)
            return NEG, hi
        if best_lo >= hi:
            hi = best_lo
        self._remember(dk, s.cost, hi)
        self.tt[s] = (best_lo, hi, best_v)
        return best_lo, hi

    def _chance(self, steps, alpha: float) -> tuple[float, float]:
        """Star1: stop once the outcomes so far plus the bounds of the rest cannot beat alpha."""
        m = self.m
        rest = 0.0
        for p, _, b in steps:
            rest += p * b
        acc_lo = acc_hi = 0.0
        for p, t, b in steps:
            rest -= p * b
            if t.depth <= 1 or m.terminal(t):
                lo = hi = b      # exact: one_step of a state with one visit left (or a leaf)
            else:
                lo, hi = self._decide(t, (alpha - acc_hi - rest) / p)
            acc_hi += p * hi
            if lo <= NEG or acc_hi + rest <= alpha:
                return NEG, acc_hi + max(rest, 0.0)
            acc_lo += p * lo
        return acc_lo, acc_hi

    def _ub2(self, s: State, v: int, d: float, outs) -> float:
        u = 0.0
        for o in outs:
            u += o.prob * self.m.one_step(self.m.step(s, v, d, o))
        return u * _SAFE

    def _fill(self, s: State, kids, mb: float) -> tuple[float, float]:
        """Out of budget: the myopic policy below s, and the horizon-2 bound of s."""
        self.stats.greedy_fills += 1
        lo = policy_value(self.m, myopic_chooser(self.m), s)
        hi = 0.0
        for ub, v, d, outs in kids:
            if ub <= hi:
                break
            hi = max(hi, self._ub2(s, v, d, outs))
        hi = min(hi, mb)
        return lo, max(hi, lo)


# ----------------------------------------------------------------------------- simple policies
def myopic_chooser(model: Model) -> Callable[[State], int | None]:
    """The viewpoint with the best one-step expected reward (the plan's anytime filler)."""
    def choose(s: State) -> int | None:
        best, bv = NEG, None
        g = model.gains[s.nfail]
        for v, d, outs in model.available(s):
            u = 0.0
            for o in outs:
                u += o.prob * (1.0 / ((s.cost + d) if o.recognized else (s.cost + g * d)))
            if u > best:
                best, bv = u, v
        return bv
    return choose


def nearest_chooser(model: Model) -> Callable[[State], int | None]:
    """Greedy-nearest: the closest viewpoint by path length."""
    def choose(s: State) -> int | None:
        avail = model.available(s)
        return min(avail, key=lambda a: (a[1], a[0]))[0] if avail else None
    return choose


def highest_ep_chooser(model: Model) -> Callable[[State], int | None]:
    """Greedy-highest-EP: the viewpoint most likely to recognise something (ties: nearest)."""
    def choose(s: State) -> int | None:
        avail = model.available(s)
        if not avail:
            return None
        return max(avail, key=lambda a: (sum(o.prob for o in a[2] if o.recognized), -a[1], -a[0]))[0]
    return choose


def policy_value(model: Model, choose: Callable[[State], int | None], s: State) -> float:
    """Expected utility of following ``choose`` from s (every outcome)."""
    avail = model.available(s)
    v = choose(s) if avail else None
    if v is None:
        return 1.0 / s.cost
    d = model.D[s.pos][v]
    u = 0.0
    for o in model.outcomes(v, s.visited, s.active, s.found):
        u += o.prob * policy_value(model, choose, model.step(s, v, d, o))
    return u


def solve(model: Model, time_limit_s: float | None = None) -> SearchResult:
    """The exact optimum when branch-and-bound finishes in time; else the best plan found with
    an upper bound on the optimum, tightened by the exact optima of shorter horizons (a plan's
    value can only drop when the horizon grows: every extra visit adds length)."""
    cfg = model.p.config
    limit = cfg.time_limit_s if time_limit_s is None else time_limit_s
    t0 = _clock()
    r = BranchAndBound(model, time_limit_s=0.6 * limit).solve()
    if r.optimal:
        return r
    bound = r.bound
    for h in range(1, cfg.horizon):
        left = limit - (_clock() - t0)
        if left <= 0.01:
            break
        rh = BranchAndBound(model, time_limit_s=left, horizon=h).solve()
        if not rh.optimal:
            break
        bound = min(bound, rh.bound * _SAFE)
    r.bound = max(bound, r.utility)
    r.stats.ms = (_clock() - t0) * 1e3
    return r
