"""The search mission loop (002 III steps 1-5, 000 3.2 and 4.4, 001 III-A), ROS-free.

One loop for every strategy; a strategy only decides *where to look next*:

    sense (far detections + beliefs, map)
      -> direct recognition of blobs with C_s >= C_t depth points (002 step 2)
      -> candidates: blobs whose EP for a query still to find is >= the threshold (001 III-A)
      -> viewpoints (simple, or from CVOPs, 001 III-D) -> next control (nearest / decision graph /
         POUCT / oracle tour)
      -> navigate -> approach along the trajectory registering frames -> recognize
      -> update: a success claims the query; a failure lowers the object's EP by Bayes' rule
         with the viewpoint's recognition rate (000 3.6)
      -> the decision graph's precomputed alternate, or a new plan when a new candidate appears
      -> explore when nothing is promising: a finite step towards unresolved blobs (002 step 5)
         or the closest frontier (000 4.4)
    until every query is found, the budget is spent, nothing is left, or cancel().
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .model import (Blob, Event, Found, MissionInputError, MissionParams, MissionResult, Ports, Recognition, validate_request)

FAR_GUESS = {"gmm", "gmm_vop", "multiview", "full", "pomdp"}
VOP_STRATEGIES = {"gmm_vop", "multiview", "full", "pomdp", "oracle"}


@dataclass
class Visit:
    """Where to look next: a pose (and an approach trajectory) serving some objects."""
    object_ids: list
    pose: tuple
    approach: list = field(default_factory=list)
    frames: int = 1
    rb: dict = field(default_factory=dict)     # object id -> {query: P(recognised | it is q)}
    label: str = ""
    vp_index: int | None = None               # index into the planner's viewpoint list


class Cancelled(Exception):
    pass


class RecognizerDown(Exception):
    """The near recognizer failed ``max_recognizer_failures`` times in a row."""


class Mission:
    """One search mission. ``run()`` blocks until it ends; ``cancel()`` may come from any thread.

    ``vops``: VOP per object class (sos_py.vop.vop.Vop) for the VOP strategies; ``on_event``
    gets an ``Event`` at every phase change.
    """

    def __init__(self, ports: Ports, queries, params: MissionParams | None = None, vops=None,
                 vp_params=None, on_event: Callable[[Event], None] | None = None):
        self.p = params or MissionParams()
        self.ports = ports
        self.queries = validate_request(queries, ports.known_objects(), self.p)
        self.vops = dict(vops or {})
        if self.p.strategy in VOP_STRATEGIES:
            missing = [q for q in self.queries if q not in self.vops]
            if missing:
                raise MissionInputError(f"strategy '{self.p.strategy}' needs a VOP for "
                                        f"{', '.join(missing)}")
        self.vp_params = vp_params
        self.on_event = on_event
        self.rng = np.random.default_rng(self.p.seed)
        self._cancel = threading.Event()
        self.remaining = list(self.queries)
        self.found: list[Found] = []
        self.found_objects: set[int] = set()
        self.fail_factor: dict[tuple[int, str], float] = {}
        self.ruled_out: dict[int, set] = {}
        # id -> (points, probability, sparse) of the look that ruled it out
        self.ruled_out_by: dict[int, tuple[int, float, bool]] = {}
        self.checked: set[int] = set()          # objects looked at once (simple strategies)
        self.direct_done: set[int] = set()
        self.direct_blind: dict[int, tuple[int, int]] = {}   # id -> (n_views then, empty looks)
        self.stepped: dict[int, int] = {}
        self._step_target: int | None = None    # the unresolved blob the last finite step went for
        self.failed_goals: list[tuple[float, float]] = []
        self.events: list[Event] = []
        self.visits: list[dict] = []
        self.n_recognitions = 0
        self.n_viewpoints = 0
        self.phase = ""
        self.relaxed = False        # nothing left at the EP threshold: the fallback threshold
        self._plan = None
        self._explorer = None
        self.covering = False       # map explored: frontiers of the floor not searched near
        self._coverage = None       # floor the camera saw from near enough (nav.coverage)
        self._views_seen = 0
        self._structure_seen: set[int] = set()
        self.near_hint: dict[tuple[int, str], float] = {}   # direct looks disagreeing with far
        self.seen_close: set[int] = set()   # objects recognised from a clear cloud at least once
        self.sweep = False                  # the last pass over blobs never seen up close
        self.recognizer_failures = 0

    # ------------------------------------------------------------------ control
    def cancel(self) -> None:
        self._cancel.set()

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    def over_budget(self) -> str:
        if self.p.budget_m > 0 and self.ports.distance_travelled() >= self.p.budget_m:
            return f"path budget of {self.p.budget_m:g} m spent"
        if self.p.budget_s > 0 and self.ports.time() >= self.p.budget_s:
            return f"time budget of {self.p.budget_s:g} s spent"
        return ""

    def _stop(self) -> bool:
        return self.cancelled or bool(self.over_budget())

    def emit(self, phase: str, message: str, **data) -> None:
        self.phase = phase
        ev = Event(phase, message, float(self.ports.time()), float(self.ports.distance_travelled()),
                   data)
        self.events.append(ev)
        if self.on_event:
            self.on_event(ev)

    # ------------------------------------------------------------------ beliefs
    def ep(self, blob: Blob, q: str) -> float:
        """EP of blob for q after our own recognition failures (Bayes, 000 3.6)."""
        if blob.id in self.found_objects or q in self.ruled_out.get(blob.id, ()):
            return 0.0
        if self.p.strategy in FAR_GUESS:
            ep0 = max(float(blob.eps.get(q, 0.0)), self.near_hint.get((blob.id, q), 0.0))
            if self.sweep and blob.id not in self.seen_close:
                ep0 = max(ep0, self.p.sweep_ep)   # last pass: what was never seen up close
            # every query is there once: a blob that looked like a query found elsewhere is
            # not that one, so its belief goes to what is left
            gone = sum(float(blob.eps.get(f.query, 0.0)) for f in self.found)
            if gone > 0:
                ep0 = min(1.0, ep0 / max(1e-6, 1.0 - min(gone, 0.999)))
        else:
            ep0 = 1.0 / max(1, len(self.remaining))   # no far guess: every object may be anything
        f = self.fail_factor.get((blob.id, q), 1.0)
        den = ep0 * f + (1.0 - ep0)
        return ep0 * f / den if den > 0 else 0.0

    def similar(self, blob: Blob) -> dict[str, float]:
        """S_q^v with EPs: the queries still to find this blob may be."""
        out = {q: self.ep(blob, q) for q in self.remaining}
        th = self.p.fallback_ep_threshold if self.relaxed else self.p.ep_threshold
        return {q: e for q, e in out.items() if e >= th}

    def on_structure(self, blobs: list[Blob]) -> set[int]:
        """Blobs lying on a mapped wall or piece of furniture: the foot of a wall passes the
        floor segmenter's test from far, but a small object cannot be inside a large obstacle.
        A connected run of occupied cells longer than ``structure_min_m`` is structure."""
        from scipy import ndimage
        g = self.ports.grid()
        occ = np.asarray(g.data) >= 50
        if not occ.any() or not blobs:
            return set()
        lab, n = ndimage.label(occ, structure=np.ones((3, 3), bool))
        big = np.zeros(n + 1, bool)
        for k, sl in enumerate(ndimage.find_objects(lab), start=1):
            if sl is None:
                continue
            ext = max(sl[0].stop - sl[0].start, sl[1].stop - sl[1].start) * g.resolution
            big[k] = ext >= self.p.structure_min_m
        r = max(1, int(round(self.p.structure_margin_m / g.resolution)))
        out = set()
        for b in blobs:
            row, col = g.to_cell(b.x, b.y)
            r0, r1 = max(0, row - r), min(occ.shape[0], row + r + 1)
            c0, c1 = max(0, col - r), min(occ.shape[1], col + r + 1)
            if r0 < r1 and c0 < c1 and big[lab[r0:r1, c0:c1]].any():
                out.add(b.id)
        return out

    def candidates(self, blobs: list[Blob], structure: set[int] | None = None) -> list[Blob]:
        out = []
        if structure is None:
            structure = self.on_structure(blobs)
        if structure - self._structure_seen:
            self.emit("guess", f"object(s) {', '.join(map(str, sorted(structure - self._structure_seen)))} "
                      f"lie on a mapped wall or furniture: not candidates")
            self._structure_seen |= structure
        for b in blobs:
            if b.id in self.found_objects or b.n_views < self.p.min_blob_views or b.id in structure:
                continue
            if self.p.strategy in FAR_GUESS:
                if self.similar(b):
                    out.append(b)
            elif b.id not in self.checked:
                out.append(b)
        return out

    def _register(self, obj: int, xy, rec: Recognition, rb: dict, how: str, pose) -> bool:
        """Claim a find or update the object's belief after a failure. True on a find."""
        if rec.failed:
            # the recognizer could not run: no evidence; after a few in a row the mission
            # stops instead of driving around without a recognizer
            self.recognizer_failures += 1
            self.direct_done.discard(int(obj))
            self.emit("recognize", f"object {obj}: the near recognizer failed ({rec.message}); "
                      f"no belief update ({self.recognizer_failures} in a row)", object_id=int(obj),
                      found=False, error=rec.message)
            if self.recognizer_failures >= self.p.max_recognizer_failures:
                raise RecognizerDown(rec.message)
            return False
        self.recognizer_failures = 0
        self.n_recognitions += 1
        sparse = rec.n_points < self.p.direct_min_points
        if not sparse:
            self.seen_close.add(int(obj))
        visit = {"object_id": int(obj), "xy": [float(xy[0]), float(xy[1])],
                 "pose": [float(v) for v in pose], "label": rec.label, "prob": float(rec.probability),
                 "n_points": int(rec.n_points), "frames": int(rec.frames), "how": how,
                 "queries": list(self.remaining), "found": False}
        named = rec.label in self.remaining and rec.probability >= self.p.accept_probability
        few = rec.n_points < self.p.claim_min_points
        unsure = sparse and rec.probability < self.p.sparse_claim_probability
        if named and (few or unsure):
            # no claim from a handful of points: 18 points 1 m from any object once read as
            # the cookie pack at p = 0.95; nor from a few hundred unless sure: a joint viewpoint
            # sees its second object from 2.5-3 m, and 192 and 238 points of a soda can read as
            # the shampoo bottle at p = 0.88 and 0.90 were false claims. The blob stays a
            # candidate for it (the failure update below still applies, so it is not visited
            # for ever)
            self._hint(int(obj), rec.label, rec.probability, f"only {rec.n_points} points"
                       + ("" if few else f" at p < {self.p.sparse_claim_probability:g}"))
        elif named:
            q = rec.label
            pos = rec.xy if rec.xy is not None else xy
            self.found.append(Found(q, int(obj), float(pos[0]), float(pos[1]), float(rec.probability),
                                    how, float(self.ports.distance_travelled()), float(self.ports.time())))
            self.remaining.remove(q)
            self.found_objects.add(int(obj))
            visit["found"] = True
            self.visits.append(visit)
            self.emit("recognize", f"found {q} (object {obj}, p={rec.probability:.2f}) at "
                      f"({pos[0]:.2f}, {pos[1]:.2f})", object_id=int(obj), query=q,
                      probability=float(rec.probability), found=True)
            return True
        for q in self.remaining:
            r = float(rb.get(q, self.p.direct_failure_rb)) if isinstance(rb, dict) else float(rb)
            self.fail_factor[(obj, q)] = self.fail_factor.get((obj, q), 1.0) * max(1e-3, 1.0 - r)
        # a sparse cloud rules a query out only when the answer is sure: a viewpoint serving two
        # blobs may see one of them from 2 m, and 171 points of a tool pack read as a juice box
        # at p = 0.72 (a variant lost its tool pack that way), while a glue stick read at
        # p = 0.98 from as few points, left in, was visited three times
        sure = self.p.sparse_rule_out_probability if sparse else self.p.accept_probability
        if how == "direct" and rec.n_points < self.p.ct_points:
            # the direct branch is for C_s >= C_t; from where the robot stopped the cloud had
            # fewer (160 points of a cookie pack read as a shampoo bottle at p = 0.93 lost it
            # for good): the failure update below still applies, a rule-out does not
            sure = math.inf
        if rec.label is not None and rec.label not in self.remaining and rec.probability >= sure:
            # confidently something else: not any query still to find
            self.ruled_out.setdefault(obj, set()).update(self.remaining)
            self.ruled_out_by[int(obj)] = (int(rec.n_points), float(rec.probability), sparse)
        elif how == "viewpoint" and rec.label is None and rec.n_points == 0:
            # from a viewpoint planned to see it, not one return near the blob: nothing is there
            self.ruled_out.setdefault(obj, set()).update(self.queries)
        self.visits.append(visit)
        if named:
            return False
        what = f"{rec.label} p={rec.probability:.2f}" if rec.label else (rec.message or "nothing")
        self.emit("recognize", f"object {obj}: not a query still to find ({what})",
                  object_id=int(obj), label=rec.label, probability=float(rec.probability), found=False)
        return False

    def _hint(self, obj: int, q: str, probability: float, why: str, clear: bool = False) -> None:
        """A look that names q but is no claim: the blob becomes a candidate for q, to be
        confirmed from a planned viewpoint. A ``clear`` look (not sparse) outweighs the failed
        looks before it: else their failure factor keeps the EP under the threshold and the
        blob is never confirmed (a cookie pack read as a shampoo bottle at p = 0.61 from a
        viewpoint, then as the cookie pack at p = 0.97 from 814 points, was left for 35 m)."""
        self.near_hint[(obj, q)] = max(self.near_hint.get((obj, q), 0.0), float(probability))
        if clear:
            self.fail_factor.pop((obj, q), None)
        self.emit("recognize", f"object {obj} looks like {q} (p={probability:.2f}, {why}): not a claim, "
                  f"a candidate to confirm from a viewpoint",
                  object_id=obj, label=q, probability=float(probability), found=False)

    # ------------------------------------------------------------------ perception steps
    def sense(self) -> list[Blob]:
        blobs = self.ports.blobs()
        self.ports.publish("blobs", [(b, self.similar(b)) for b in blobs])
        return blobs

    def direct_recognitions(self, blobs: list[Blob], structure: set[int] | None = None) -> None:
        """002 III step 2: a blob with a clear cloud (C_s >= C_t) is recognised where it is."""
        if self.p.strategy == "oracle":
            return
        if structure is None:
            structure = self.on_structure(blobs)
        for b in blobs:
            if not self.remaining or self._stop():
                return
            if b.id in self.direct_done or b.id in self.found_objects or b.id in structure:
                continue
            if b.id in self.direct_blind and (b.n_views <= self.direct_blind[b.id][0]
                                              or self.direct_blind[b.id][1] >= 3):
                continue    # the last look saw nothing there: again only after a new view
            if b.n_depth_points < self.p.ct_points or b.n_views < self.p.min_blob_views:
                continue
            rx, ry, _ = self.ports.robot_pose()
            if math.hypot(b.x - rx, b.y - ry) < self.p.direct_min_m:
                continue    # inside the camera's blind zone now: later, from further away
            # no EP gate: a direct look costs no travel, and a far guess made from 4-6 m can
            # give the query itself a low EP (look-alikes); a low-EP blob left unread is lost
            self.direct_done.add(b.id)
            self.emit("recognize_direct", f"object {b.id} has {b.n_depth_points} depth points "
                      f">= C_t={self.p.ct_points}: recognising from the current cloud",
                      object_id=b.id)
            rec = self.ports.recognize(b.id, (b.x, b.y), list(self.remaining))
            if not rec.failed and rec.label is None and rec.n_points == 0:
                # C_s came from the blob's latest detection, made on the way; from where the
                # robot stopped the position has no return at all (beyond depth range, or
                # hidden): that is no evidence about the object, not a failed recognition
                self.direct_done.discard(b.id)
                self.direct_blind[b.id] = (b.n_views, self.direct_blind.get(b.id, (0, 0))[1] + 1)
                self.emit("recognize", f"object {b.id}: no depth returns there from here "
                          f"({rec.message}); no belief update", object_id=b.id, found=False)
                continue
            rb = {q: self.p.direct_failure_rb for q in self.remaining}
            q = rec.label
            sparse = rec.n_points < self.p.direct_min_points
            by = self.ruled_out_by.get(b.id)
            if (q in self.remaining and not sparse and not rec.failed
                    and rec.probability >= self.p.accept_probability
                    and q in self.ruled_out.get(b.id, ()) and by is not None
                    and ((by[2] and rec.n_points > by[0]) or rec.probability > by[1])):
                # a look ruled the blob out, a clearer or surer one names a query: it wins (250
                # points of a tool pack read as a soap bar at p = 0.95 lost it, though 1033 points
                # from the next stop read it as the tool pack; 1175 points of a cookie pack read
                # as the shampoo bottle, found before, at p = 0.61, then 814 as the cookie pack
                # at p = 0.97)
                self.ruled_out[b.id].discard(q)
                del self.ruled_out_by[b.id]
                self.emit("recognize", f"object {b.id}: {rec.n_points} points read as {q} at "
                          f"p={rec.probability:.2f}, against {by[0]} at p={by[1]:.2f} that ruled it "
                          f"out: a candidate for {q} again", object_id=b.id, label=q, found=False)
            if (q in self.remaining and rec.probability >= self.p.accept_probability and not rec.failed
                    and (sparse or (self.p.strategy in FAR_GUESS and self.ep(b, q) < self.p.ep_threshold))):
                # one sparse look, or one that contradicts the far guess, is not a claim: the
                # blob becomes a candidate for q, to be confirmed from a planned viewpoint
                self.n_recognitions += 1
                self._hint(b.id, q, rec.probability,
                           f"only {rec.n_points} points" if sparse else "against the far guess",
                           clear=not sparse)
                continue
            found = self._register(b.id, (b.x, b.y), rec, rb, "direct", self.ports.robot_pose())
            if self.p.strategy not in FAR_GUESS:
                self.checked.add(b.id)
            elif not found and not rec.failed:
                # a look from afar that gives a query real weight ("a tool box, or the tool
                # pack") makes the blob a candidate whatever the far guess said: go closer
                for q2 in self.remaining:
                    pq = float(rec.probabilities.get(q2, 0.0))
                    if pq >= self.p.hint_probability and q2 not in self.ruled_out.get(b.id, ()):
                        self.near_hint[(b.id, q2)] = max(self.near_hint.get((b.id, q2), 0.0), pq)

    # ------------------------------------------------------------------ geometry helpers
    def _occupancy(self, optimistic: bool = True):
        """The map as a vop OccupancyGrid; unknown cells count as free when ``optimistic``
        (viewpoints beyond the mapped area; the navigator replans when they turn out blocked)."""
        from sos_py.vop.cvop import GridSpec, OccupancyGrid
        g = self.ports.grid()
        data = np.asarray(g.data).copy()
        if optimistic:
            data[data < 0] = 0
        spec = GridSpec(g.resolution, data.shape[1], data.shape[0], g.origin_x, g.origin_y)
        return OccupancyGrid(spec, data)

    def _lengths_from_robot(self):
        return self._lengths_from(self.ports.robot_pose()[:2])

    def _lengths_from(self, xy, occ=None):
        """Path length (m) over the map from ``xy`` to a point; straight lines when ``xy`` is
        outside the map, a penalised straight line to a point no path reaches."""
        from sos_py.vop.viewpoints import path_lengths_from
        occ = occ if occ is not None else self._occupancy()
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

    def _blocked_goal(self, x, y) -> bool:
        return any(math.hypot(x - a, y - b) < 0.25 for a, b in self.failed_goals)

    def _unreached(self, visit_pose) -> bool:
        """The navigator refused or failed this visit's goal (``execute`` recorded it)."""
        return (float(visit_pose[0]), float(visit_pose[1])) in self.failed_goals

    def simple_viewpoint(self, b: Blob, angle: float | None) -> tuple | None:
        """A pose ``view_distance`` from the blob, facing it, on a free cell; ``angle`` is the
        map-frame direction blob -> robot to try first (None: from where the robot is)."""
        occ = self._occupancy()
        free = occ.free_mask(0.25)
        rx, ry, _ = self.ports.robot_pose()
        a0 = math.atan2(ry - b.y, rx - b.x) if angle is None else angle
        d = self.p.view_distance_m
        for k in range(0, 13):
            a = a0 + (k + 1) // 2 * (1 if k % 2 else -1) * math.radians(20)
            x, y = b.x + d * math.cos(a), b.y + d * math.sin(a)
            r, c = occ.spec.world_to_cell(x, y)
            if occ.spec.inside(r, c) and free[int(r), int(c)] and not self._blocked_goal(x, y):
                return (x, y, math.atan2(b.y - y, b.x - x))
        return None

    def vop_blob(self, b: Blob, sim: dict):
        from sos_py.vop.cvop import Blob as VBlob
        from sos_py.vop.cvop import QueryBelief
        beliefs = []
        for q, e in sim.items():
            bins = np.asarray(b.yaw_bins_deg.get(q, []), float)
            bel = np.asarray(b.yaw_belief.get(q, []), float)
            beliefs.append(QueryBelief(q, float(e), float(b.yaw_deg.get(q, 0.0)), bins, bel))
        return VBlob(int(b.id), float(b.x), float(b.y), beliefs, float(b.sigma_m))

    def vop_viewpoints(self, blobs: list[Blob], joint: bool = True):
        """VOP viewpoints (001 III-D) of the candidate blobs, or [] when none can be made."""
        from dataclasses import replace

        from sos_py.vop.viewpoints import ViewpointParams, plan_viewpoints
        vb = [self.vop_blob(b, self.similar(b)) for b in blobs]
        vb = [x for x in vb if x.beliefs]
        if not vb:
            return [], {}
        params = self.vp_params or ViewpointParams()
        th = self.p.fallback_ep_threshold if self.relaxed else self.p.ep_threshold
        params = replace(params, joint=joint and params.joint, ep_min=min(params.ep_min, th))
        if self.relaxed:    # CVOPs are EP-weighted: low-EP blobs have only low potentials
            params = replace(params, high_abs=0.0)
        try:
            vps, cvops = plan_viewpoints(vb, self.vops, self._occupancy(), self.ports.robot_pose(),
                                         params)
        except Exception as e:  # noqa: BLE001 - the planner says why; the mission goes on
            self.emit("cvop", f"viewpoint planning failed: {e}")
            return [], {}
        vps = [v for v in vps if not self._blocked_goal(v.pose[0], v.pose[1])]
        self.ports.publish("cvops", cvops)
        self.ports.publish("viewpoints", vps)
        return vps, cvops

    def visit_from_vop(self, v, frames: int, approach: bool) -> Visit:
        """With ``approach``, start at the viewpoint and register frames along its trajectory;
        without, one cloud from the trajectory's end (the highest potential: 001 case 3)."""
        rb = {int(o): dict(r) for o, r in v.rb_by_object.items()}
        app = list(v.approach) if approach else []
        pose = tuple(v.pose) if approach or not v.approach else tuple(v.approach[-1])
        return Visit([int(o) for o in v.object_ids], pose, app, frames, rb, f"viewpoint {v.id}")

    # ------------------------------------------------------------------ acting
    def execute(self, visit: Visit, blobs_by_id: dict) -> dict[int, bool]:
        """Go, approach, recognise every served object; returns object id -> found."""
        self.n_viewpoints += 1
        x, y, yaw = visit.pose
        self.emit("navigate", f"to {visit.label or 'viewpoint'} at ({x:.2f}, {y:.2f}) for object(s) "
                  f"{', '.join(map(str, visit.object_ids))}", goal=[x, y, yaw],
                  object_ids=visit.object_ids)
        nav = self.ports.navigate_to(visit.pose, self._stop)
        if self.cancelled:
            raise Cancelled()
        if not nav.ok:
            self.failed_goals.append((x, y))
            self.emit("navigate", f"could not reach ({x:.2f}, {y:.2f}): {nav.message}")
            return {}
        if visit.approach and len(visit.approach) > 1:
            self.emit("approach", f"approach along {len(visit.approach)} poses registering "
                      f"{visit.frames} frames", poses=[list(p) for p in visit.approach])
            self.ports.approach(visit.approach, visit.frames, self._stop)
            if self.cancelled:
                raise Cancelled()
        out = {}
        for obj in visit.object_ids:
            b = blobs_by_id.get(obj)
            xy = (b.x, b.y) if b is not None else visit.pose[:2]
            if obj in self.found_objects or not self.remaining:
                continue
            self.emit("recognize", f"recognising object {obj} as one of {', '.join(self.remaining)}",
                      object_id=int(obj))
            rec = self.ports.recognize(obj, xy, list(self.remaining))
            out[obj] = self._register(obj, xy, rec, visit.rb.get(obj, {}), "viewpoint",
                                      self.ports.robot_pose())
            if self.p.strategy not in FAR_GUESS:
                self.checked.add(obj)
        return out

    def explore(self, blobs: list[Blob]) -> bool:
        """Nothing promising: a finite step towards an unresolved blob, else the closest
        frontier. False when there is nowhere left to go."""
        from sos_py.nav.explore import Explorer
        pose = self.ports.robot_pose()
        unresolved = []
        for b in blobs:
            if b.id in self.found_objects or b.id in self.checked or self.stepped.get(b.id, 0) >= 2:
                continue
            if b.n_views >= self.p.unresolved_views and b.distance_m < 3.5:
                continue
            if self.p.strategy in FAR_GUESS and b.eps and max(self.ep(b, q) for q in self.remaining) < 0.05:
                continue
            d = math.hypot(b.x - pose[0], b.y - pose[1])
            if d > 2.5:
                unresolved.append((d, b))
        if unresolved:
            # keep stepping towards the last target while it is unresolved: the closest one
            # changes with every step, and the robot zig-zagged between two (22, 5, 22, 5)
            last = [t for t in unresolved if t[1].id == self._step_target]
            d, b = last[0] if last else min(unresolved, key=lambda t: t[0])
            self._step_target = b.id
            self.stepped[b.id] = self.stepped.get(b.id, 0) + 1
            s = min(self.p.step_m, d - 2.0)
            ux, uy = (b.x - pose[0]) / d, (b.y - pose[1]) / d
            goal = (pose[0] + s * ux, pose[1] + s * uy, math.atan2(uy, ux))
            self.emit("explore", f"nothing promising: a {s:.1f} m step towards unresolved object "
                      f"{b.id} ({d:.1f} m away)", goal=list(goal))
            before = self.ports.distance_travelled()
            nav = self.ports.navigate_to(goal, self._stop)
            if nav.ok or self.ports.distance_travelled() - before > 0.2:
                return True
        if self._explorer is None:
            self._explorer = Explorer()
        self._explorer.mark_visited(pose[0], pose[1])
        grid, covered = self.ports.grid(), ""
        if self.covering and grid is not None:
            # the map is free as far as depth reaches; a search has covered only what it saw near
            from sos_py.nav.coverage import CoverageParams, SearchCoverage
            if self._coverage is None:
                self._coverage = SearchCoverage(CoverageParams(range_m=self.p.coverage_range_m))
            views = self.ports.views()
            self._coverage.add_views(grid, views[self._views_seen:])
            self._views_seen = len(views)
            covered = f" ({self._coverage.fraction(grid):.0%} of the free floor searched)"
            grid = self._coverage.masked(grid)
        goal = None
        # the depth shadows behind small objects are frontiers too; a search skips them until
        # nothing longer is left (then they may hide an object after all)
        for n in (self.p.frontier_min_cells, min(8, self.p.frontier_min_cells)):
            self._explorer.params.min_size = n
            goal, _ = self._explorer.next_goal(grid, pose)
            if goal is not None:
                break
        if goal is None:
            return False
        self.emit("explore", f"closest frontier: view pose ({goal.x:.2f}, {goal.y:.2f}){covered}",
                  goal=[goal.x, goal.y, goal.yaw])
        self.ports.navigate_to((goal.x, goal.y, goal.yaw), self._stop)
        return True   # the explorer blacklists the frontier: the next call picks another

    def look_around(self) -> None:
        """A turn on the spot before the first decision: the far detector sees the whole room
        around the start for no path length (the camera sees 57 degrees of it at a time)."""
        x, y, yaw = self.ports.robot_pose()
        self.emit("explore", "looking around from the start", look_around=True)
        # six headings (the camera sees 57 degrees), a short drive along each: the floor
        # segmenter needs a little translation for parallax; the hexagon ends at the start.
        # Its last heading, the start one, gets no detection before the first plan (a leg
        # reaches its heading at its end), yet both other orders measured worse: starting with
        # it (full, seeds 1-20, with two other changes: 24.2 m against 21.3), ending backwards
        # (its first 15 missions: 23.5 m against 15.5)
        s = self.p.look_around_step_m
        for k in range(6):
            if self._stop():
                return
            h = yaw + (k + 1) * math.pi / 3.0
            x, y = x + s * math.cos(h), y + s * math.sin(h)
            self.ports.navigate_to((x, y, h), self._stop)

    # ------------------------------------------------------------------ strategies
    def next_simple(self, cands: list[Blob]) -> Visit | None:
        """greedy / gmm / gmm_vop / multiview: the nearest candidate, viewpoint per strategy."""
        if not cands:
            return None
        length = self._lengths_from_robot()
        order = sorted(cands, key=lambda b: length(b.x, b.y))
        for b in order:
            s = self.p.strategy
            if s == "greedy":
                v = self.simple_viewpoint(b, float(self.rng.uniform(-math.pi, math.pi)))
                if v is not None:
                    return Visit([b.id], v, label=f"random viewpoint of object {b.id}")
            elif s == "gmm":
                v = self.simple_viewpoint(b, None)
                if v is not None:
                    return Visit([b.id], v, label=f"straight approach to object {b.id}",
                                 rb={b.id: {q: 0.5 for q in self.remaining}})
            else:
                self.emit("cvop", f"CVOP and viewpoints of object {b.id}", object_id=b.id)
                vps, _ = self.vop_viewpoints([b], joint=False)
                vps = [v for v in vps if b.id in v.object_ids]
                if vps:
                    vps.sort(key=lambda v: (-v.success_probability, v.path_length_m))
                    return self.visit_from_vop(vps[0], 1, approach=False)
            self.checked.add(b.id)      # no way to look at it
            self.ruled_out.setdefault(b.id, set()).update(self.remaining)
        return None

    def run_multiview(self, b: Blob, blobs_by_id) -> None:
        """000's earlier approach [17]: several viewpoints per candidate, all visited."""
        self.emit("cvop", f"CVOP and viewpoints of object {b.id}", object_id=b.id)
        vps, _ = self.vop_viewpoints([b], joint=False)
        vps = sorted([v for v in vps if b.id in v.object_ids],
                     key=lambda v: -v.success_probability)[: self.p.multiview_views]
        self.checked.add(b.id)
        if not vps:
            self.ruled_out.setdefault(b.id, set()).update(self.remaining)
            return
        for v in vps:
            if self._stop():
                return
            self.execute(self.visit_from_vop(v, 1, approach=False), blobs_by_id)

    # full: the decision-analysis graph with precomputed alternates -------------------
    def plan_full(self, cands: list[Blob]):
        from sos_py.plan.model import Candidate, PlannerConfig, build_problem
        from sos_py.plan.model import Viewpoint as PV
        from sos_py.plan.paths import GridPathLengths
        from sos_py.plan.solver import BranchAndBound, Model
        self.emit("cvop", f"CVOPs and viewpoints of {len(cands)} candidate(s)",
                  candidates=[b.id for b in cands])
        vps, _ = self.vop_viewpoints(cands)
        if not vps:
            return None
        pcs = [Candidate(b.id, self.similar(b)) for b in cands]
        pvs = [PV(i, (v.pose[0], v.pose[1]),
                  {int(o): {q: float(r) for q, r in v.rb_by_object[o].items() if q in self.remaining}
                   for o in v.object_ids})
               for i, v in enumerate(vps)]
        g = self.ports.grid()
        lengths = GridPathLengths(np.asarray(g.data), g.resolution, (g.origin_x, g.origin_y),
                                  inflation_radius_m=0.2, unknown_free=True, snap_radius_m=0.4)
        cfg = PlannerConfig(penalty_gain=self.p.planner_penalty_gain, horizon=self.p.planner_horizon)
        pose = self.ports.robot_pose()
        try:
            prob = build_problem(pose[:2], pcs, pvs, lengths, cfg, queries=list(self.remaining))
        except ValueError as e:
            self.emit("plan", f"planner input rejected: {e}")
            return None
        if prob.n == 0:
            return None
        model = Model(prob)
        res = BranchAndBound(model).solve()
        plan = _FullPlan(model, res, vps, {b.id: tuple(sorted(self.similar(b))) for b in cands})
        first = res.choose(plan.state)
        self.emit("plan", f"decision graph over {prob.n} viewpoints of {len(cands)} candidate(s): "
                  f"expected utility {res.utility:.4f}{'' if res.optimal else ' (anytime)'}, "
                  f"first viewpoint {first}", utility=float(res.utility), optimal=bool(res.optimal),
                  n_viewpoints=prob.n, ms=float(res.stats.ms))
        self.ports.publish("plan", plan.summary())
        return plan

    def step_full(self, cands: list[Blob], blobs_by_id) -> bool:
        """One control of the plan; False when there is nothing to do (explore)."""
        sig = {b.id: tuple(sorted(self.similar(b))) for b in cands}
        new = [i for i in sig if self._plan is None or i not in self._plan.signature]
        if self._plan is None or new:
            if self._plan is not None:
                self.emit("plan", f"new candidate(s) {', '.join(map(str, new))}: replanning")
            self._plan = self.plan_full(cands) if cands else None
        plan = self._plan
        if plan is None:
            return False
        v = plan.next()
        if v is None:
            self._plan = None
            return False
        vp = plan.vps[v]
        self.emit("plan", f"control: viewpoint {v} for object(s) {', '.join(map(str, vp.object_ids))} "
                  f"(P_s={vp.success_probability:.2f})", viewpoint=int(v))
        res = self.execute(self.visit_from_vop(vp, self.p.frames, approach=True), blobs_by_id)
        if not res and not any(o in self.found_objects for o in vp.object_ids):
            if self._unreached(vp.pose):
                self._plan = None         # unreachable: plan again without it
                return True
        if any(set(self.remaining) <= self.ruled_out.get(o, set()) for o in vp.object_ids
               if o not in self.found_objects) and self.remaining:
            # what we saw there rules an object out beyond the plan's model (nothing there)
            self._plan = None
            return True
        claimed = {f.object_id: f.query for f in self.found}
        follow = plan.advance(v, {o: (claimed.get(o) if res.get(o) else None) for o in vp.object_ids})
        if not follow:
            self._plan = None
        else:
            nxt = plan.next()
            if nxt is not None:
                self.emit("plan", f"following the precomputed alternate: viewpoint {nxt}",
                          viewpoint=int(nxt))
        return True

    # pomdp: POUCT over the same viewpoints ---------------------------------------------
    def step_pomdp(self, cands: list[Blob], blobs_by_id) -> bool:
        from .pomdp import choose_viewpoint
        if not cands:
            return False
        self.emit("cvop", f"CVOPs and viewpoints of {len(cands)} candidate(s)",
                  candidates=[b.id for b in cands])
        vps, _ = self.vop_viewpoints(cands)
        if not vps:
            return False
        eps = {b.id: self.similar(b) for b in cands}
        v = choose_viewpoint(vps, eps, self.ports.robot_pose(), list(self.remaining),
                             self.p.pomdp_simulations, self.p.pomdp_horizon, int(self.rng.integers(1 << 30)))
        if v is None:
            self.emit("plan", "POUCT: explore")
            return False
        self.emit("plan", f"POUCT: viewpoint {v} for object(s) "
                  f"{', '.join(map(str, vps[v].object_ids))}", viewpoint=int(v))
        self.execute(self.visit_from_vop(vps[v], self.p.frames, approach=True), blobs_by_id)
        return True

    # oracle: knows which objects are the queries -------------------------------------
    ORACLE_MARGIN = 0.02   # VOP cells this close to the best are equally good (smoothing ties)
    # beyond 2 m a small object gives fewer than direct_min_points (450) points, and such a
    # look claims only at p >= 0.95: the cookie pack from 2.9 m (277 points, p 0.94) took 4 looks
    ORACLE_MAX_M = 2.0

    def run_oracle(self) -> None:
        from itertools import permutations

        from sos_py.vop.viewpoints import ViewChecker, ViewpointParams
        truth = {}
        for cls, x, y, yaw in self.ports.truth():
            if cls in self.remaining and cls not in truth:
                truth[cls] = (x, y, yaw)
        sight = ViewChecker(self.vp_params or ViewpointParams())

        def best_poses(q, tried, occ):
            """The VOP's best cells around the true object that are free and in sight on the
            current map (it grows as the robot drives: a cell behind a wall drops out once the
            wall is seen), away from the poses already ``tried``. Many cells tie for the best
            (the recognizer is good from most angles): all of them, for the tour to choose."""
            x, y, yaw = truth[q]
            free = occ.free_mask(0.25)
            vop = self.vops[q]
            cells = sorted(((float(vop.p[i, j]), float(a), float(dd))
                            for i, a in enumerate(vop.angle_centres_deg())
                            for j, dd in enumerate(vop.distance_centres_m())
                            # closer, a small object is at the image's lower edge
                            if 1.0 <= dd <= self.ORACLE_MAX_M),
                           key=lambda t: -t[0])
            out, top = [], None
            for p, a, dd in cells:
                if top is not None and p < top - self.ORACLE_MARGIN:
                    break
                th = yaw + math.radians(a)
                vx, vy = x + dd * math.cos(th), y + dd * math.sin(th)
                r, c = occ.spec.world_to_cell(vx, vy)
                if not (occ.spec.inside(r, c) and free[int(r), int(c)]):
                    continue
                if any(math.hypot(vx - px, vy - py) < 0.3 for px, py in tried):
                    continue
                if sight.clear((vx, vy), (x, y), occ):
                    top = p if top is None else top
                    out.append((vx, vy, math.atan2(y - vy, x - vx)))
            return out

        fields = {}

        def nearest(frm, poses, occ):
            """The pose of ``poses`` with the shortest path from ``frm``, and that length."""
            key = (round(frm[0], 2), round(frm[1], 2))
            if key not in fields:
                fields[key] = self._lengths_from(frm, occ)
            best = min(poses, key=lambda v: fields[key](v[0], v[1]))
            return best, fields[key](best[0], best[1])

        occ = self._occupancy()
        cells = {q: best_poses(q, [], occ) for q in truth}
        order = [q for q in truth if cells[q]]
        pose = self.ports.robot_pose()
        best, best_len = order, math.inf
        for perm in permutations(order):
            L, at = 0.0, pose[:2]
            for q in perm:
                v, d = nearest(at, cells[q], occ)
                L, at = L + d, v[:2]
            if L < best_len:
                best, best_len = list(perm), L
        self.emit("plan", f"oracle tour {' -> '.join(best)} ({best_len:.1f} m through the best "
                  f"viewpoints)", tour=best)
        for q in best:
            x, y, _ = truth[q]
            tried = []
            for k in range(6):
                if q not in self.remaining or self._stop():
                    break
                fields.clear()     # the map and the robot have moved
                occ = self._occupancy()
                poses = best_poses(q, tried, occ)
                if not poses:
                    break
                vp, _ = nearest(self.ports.robot_pose()[:2], poses, occ)
                tried.append(vp[:2])
                oid = -(self.queries.index(q) + 1)   # truth objects have no track id
                self.execute(Visit([oid], vp, [], self.p.frames,
                                   {oid: {q: float(self.vops[q].p.max())}}, f"oracle view {k} of {q}"),
                             {oid: Blob(oid, x, y)})

    # ------------------------------------------------------------------ the loop
    def run(self) -> MissionResult:
        status, message = "exhausted", "nothing left to look at"
        self.emit("detect", f"mission: find {', '.join(self.queries)} with strategy "
                  f"'{self.p.strategy}'", queries=list(self.queries), strategy=self.p.strategy)
        try:
            if self.p.strategy == "oracle":
                self.run_oracle()
                if self.remaining:     # a lower bound on distance does not explore
                    status, message = "exhausted", "the oracle's viewpoints did not recognise every query"
            if self.p.look_around and self.p.strategy != "oracle":
                self.look_around()
            it = 0
            while self.remaining and self.p.strategy != "oracle":
                if self.cancelled:
                    raise Cancelled()
                why = self.over_budget()
                if why:
                    status, message = "budget", why
                    break
                it += 1
                if it > self.p.max_iterations:
                    status, message = "budget", f"{self.p.max_iterations} decision points used"
                    break
                self.emit("detect", "detect from far", iteration=it)
                blobs = self.sense()
                by_id = {b.id: b for b in blobs}
                structure = self.on_structure(blobs)   # one labelling of the map per decision
                self.direct_recognitions(blobs, structure)
                if not self.remaining:
                    break
                if self.p.strategy in FAR_GUESS:
                    self.emit("guess", "far guess and beliefs",
                              beliefs={b.id: self.similar(b) for b in blobs})
                cands = self.candidates(blobs, structure)
                s = self.p.strategy
                acted = False
                if s == "full":
                    acted = self.step_full(cands, by_id)
                elif s == "pomdp":
                    acted = self.step_pomdp(cands, by_id)
                elif s == "multiview":
                    if cands:
                        length = self._lengths_from_robot()
                        self.run_multiview(min(cands, key=lambda b: length(b.x, b.y)), by_id)
                        acted = True
                elif s in ("greedy", "gmm", "gmm_vop"):
                    visit = self.next_simple(cands)
                    if visit is not None:
                        self.execute(visit, by_id)
                        if self._unreached(visit.pose):
                            # not reached, so not looked at: another viewpoint next time (the
                            # failed goal is blocked); ruling it out lost EP-1.0 queries
                            continue
                        for o in visit.object_ids:
                            self.checked.add(o)
                            if s != "greedy":
                                # checked once: never again (no decision graph to go back)
                                self.ruled_out.setdefault(o, set()).update(self.remaining)
                        acted = True
                if not acted and not self.explore(blobs):
                    if (not self.relaxed and self.p.strategy in FAR_GUESS
                            and 0 < self.p.fallback_ep_threshold < self.p.ep_threshold):
                        self.relaxed = True
                        self._plan = None
                        self.emit("guess", f"nothing left at EP >= {self.p.ep_threshold:g}: looking at "
                                  f"blobs with EP >= {self.p.fallback_ep_threshold:g}")
                        continue
                    if not self.covering and self.p.coverage_range_m > 0:
                        # the map is explored, but its far floor was seen from too far for a
                        # small object: explore what the search has not covered
                        self.covering = True
                        self.emit("explore", f"map explored: searching the floor not yet seen from "
                                  f"within {self.p.coverage_range_m:g} m")
                        continue
                    if not self.sweep and self.p.strategy in FAR_GUESS and self.p.sweep_ep > 0:
                        # budget left and nothing to do: every blob never seen up close gets a
                        # small EP for what is left (a far guess can be wrong), nearest first
                        self.sweep = True
                        self._plan = None
                        self.emit("guess", f"no candidate and no frontier left: a last pass over the "
                                  f"objects never seen up close (EP {self.p.sweep_ep:g})")
                        continue
                    status, message = "exhausted", "no candidate, no unresolved object, no frontier left"
                    break
        except Cancelled:
            status, message = "cancelled", "mission cancelled"
        except RecognizerDown as e:
            status, message = "error", f"the near recognizer failed {self.recognizer_failures} times in a row: {e}"
        if not self.remaining:
            status, message = "succeeded", f"found all {len(self.queries)} queries"
        self.emit("done", f"{status}: {message}; found {len(self.found)}/{len(self.queries)} in "
                  f"{self.ports.distance_travelled():.1f} m", status=status)
        return MissionResult(status, message, self.p.strategy, list(self.queries), list(self.found),
                             float(self.ports.distance_travelled()), float(self.ports.time()),
                             self.n_recognitions, self.n_viewpoints, list(self.events), list(self.visits))


class _FullPlan:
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
