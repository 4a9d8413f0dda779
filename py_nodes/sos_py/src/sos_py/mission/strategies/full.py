"""``full``: the decision-analysis graph over VOP viewpoints, with precomputed alternates (001 III-F).

The graph (``sos_py.plan``) is solved when a new candidate appears; after each visit the plan
state follows the branch of what happened (success or failure edges), so the next viewpoint is
the precomputed alternate. A look that rules an object out beyond the plan's model, or an
unreachable viewpoint, makes the mission plan again.
"""
from __future__ import annotations

import numpy as np

from ..phases import Phase
from .base import Strategy


class Full(Strategy):
    name = "full"

    def __init__(self, params):
        super().__init__(params)
        self.plan: _Plan | None = None

    def on_phase(self, phase) -> None:
        if phase in (Phase.RELAXED, Phase.SWEEP):   # other EPs: another graph
            self.plan = None

    def step(self, m, candidates, blobs_by_id) -> bool:
        sig = {b.id: tuple(sorted(m.similar(b))) for b in candidates}
        new = [i for i in sig if self.plan is None or i not in self.plan.signature]
        if self.plan is None or new:
            if self.plan is not None:
                m.emit("plan", f"new candidate(s) {', '.join(map(str, new))}: replanning")
            self.plan = self.solve(m, candidates) if candidates else None
        plan = self.plan
        if plan is None:
            return False
        v = plan.next()
        if v is None:
            self.plan = None
            return False
        self.visit(m, plan, v, blobs_by_id)
        return True

    def visit(self, m, plan, v, blobs_by_id) -> None:
        """One control of the plan, and the plan state after what happened there."""
        vp = plan.vps[v]
        m.emit("plan", f"control: viewpoint {v} for object(s) {', '.join(map(str, vp.object_ids))} "
               f"(P_s={vp.success_probability:.2f})", viewpoint=int(v))
        res = m.execute(m.places.visit_from_vop(vp, self.p.frames, approach=True), blobs_by_id)
        if not res and not any(m.beliefs.is_found(o) for o in vp.object_ids) and m.places.unreached(vp.pose):
            self.plan = None         # unreachable: plan again without it
            return
        if any(m.beliefs.ruled_out_for_all(o) for o in vp.object_ids):
            # what we saw there rules an object out beyond the plan's model (nothing there)
            self.plan = None
            return
        claimed = {f.object_id: f.query for f in m.found}
        if not plan.advance(v, {o: (claimed.get(o) if res.get(o) else None) for o in vp.object_ids}):
            self.plan = None
            return
        nxt = plan.next()
        if nxt is not None:
            m.emit("plan", f"following the precomputed alternate: viewpoint {nxt}", viewpoint=int(nxt))

    def solve(self, m, candidates):
        from sos_py.plan.model import Candidate, PlannerConfig, build_problem
        from sos_py.plan.model import Viewpoint as PV
        from sos_py.plan.paths import GridPathLengths
        from sos_py.plan.solver import BranchAndBound, Model
        m.emit("cvop", f"CVOPs and viewpoints of {len(candidates)} candidate(s)",
               candidates=[b.id for b in candidates])
        vps, _ = m.places.vop_viewpoints(candidates)
        if not vps:
            return None
        pcs = [Candidate(b.id, m.similar(b)) for b in candidates]
        pvs = [PV(i, (v.pose[0], v.pose[1]),
                  {int(o): {q: float(r) for q, r in v.rb_by_object[o].items() if q in m.remaining}
                   for o in v.object_ids})
               for i, v in enumerate(vps)]
        g = m.ports.grid()
        lengths = GridPathLengths(np.asarray(g.data), g.resolution, (g.origin_x, g.origin_y),
                                  inflation_radius_m=0.2, unknown_free=True, snap_radius_m=0.4)
        cfg = PlannerConfig(penalty_gain=self.p.planner_penalty_gain, horizon=self.p.planner_horizon)
        try:
            prob = build_problem(m.ports.robot_pose()[:2], pcs, pvs, lengths, cfg, queries=list(m.remaining))
        except ValueError as e:
            m.emit("plan", f"planner input rejected: {e}")
            return None
        if prob.n == 0:
            return None
        model = Model(prob)
        res = BranchAndBound(model).solve()
        plan = _Plan(model, res, vps, {b.id: tuple(sorted(m.similar(b))) for b in candidates})
        m.emit("plan", f"decision graph over {prob.n} viewpoints of {len(candidates)} candidate(s): "
               f"expected utility {res.utility:.4f}{'' if res.optimal else ' (anytime)'}, "
               f"first viewpoint {res.choose(plan.state)}", utility=float(res.utility),
               optimal=bool(res.optimal), n_viewpoints=prob.n, ms=float(res.stats.ms))
        m.ports.publish("plan", plan.summary())
        return plan


class _Plan:
    """The solved decision graph and where the mission is in it (precomputed alternates)."""

    def __init__(self, model, result, vps, signature):
        self.model, self.result, self.vps, self.signature = model, result, vps, signature
        self.state = model.start()
        self.obj_index = {oid: j for j, oid in enumerate(model.p.object_ids)}
        self.vp_index = {vid: i for i, vid in enumerate(model.p.vp_ids)}   # planner id -> index

    def next(self):
        if self.model.terminal(self.state):
            return None
        k = self.result.choose(self.state)
        if k is None:
            return None
        return self.model.p.vp_ids[k]

    def advance(self, vid: int, results: dict) -> bool:
        """Move the plan state by what happened at viewpoint ``vid``; False if it has no branch
        for it (the caller replans)."""
        k = self.vp_index.get(vid)
        if k is None:
            return False
        avail = {v: (d, outs) for v, d, outs in self.model.available(self.state)}
        if k not in avail:
            return False
        d, outs = avail[k]
        qi = {q: i for i, q in enumerate(self.model.p.queries)}
        want = {}
        for oid, q in results.items():
            j = self.obj_index.get(oid)
            if j is not None:
                want[j] = qi.get(q, -1) if q is not None else -1
        for o in outs:
            if all(want.get(j, -1) == q for j, q in o.label):
                self.state = self.model.step(self.state, k, d, o)
                return True
        return False

    def summary(self) -> dict:
        p = self.model.p
        chosen, s = [], self.model.start()
        for _ in range(len(p.vp_ids)):
            k = self.result.choose(s) if not self.model.terminal(s) else None
            if k is None:
                break
            chosen.append(int(p.vp_ids[k]))
            avail = {v: (d, outs) for v, d, outs in self.model.available(s)}
            if k not in avail:
                break
            d, outs = avail[k]
            best = max(outs, key=lambda o: o.prob if o.recognized else -1)
            s = self.model.step(s, k, d, best)
        return {"expected_utility": float(self.result.utility), "optimal": bool(self.result.optimal),
                "bound": float(self.result.bound), "chosen": chosen,
                "ms": float(self.result.stats.ms),
                "viewpoints": [{"id": int(v.id), "pose": list(v.pose), "objects": list(v.object_ids),
                                "p": float(v.success_probability)} for v in self.vps]}
