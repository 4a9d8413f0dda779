"""What the mission believes of each blob: the far guess's EP corrected by its own looks.

One ``BlobBelief`` per blob holds the evidence of the near looks at it (failure factors, hints,
rule-outs, whether it was seen up close); ``Beliefs.ep`` combines it with the far guess (000 3.6:
a failed look at a viewpoint with recognition rate RB multiplies the odds by 1 - RB), and
``Beliefs.apply`` carries out a look's ``rules.Verdict``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from sos_py.near.answer import COULD_NOT_LOOK

from .model import Blob, Found, Recognition
from .phases import Phase
from .rules import BLIND, CLAIM, ERROR, HINT, Look, RuleOut, Verdict


@dataclass
class BlobBelief:
    found: bool = False                 # recognised as a query
    checked: bool = False               # looked at by a strategy that looks once
    ruled_out: set = field(default_factory=set)     # queries it is not
    ruled_out_by: RuleOut | None = None               # the look that ruled it out
    fail_factor: dict = field(default_factory=dict)  # query -> prod(1 - RB) of failed looks
    hint: dict = field(default_factory=dict)         # query -> probability of a near look naming it
    seen_close: bool = False            # judged once from a clear cloud
    direct_done: bool = False           # recognised directly (002 step 2) already
    blind_views: int = -1               # n_views when a direct look last saw nothing there
    blind_looks: int = 0                # direct looks that saw nothing there


class Beliefs:
    """Queries found and left, and a ``BlobBelief`` per blob id (created on first use)."""

    def __init__(self, queries, phases, sweep_ep: float, uses_far_guess: bool):
        self.queries = list(queries)
        self.remaining = list(queries)
        self.found: list[Found] = []
        self.phases = phases
        self.sweep_ep = sweep_ep
        self.uses_far_guess = uses_far_guess
        self.blobs: dict[int, BlobBelief] = {}

    def of(self, object_id: int) -> BlobBelief:
        return self.blobs.setdefault(int(object_id), BlobBelief())

    def is_found(self, object_id: int) -> bool:
        b = self.blobs.get(int(object_id))
        return b is not None and b.found

    def ruled_out_for_all(self, object_id: int) -> bool:
        """Every query left is ruled out for this object (and it is not found)."""
        b = self.blobs.get(int(object_id))
        return bool(self.remaining) and b is not None and not b.found and set(self.remaining) <= b.ruled_out

    # ------------------------------------------------------------------ EP
    def ep(self, blob: Blob, q: str) -> float:
        """EP of ``blob`` for ``q`` after the mission's own looks."""
        b = self.of(blob.id)
        if b.found or q in b.ruled_out:
            return 0.0
        return self._ep(blob, q, b)

    def _ep(self, blob: Blob, q: str, b: BlobBelief) -> float:
        if self.uses_far_guess:
            ep0 = max(float(blob.eps.get(q, 0.0)), b.hint.get(q, 0.0))
            if Phase.SWEEP in self.phases and not b.seen_close:
                ep0 = max(ep0, self.sweep_ep)     # last pass: what was never seen up close
            # every query is there once: a blob that looked like a query found elsewhere is
            # not that one, so its belief goes to what is left
            gone = sum(float(blob.eps.get(f.query, 0.0)) for f in self.found)
            if gone > 0:
                ep0 = min(1.0, ep0 / max(1e-6, 1.0 - min(gone, 0.999)))
        else:
            ep0 = 1.0 / max(1, len(self.remaining))   # no far guess: every object may be anything
        f = b.fail_factor.get(q, 1.0)
        den = ep0 * f + (1.0 - ep0)
        return ep0 * f / den if den > 0 else 0.0

    def similar(self, blob: Blob, threshold: float) -> dict[str, float]:
        """S_q^v with EPs: the queries still to find this blob may be."""
        out = {q: self.ep(blob, q) for q in self.remaining}
        return {q: e for q, e in out.items() if e >= threshold}

    # ------------------------------------------------------------------ looks
    def look(self, blob: Blob, rec: Recognition, how: str, rb: dict) -> Look:
        """The rules' view of a recognition of ``blob``."""
        b = self.of(blob.id)
        label_ep = self._ep(blob, rec.label, b) if rec.label in self.remaining and not b.found else 0.0
        return Look(how, rec.label, float(rec.probability), dict(rec.probabilities), int(rec.n_points),
                    bool(rec.failed), tuple(self.remaining), tuple(self.queries), frozenset(b.ruled_out),
                    b.ruled_out_by, label_ep, self.uses_far_guess, dict(rb), rec.status == COULD_NOT_LOOK)

    def apply(self, object_id: int, v: Verdict, claim: Found | None = None) -> None:
        """Carry out a verdict (``claim``: the find, for a CLAIM)."""
        b = self.of(object_id)
        if v.kind in (ERROR, BLIND):
            return
        if v.lift is not None:
            b.ruled_out.discard(v.lift)
            b.ruled_out_by = None
        if v.seen_close:
            b.seen_close = True
        if v.kind == CLAIM:
            self.found.append(claim)
            self.remaining.remove(claim.query)
            b.found = True
            return
        if v.kind == HINT:
            b.hint[v.query] = max(b.hint.get(v.query, 0.0), v.probability)
            if v.clear:
                b.fail_factor.pop(v.query, None)
        for q, r in v.fail_rb.items():
            b.fail_factor[q] = b.fail_factor.get(q, 1.0) * max(1e-3, 1.0 - r)
        if v.rule_out:
            b.ruled_out.update(v.rule_out)
        if v.rule_out_by is not None:
            b.ruled_out_by = v.rule_out_by
        for q, p in v.weights.items():
            b.hint[q] = max(b.hint.get(q, 0.0), p)
