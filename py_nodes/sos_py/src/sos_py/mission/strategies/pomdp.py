"""``pomdp``: POUCT (pomdp_py, ``mission/pomdp.py``) over the same candidates and viewpoints."""
from __future__ import annotations

from .base import Strategy


class Pomdp(Strategy):
    name = "pomdp"

    def step(self, m, candidates, blobs_by_id) -> bool:
        from ..pomdp import choose_viewpoint
        if not candidates:
            return False
        m.emit("cvop", f"CVOPs and viewpoints of {len(candidates)} candidate(s)",
               candidates=[b.id for b in candidates])
        vps, _ = m.places.vop_viewpoints(candidates)
        if not vps:
            return False
        eps = {b.id: m.similar(b) for b in candidates}
        v = choose_viewpoint(vps, eps, m.ports.robot_pose(), list(m.remaining),
                             self.p.pomdp_simulations, self.p.pomdp_horizon, int(m.rng.integers(1 << 30)))
        if v is None:
            m.emit("plan", "POUCT: explore")
            return False
        m.emit("plan", f"POUCT: viewpoint {v} for object(s) {', '.join(map(str, vps[v].object_ids))}",
               viewpoint=int(v))
        m.execute(m.places.visit_from_vop(vps[v], self.p.frames, approach=True), blobs_by_id)
        return True
