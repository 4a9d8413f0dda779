"""What one look at an object means: the claim, hint and rule-out rules in one decision function.

``judge(look, rules)`` turns a near recognition (``Recognition``) of one blob, and what the
mission already believes of that blob, into a ``Verdict``: claim a query, hint at one (a
candidate to confirm from a planned viewpoint), lower the beliefs (failure update), rule queries
out, lift an earlier rule-out, or nothing at all (the recognizer could not run, or saw nothing
from where the robot stands). ``Beliefs.apply`` carries a verdict out; the mission only emits it.

Each rule's cases from real missions are rows of ``test/test_mission_rules.py``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

DIRECT, VIEWPOINT = "direct", "viewpoint"


@dataclass(frozen=True)
class LookRules:
    """The rules' parameters (mission parameters of the same names, ``MissionParams``)."""
    accept_probability: float = 0.6        # recognizer probability that names a query
    direct_min_points: int = 450           # fewer points make a look sparse
    claim_min_points: int = 100            # fewer points never claim
    sparse_claim_probability: float = 0.95  # a sparse look claims only this sure
    sparse_rule_out_probability: float = 0.9  # a sparse look rules out only this sure
    ct_points: int = 400                   # C_t: a direct look with fewer points rules nothing out
    hint_probability: float = 0.2          # a direct look's weight on a query that makes it a candidate
    ep_threshold: float = 0.2              # a direct look naming a query against a far EP below this hints
    direct_failure_rb: float = 0.3         # recognition rate of a direct look, for the failure update

    @classmethod
    def from_params(cls, p) -> "LookRules":
        return cls(**{k: getattr(p, k) for k in cls.__dataclass_fields__})


@dataclass(frozen=True)
class RuleOut:
    """The look that ruled a blob out for every query left: later looks are weighed against it."""
    n_points: int
    probability: float
    sparse: bool


@dataclass(frozen=True)
class Look:
    """A recognition of one blob, with what the mission believed of the blob before it."""
    how: str                       # DIRECT (from where the robot stands) or VIEWPOINT (planned)
    label: str | None
    probability: float
    probabilities: dict
    n_points: int
    failed: bool                   # the recognizer could not run: no evidence either way
    remaining: tuple               # queries still to find
    queries: tuple                 # every query of the mission
    ruled_out: frozenset = frozenset()
    ruled_out_by: RuleOut | None = None
    label_ep: float = 1.0          # the label's EP ignoring its rule-out (when it is a query left)
    uses_far_guess: bool = True
    rb: dict = field(default_factory=dict)   # query -> P(recognised | it is q) of this look
    blind: bool = False            # the camera gave nothing to look at (no cloud, all NaN, stale):
                                   # no evidence, and no fault of the recognizer


@dataclass
class Verdict:
    kind: str                      # ERROR, BLIND, CLAIM, HINT or OTHER
    query: str | None = None       # the claimed or hinted query
    probability: float = 0.0       # the recognizer's probability of it
    why: str = ""                  # why a look naming a query is only a hint
    clear: bool = False            # a clear hint outweighs the failed looks before it
    lift: str | None = None        # a query whose rule-out this look lifts
    fail_rb: dict = field(default_factory=dict)   # query -> RB of the failure update
    rule_out: frozenset = frozenset()
    rule_out_by: RuleOut | None = None
    weights: dict = field(default_factory=dict)   # query -> p: a direct look's hints
    seen_close: bool = False       # a clear cloud of the blob was judged
    recorded: bool = True          # a visit of the report (not for errors, blind and direct hints)


ERROR, BLIND, CLAIM, HINT, OTHER = "error", "blind", "claim", "hint", "other"


def judge(look: Look, r: LookRules) -> Verdict:
    """The verdict of one look (see the module docstring)."""
    if look.blind:
        return Verdict(BLIND, recorded=False)
    if look.failed:
        return Verdict(ERROR, recorded=False)
    if look.how == DIRECT and look.label is None and look.n_points == 0:
        # from where the robot stopped the position has no return at all (beyond depth range,
        # or hidden): no evidence about the object
        return Verdict(BLIND, recorded=False)
    sparse = look.n_points < r.direct_min_points
    named = look.label in look.remaining and look.probability >= r.accept_probability
    lift = _lift(look, r, sparse, named)
    if look.how == DIRECT and named:
        ep = look.label_ep if (lift or look.label not in look.ruled_out) else 0.0
        if sparse or (look.uses_far_guess and ep < r.ep_threshold):
            # one sparse look, or one that contradicts the far guess, is no claim
            why = f"only {look.n_points} points" if sparse else "against the far guess"
            return Verdict(HINT, look.label, look.probability, why, clear=not sparse, lift=lift,
                           recorded=False)
    v = Verdict(OTHER, lift=lift, fail_rb=_fail_rb(look, r), seen_close=not sparse)
    if named:
        few = look.n_points < r.claim_min_points
        unsure = sparse and look.probability < r.sparse_claim_probability
        if not (few or unsure):
            return Verdict(CLAIM, look.label, look.probability, lift=lift, seen_close=not sparse)
        v.kind, v.query, v.probability = HINT, look.label, look.probability
        v.why = f"only {look.n_points} points" + ("" if few else f" at p < {r.sparse_claim_probability:g}")
    else:
        _rule_out(look, r, sparse, v)
    if look.how == DIRECT and look.uses_far_guess:
        # a look that gives a query real weight ("a tool box, or the tool pack") makes the blob
        # a candidate whatever the far guess said
        out = (look.ruled_out - {lift}) | v.rule_out
        v.weights = {q: float(look.probabilities.get(q, 0.0)) for q in look.remaining
                     if float(look.probabilities.get(q, 0.0)) >= r.hint_probability and q not in out}
    return v


def _lift(look: Look, r: LookRules, sparse: bool, named: bool) -> str | None:
    """A direct look clearer (more points than a sparse rule-out) or surer than the look that
    ruled the blob out, naming a query, lifts that query's rule-out."""
    by = look.ruled_out_by
    if (look.how == DIRECT and named and not sparse and by is not None and look.label in look.ruled_out
            and ((by.sparse and look.n_points > by.n_points) or look.probability > by.probability)):
        return look.label
    return None


def _fail_rb(look: Look, r: LookRules) -> dict:
    return {q: float(look.rb.get(q, r.direct_failure_rb)) for q in look.remaining}


def _rule_out(look: Look, r: LookRules, sparse: bool, v: Verdict) -> None:
    """Confidently something else rules out every query left; a sparse look only when sure; a
    direct look with fewer than C_t points never. From a viewpoint planned to see it, no return
    at all near the blob means nothing is there."""
    sure = r.sparse_rule_out_probability if sparse else r.accept_probability
    if look.how == DIRECT and look.n_points < r.ct_points:
        sure = math.inf
    if look.label is not None and look.label not in look.remaining and look.probability >= sure:
        v.rule_out = frozenset(look.remaining)
        v.rule_out_by = RuleOut(int(look.n_points), float(look.probability), sparse)
    elif look.how == VIEWPOINT and look.label is None and look.n_points == 0:
        v.rule_out = frozenset(look.queries)
