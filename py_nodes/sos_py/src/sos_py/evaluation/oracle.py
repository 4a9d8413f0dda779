"""``oracle``: knows which objects are the queries and where they are; visits the VOP's best
viewpoint of each in the shortest order. A lower bound on the path a search needs (evaluation
only: it reads ground truth through ``Ports.truth``)."""
from __future__ import annotations

import math
from itertools import permutations

from sos_py.mission.core import Visit
from sos_py.mission.model import Blob
from sos_py.mission.strategies.base import Strategy

MARGIN = 0.02   # VOP cells this close to the best are equally good (smoothing ties)
# beyond 2 m a small object gives fewer than direct_min_points points, and such a look claims
# only at p >= sparse_claim_probability
MAX_M = 2.0
MIN_M = 1.0     # closer, a small object is at the image's lower edge
LOOKS = 6       # viewpoints tried per query


class Oracle(Strategy):
    name = "oracle"
    uses_far_guess = False

    def search(self, m) -> tuple[str, str]:
        truth = {}
        for cls, x, y, yaw in m.ports.truth():
            if cls in m.remaining and cls not in truth:
                truth[cls] = (x, y, yaw)
        tour = _Tour(m, truth)
        order = tour.order()
        for q in order:
            self.find(m, tour, q)
        if m.remaining:      # a lower bound on distance does not explore
            return "exhausted", "the oracle's viewpoints did not recognise every query"
        return "exhausted", "nothing left to look at"

    def find(self, m, tour, q) -> None:
        x, y, _ = tour.truth[q]
        tried = []
        for k in range(LOOKS):
            if q not in m.remaining or m.stop():
                return
            tour.fields.clear()     # the map and the robot have moved
            occ = m.places.occupancy()
            poses = tour.best_poses(q, tried, occ)
            if not poses:
                return
            vp, _ = tour.nearest(m.ports.robot_pose()[:2], poses, occ)
            tried.append(vp[:2])
            oid = -(m.queries.index(q) + 1)   # truth objects have no track id
            m.execute(Visit([oid], vp, [], self.p.frames, {oid: {q: float(m.vops[q].p.max())}},
                            f"oracle view {k} of {q}"), {oid: Blob(oid, x, y)})


class _Tour:
    def __init__(self, m, truth):
        from sos_py.vop.viewpoints import ViewChecker, ViewpointParams
        self.m, self.truth = m, truth
        self.sight = ViewChecker(m.vp_params or ViewpointParams())
        self.fields = {}

    def best_poses(self, q, tried, occ):
        """The VOP's best cells around the true object that are free and in sight on the current
        map (it grows as the robot drives: a cell behind a wall drops out once the wall is seen),
        away from the poses already ``tried``. Many cells tie for the best (the recognizer is
        good from most angles): all of them, for the tour to choose."""
        x, y, yaw = self.truth[q]
        free = occ.free_mask(0.25)
        vop = self.m.vops[q]
        cells = sorted(((float(vop.p[i, j]), float(a), float(dd))
                        for i, a in enumerate(vop.angle_centres_deg())
                        for j, dd in enumerate(vop.distance_centres_m()) if MIN_M <= dd <= MAX_M),
                       key=lambda t: -t[0])
        out, top = [], None
        for p, a, dd in cells:
            if top is not None and p < top - MARGIN:
                break
            th = yaw + math.radians(a)
            vx, vy = x + dd * math.cos(th), y + dd * math.sin(th)
            r, c = occ.spec.world_to_cell(vx, vy)
            if not (occ.spec.inside(r, c) and free[int(r), int(c)]):
                continue
            if any(math.hypot(vx - px, vy - py) < 0.3 for px, py in tried):
                continue
            if self.sight.clear((vx, vy), (x, y), occ):
                top = p if top is None else top
                out.append((vx, vy, math.atan2(y - vy, x - vx)))
        return out

    def nearest(self, frm, poses, occ):
        """The pose of ``poses`` with the shortest path from ``frm``, and that length."""
        key = (round(frm[0], 2), round(frm[1], 2))
        if key not in self.fields:
            self.fields[key] = self.m.places.lengths_from(frm, occ)
        best = min(poses, key=lambda v: self.fields[key](v[0], v[1]))
        return best, self.fields[key](best[0], best[1])

    def order(self) -> list:
        """The queries in the order of the shortest tour through their best viewpoints."""
        occ = self.m.places.occupancy()
        cells = {q: self.best_poses(q, [], occ) for q in self.truth}
        order = [q for q in self.truth if cells[q]]
        pose = self.m.ports.robot_pose()
        best, best_len = order, math.inf
        for perm in permutations(order):
            L, at = 0.0, pose[:2]
            for q in perm:
                v, d = self.nearest(at, cells[q], occ)
                L, at = L + d, v[:2]
            if L < best_len:
                best, best_len = list(perm), L
        self.m.emit("plan", f"oracle tour {' -> '.join(best)} ({best_len:.1f} m through the best "
                    f"viewpoints)", tour=best)
        return best
