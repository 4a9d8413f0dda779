"""Where the robot can look from: the map as an occupancy grid, path lengths over it, simple and
VOP viewpoints of blobs (001 III-D), and the goals the navigator could not reach."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .phases import Phase


class Places:
    def __init__(self, m):
        self.m = m
        self.failed_goals: list[tuple[float, float]] = []

    # ------------------------------------------------------------------ the map
    def occupancy(self, optimistic: bool = True):
        """The map as a vop OccupancyGrid; unknown cells count as free when ``optimistic``
        (viewpoints beyond the mapped area; the navigator replans when they turn out blocked)."""
        from sos_py.vop.cvop import GridSpec, OccupancyGrid
        g = self.m.ports.grid()
        data = np.asarray(g.data).copy()
        if optimistic:
            data[data < 0] = 0
        spec = GridSpec(g.resolution, data.shape[1], data.shape[0], g.origin_x, g.origin_y)
        return OccupancyGrid(spec, data)

    def lengths_from_robot(self):
        return self.lengths_from(self.m.ports.robot_pose()[:2])

    def lengths_from(self, xy, occ=None):
        """Path length (m) over the map from ``xy`` to a point; straight lines when ``xy`` is
        outside the map, a penalised straight line to a point no path reaches."""
        from sos_py.vop.viewpoints import path_lengths_from
        occ = occ if occ is not None else self.occupancy()
        free = occ.free_mask(0.2)
        try:
            field_ = path_lengths_from(free, occ.spec, xy)
        except Exception:  # noqa: BLE001 - outside the map: straight lines
            field_ = None

        def length(x, y):
            if field_ is None:
                return math.hypot(x - xy[0], y - xy[1])
            r, c = occ.spec.world_to_cell(x, y)
            if not occ.spec.inside(r, c):
                return math.inf
            d = float(field_[int(r), int(c)])
            return d if math.isfinite(d) else 3.0 * math.hypot(x - xy[0], y - xy[1]) + 10.0
        return length

    # ------------------------------------------------------------------ goals
    def blocked_goal(self, x, y) -> bool:
        return any(math.hypot(x - a, y - b) < 0.25 for a, b in self.failed_goals)

    def unreached(self, visit_pose) -> bool:
        """The navigator refused or failed this visit's goal (``Mission.execute`` recorded it)."""
        return (float(visit_pose[0]), float(visit_pose[1])) in self.failed_goals

    # ------------------------------------------------------------------ viewpoints
    def simple_viewpoint(self, b, angle: float | None) -> tuple | None:
        """A pose ``view_distance`` from the blob, facing it, on a free cell; ``angle`` is the
        map-frame direction blob -> robot to try first (None: from where the robot is)."""
        occ = self.occupancy()
        free = occ.free_mask(0.25)
        rx, ry, _ = self.m.ports.robot_pose()
        a0 = math.atan2(ry - b.y, rx - b.x) if angle is None else angle
        d = self.m.p.view_distance_m
        for k in range(0, 13):
            a = a0 + (k + 1) // 2 * (1 if k % 2 else -1) * math.radians(20)
            x, y = b.x + d * math.cos(a), b.y + d * math.sin(a)
            r, c = occ.spec.world_to_cell(x, y)
            if occ.spec.inside(r, c) and free[int(r), int(c)] and not self.blocked_goal(x, y):
                return (x, y, math.atan2(b.y - y, b.x - x))
        return None

    def vop_blob(self, b, sim: dict):
        from sos_py.vop.cvop import Blob as VBlob
        from sos_py.vop.cvop import QueryBelief
        beliefs = []
        for q, e in sim.items():
            bins = np.degrees(np.asarray(b.yaw_bins.get(q, []), float))
            bel = np.asarray(b.yaw_belief.get(q, []), float)
            beliefs.append(QueryBelief(q, float(e), math.degrees(b.yaw.get(q, 0.0)), bins, bel))
        return VBlob(int(b.id), float(b.x), float(b.y), beliefs, float(b.sigma_m))

    def vop_viewpoints(self, blobs, joint: bool = True):
        """VOP viewpoints (001 III-D) of the candidate blobs, or [] when none can be made."""
        from sos_py.vop.viewpoints import ViewpointParams, plan_viewpoints
        m = self.m
        vb = [self.vop_blob(b, m.similar(b)) for b in blobs]
        vb = [x for x in vb if x.beliefs]
        if not vb:
            return [], {}
        params = m.vp_params or ViewpointParams()
        params = replace(params, joint=joint and params.joint, ep_min=min(params.ep_min, m.ep_threshold()))
        if Phase.RELAXED in m.phases:    # CVOPs are EP-weighted: low-EP blobs have only low potentials
            params = replace(params, high_abs=0.0)
        try:
            vps, cvops = plan_viewpoints(vb, m.vops, self.occupancy(), m.ports.robot_pose(), params)
        except Exception as e:  # noqa: BLE001 - the planner says why; the mission goes on
            m.emit("cvop", f"viewpoint planning failed: {e}")
            return [], {}
        vps = [v for v in vps if not self.blocked_goal(v.pose[0], v.pose[1])]
        m.ports.publish("cvops", cvops)
        m.ports.publish("viewpoints", vps)
        return vps, cvops

    def visit_from_vop(self, v, frames: int, approach: bool):
        """With ``approach``, start at the viewpoint and register frames along its trajectory;
        without, one cloud from the trajectory's end (the highest potential: 001 case 3)."""
        from .core import Visit
        rb = {int(o): dict(r) for o, r in v.rb_by_object.items()}
        app = list(v.approach) if approach else []
        pose = tuple(v.pose) if approach or not v.approach else tuple(v.approach[-1])
        return Visit([int(o) for o in v.object_ids], pose, app, frames, rb, f"viewpoint {v.id}")
