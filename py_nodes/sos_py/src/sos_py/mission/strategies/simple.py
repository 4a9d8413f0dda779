"""The single-look strategies of 001 Fig. 10: the nearest candidate, one look, never again.

* ``greedy``: no far guess; a random viewpoint of every blob.
* ``gmm``: far guess (GMMs); a straight approach to the nearest candidate.
* ``gmm_vop``: far guess; the VOP's best viewpoint of the nearest candidate.
"""
from __future__ import annotations

import math

from ..core import Visit
from .base import Strategy


class _Nearest(Strategy):
    looks_once = True

    def step(self, m, candidates, blobs_by_id) -> bool:
        visit = self.visit(m, candidates)
        if visit is None:
            return False
        m.execute(visit, blobs_by_id)
        if m.places.unreached(visit.pose):
            # not reached, so not looked at: another viewpoint next time (the failed goal is
            # blocked); ruling it out lost EP-1.0 queries
            return True
        for o in visit.object_ids:
            m.beliefs.of(o).checked = True
            if self.uses_far_guess:
                # checked once: never again (no decision graph to go back)
                m.beliefs.of(o).ruled_out.update(m.remaining)
        return True

    def visit(self, m, candidates) -> Visit | None:
        """A viewpoint of the nearest candidate that has one; candidates without are given up."""
        if not candidates:
            return None
        length = m.places.lengths_from_robot()
        for b in sorted(candidates, key=lambda b: length(b.x, b.y)):
            v = self.viewpoint(m, b)
            if v is not None:
                return v
            m.beliefs.of(b.id).checked = True      # no way to look at it
            m.beliefs.of(b.id).ruled_out.update(m.remaining)
        return None

    def viewpoint(self, m, b) -> Visit | None:
        raise NotImplementedError


class Greedy(_Nearest):
    name = "greedy"
    uses_far_guess = False
    needs_vops = False

    def viewpoint(self, m, b):
        v = m.places.simple_viewpoint(b, float(m.rng.uniform(-math.pi, math.pi)))
        return Visit([b.id], v, label=f"random viewpoint of object {b.id}") if v is not None else None


class Gmm(_Nearest):
    name = "gmm"
    needs_vops = False

    def viewpoint(self, m, b):
        v = m.places.simple_viewpoint(b, None)
        if v is None:
            return None
        return Visit([b.id], v, label=f"straight approach to object {b.id}",
                     rb={b.id: {q: 0.5 for q in m.remaining}})


class GmmVop(_Nearest):
    name = "gmm_vop"

    def viewpoint(self, m, b):
        m.emit("cvop", f"CVOP and viewpoints of object {b.id}", object_id=b.id)
        vps, _ = m.places.vop_viewpoints([b], joint=False)
        vps = [v for v in vps if b.id in v.object_ids]
        if not vps:
            return None
        vps.sort(key=lambda v: (-v.success_probability, v.path_length_m))
        return m.places.visit_from_vop(vps[0], 1, approach=False)
