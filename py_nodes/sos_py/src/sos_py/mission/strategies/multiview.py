"""``multiview``: 000's earlier approach [17]: several viewpoints per candidate, all visited."""
from __future__ import annotations

from .base import Strategy


class Multiview(Strategy):
    name = "multiview"
    looks_once = True

    def step(self, m, candidates, blobs_by_id) -> bool:
        if not candidates:
            return False
        length = m.places.lengths_from_robot()
        b = min(candidates, key=lambda b: length(b.x, b.y))
        m.emit("cvop", f"CVOP and viewpoints of object {b.id}", object_id=b.id)
        vps, _ = m.places.vop_viewpoints([b], joint=False)
        vps = sorted([v for v in vps if b.id in v.object_ids],
                     key=lambda v: -v.success_probability)[: self.p.multiview_views]
        m.beliefs.of(b.id).checked = True
        if not vps:
            m.beliefs.of(b.id).ruled_out.update(m.remaining)
            return True
        for v in vps:
            if m.stop():
                return True
            m.execute(m.places.visit_from_vop(v, 1, approach=False), blobs_by_id)
        return True
