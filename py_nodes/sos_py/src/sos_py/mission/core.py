"""The search mission loop (002 III steps 1-5, 000 3.2 and 4.4, 001 III-A), ROS-free.

One loop for every strategy; a strategy (``strategies/``) only decides *where to look next*:

    sense (far detections + beliefs, map)
      -> direct recognition of blobs with C_s >= C_t depth points (002 step 2)
      -> candidates: blobs whose EP for a query still to find is >= the phase's threshold
      -> strategy.step: viewpoints (simple, or from CVOPs, 001 III-D) -> navigate -> approach
         registering frames -> recognize
      -> each look is judged by ``rules.judge`` and carried out by ``Beliefs.apply``: a claim,
         a hint, a failure update (000 3.6), a rule-out
      -> nothing to do: explore (``exploration.py``); nowhere to explore: the next phase
         (``phases.py``: relaxed threshold, coverage, last sweep)
    until every query is found, the budget is spent, nothing is left, or cancel().
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from sos_py.near.answer import COULD_NOT_LOOK

from .beliefs import Beliefs
from .model import Blob, Event, Found, MissionInputError, MissionParams, MissionResult, Ports, validate_request
from .phases import Phase, Phases
from .rules import BLIND, CLAIM, DIRECT, ERROR, HINT, VIEWPOINT, LookRules, Verdict, judge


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
    gets an ``Event`` at every phase change. What a strategy may use: ``p``, ``ports``,
    ``beliefs``, ``phases``, ``places`` (maps, viewpoints), ``exploration``, ``remaining``,
    ``found``, ``queries``, ``rng``, ``vops``, ``similar``, ``execute``, ``emit``, ``stop``.
    """

    def __init__(self, ports: Ports, queries, params: MissionParams | None = None, vops=None,
                 vp_params=None, on_event: Callable[[Event], None] | None = None):
        from .exploration import Exploration
        from .places import Places
        from .strategies import make
        self.p = params or MissionParams()
        self.ports = ports
        self.queries = validate_request(queries, ports.known_objects(), self.p)
        self.strategy = make(self.p.strategy, self.p)
        self.vops = dict(vops or {})
        if self.strategy.needs_vops:
            missing = [q for q in self.queries if q not in self.vops]
            if missing:
                raise MissionInputError(f"strategy '{self.p.strategy}' needs a VOP for {', '.join(missing)}")
        self.vp_params = vp_params
        self.on_event = on_event
        self.rng = np.random.default_rng(self.p.seed)
        self._cancel = threading.Event()
        self.rules = LookRules.from_params(self.p)
        self.phases = Phases(self.p, self.strategy.uses_far_guess)
        self.beliefs = Beliefs(self.queries, self.phases, self.p.sweep_ep, self.strategy.uses_far_guess)
        self.places = Places(self)
        self.exploration = Exploration(self)
        self.events: list[Event] = []
        self.visits: list[dict] = []
        self.n_recognitions = 0
        self.n_viewpoints = 0
        self.phase = ""
        self._structure_seen: set[int] = set()
        self.recognizer_failures = 0
        self.notices: list[tuple[float, str]] = []

    @property
    def remaining(self) -> list[str]:
        return self.beliefs.remaining

    @property
    def found(self) -> list[Found]:
        return self.beliefs.found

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

    def stop(self) -> bool:
        return self.cancelled or bool(self.over_budget())

    def emit(self, phase: str, message: str, **data) -> None:
        self.phase = phase
        ev = Event(phase, message, float(self.ports.time()), float(self.ports.distance_travelled()), data)
        self.events.append(ev)
        if self.on_event:
            self.on_event(ev)

    # ------------------------------------------------------------------ beliefs
    def ep_threshold(self) -> float:
        return self.p.fallback_ep_threshold if Phase.RELAXED in self.phases else self.p.ep_threshold

    def similar(self, blob: Blob) -> dict[str, float]:
        """S_q^v with EPs: the queries still to find this blob may be."""
        return self.beliefs.similar(blob, self.ep_threshold())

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
            if sl is not None:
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
        if structure is None:
            structure = self.on_structure(blobs)
        if structure - self._structure_seen:
            self.emit("guess", f"object(s) {', '.join(map(str, sorted(structure - self._structure_seen)))} "
                      f"lie on a mapped wall or furniture: not candidates")
            self._structure_seen |= structure
        out = []
        for b in blobs:
            bb = self.beliefs.of(b.id)
            if bb.found or b.n_views < self.p.min_blob_views or b.id in structure:
                continue
            if self.strategy.uses_far_guess:
                if self.similar(b):
                    out.append(b)
            elif not bb.checked:
                out.append(b)
        return out

    def sense(self) -> list[Blob]:
        blobs = self.ports.blobs()
        self.ports.publish("blobs", [(b, self.similar(b)) for b in blobs])
        return blobs

    # ------------------------------------------------------------------ looks
    def judge_look(self, blob: Blob, rec, how: str, rb: dict, pose) -> Verdict:
        """Judge one recognition of ``blob``, update the beliefs, say what it meant."""
        v = judge(self.beliefs.look(blob, rec, how, rb), self.rules)
        oid = int(blob.id)
        if v.kind == ERROR:
            # the recognizer could not run: no evidence; after a few in a row the mission stops
            # instead of driving around without a recognizer
            self.recognizer_failures += 1
            self.beliefs.of(oid).direct_done = False
            self.emit("recognize", f"object {oid}: the near recognizer failed ({rec.message}); no belief "
                      f"update ({self.recognizer_failures} in a row)", object_id=oid, found=False,
                      error=rec.message)
            if self.recognizer_failures >= self.p.max_recognizer_failures:
                raise RecognizerDown(rec.message)
            return v
        if v.kind == BLIND:
            self.emit("recognize", f"object {oid}: could not look ({rec.message}); no belief update",
                      object_id=oid, found=False, error=rec.message)
            return v
        self.recognizer_failures = 0
        self.n_recognitions += 1
        if v.lift is not None:
            by = self.beliefs.of(oid).ruled_out_by
            self.emit("recognize", f"object {oid}: {rec.n_points} points read as {v.lift} at "
                      f"p={rec.probability:.2f}, against {by.n_points} at p={by.probability:.2f} that ruled "
                      f"it out: a candidate for {v.lift} again", object_id=oid, label=v.lift, found=False)
        claim = None
        if v.kind == CLAIM:
            pos = rec.xy if rec.xy is not None else (blob.x, blob.y)
            claim = Found(v.query, oid, float(pos[0]), float(pos[1]), float(rec.probability), how,
                          float(self.ports.distance_travelled()), float(self.ports.time()))
        queries_before = list(self.remaining)
        self.beliefs.apply(oid, v, claim)
        if v.recorded:
            self.visits.append({"object_id": oid, "xy": [float(blob.x), float(blob.y)],
                                "pose": [float(x) for x in pose], "label": rec.label,
                                "prob": float(rec.probability), "n_points": int(rec.n_points),
                                "frames": int(rec.frames), "how": how, "queries": queries_before,
                                "found": v.kind == CLAIM})
        self._say(oid, v, rec, claim)
        return v

    def _say(self, oid, v, rec, claim) -> None:
        if v.kind == CLAIM:
            self.emit("recognize", f"found {claim.query} (object {oid}, p={rec.probability:.2f}) at "
                      f"({claim.x:.2f}, {claim.y:.2f})", object_id=oid, query=claim.query,
                      probability=float(rec.probability), found=True)
        elif v.kind == HINT:
            self.emit("recognize", f"object {oid} looks like {v.query} (p={v.probability:.2f}, {v.why}): not "
                      f"a claim, a candidate to confirm from a viewpoint", object_id=oid, label=v.query,
                      probability=float(v.probability), found=False)
        else:
            what = f"{rec.label} p={rec.probability:.2f}" if rec.label else (rec.message or "nothing")
            self.emit("recognize", f"object {oid}: not a query still to find ({what})",
                      object_id=oid, label=rec.label, probability=float(rec.probability), found=False)

    def direct_recognitions(self, blobs: list[Blob], structure: set[int] | None = None) -> None:
        """002 III step 2: a blob with a clear cloud (C_s >= C_t) is recognised where it is."""
        if structure is None:
            structure = self.on_structure(blobs)
        for b in blobs:
            if not self.remaining or self.stop():
                return
            if self._direct_due(b, structure):
                self._direct_look(b)

    def _direct_due(self, b: Blob, structure: set[int]) -> bool:
        bb = self.beliefs.of(b.id)
        if bb.direct_done or bb.found or b.id in structure:
            return False
        if bb.blind_looks and (b.n_views <= bb.blind_views or bb.blind_looks >= 3):
            return False    # the last look saw nothing there: again only after a new view
        if b.n_depth_points < self.p.ct_points or b.n_views < self.p.min_blob_views:
            return False
        rx, ry, _ = self.ports.robot_pose()
        # inside the camera's blind zone now: later, from further away. No EP gate: a direct
        # look costs no travel, and a far guess from 4-6 m can give the query itself a low EP
        return math.hypot(b.x - rx, b.y - ry) >= self.p.direct_min_m

    def _direct_look(self, b: Blob) -> None:
        bb = self.beliefs.of(b.id)
        bb.direct_done = True
        self.emit("recognize_direct", f"object {b.id} has {b.n_depth_points} depth points "
                  f">= C_t={self.p.ct_points}: recognising from the current cloud", object_id=b.id)
        rec = self.look(b)
        if (not rec.failed and rec.label is None and rec.n_points == 0) or rec.status == COULD_NOT_LOOK:
            # C_s came from the blob's latest detection, made on the way: no evidence, not a
            # failed recognition; tried again after a new view
            bb.direct_done = False
            bb.blind_views, bb.blind_looks = b.n_views, bb.blind_looks + 1
            self.emit("recognize", f"object {b.id}: no depth returns there from here "
                      f"({rec.message}); no belief update", object_id=b.id, found=False)
            return
        v = self.judge_look(b, rec, DIRECT, {q: self.p.direct_failure_rb for q in self.remaining},
                            self.ports.robot_pose())
        if not self.strategy.uses_far_guess and (v.recorded or v.kind == ERROR):
            bb.checked = True       # looked at (a sparse look naming a query is looked at again)

    # ------------------------------------------------------------------ acting
    def execute(self, visit: Visit, blobs_by_id: dict) -> dict[int, bool]:
        """Go, approach, recognise every served object; returns object id -> found."""
        self.n_viewpoints += 1
        x, y, yaw = visit.pose
        self.emit("navigate", f"to {visit.label or 'viewpoint'} at ({x:.2f}, {y:.2f}) for object(s) "
                  f"{', '.join(map(str, visit.object_ids))}", goal=[x, y, yaw], object_ids=visit.object_ids)
        nav = self.ports.navigate_to(visit.pose, self.stop)
        if self.cancelled:
            raise Cancelled()
        if not nav.ok:
            self.places.failed_goals.append((x, y))
            self.emit("navigate", f"could not reach ({x:.2f}, {y:.2f}): {nav.message}")
            return {}
        if visit.approach and len(visit.approach) > 1:
            self.emit("approach", f"approach along {len(visit.approach)} poses registering "
                      f"{visit.frames} frames", poses=[list(p) for p in visit.approach])
            self.approach(visit.approach, visit.frames)
            if self.cancelled:
                raise Cancelled()
        out = {}
        for obj in visit.object_ids:
            if self.beliefs.is_found(obj) or not self.remaining:
                continue
            b = blobs_by_id.get(obj) or Blob(obj, *visit.pose[:2])
            self.emit("recognize", f"recognising object {obj} as one of {', '.join(self.remaining)}",
                      object_id=int(obj))
            rec = self.look(b)
            v = self.judge_look(b, rec, VIEWPOINT, visit.rb.get(obj, {}), self.ports.robot_pose())
            out[obj] = v.kind == CLAIM
            if not self.strategy.uses_far_guess:
                self.beliefs.of(obj).checked = True
        return out

    def approach(self, poses, frames: int) -> None:
        """Drive along an approach trajectory, capturing ``frames`` frames on the way (001 Fig. 7)."""
        from sos_py.vop.viewpoints import frame_indices
        for i in sorted(set(int(k) for k in frame_indices(len(poses), max(1, frames)))):
            if self.stop():
                return
            x, y, yaw = poses[i]
            rx, ry, _ = self.ports.robot_pose()
            self.ports.navigate_to((x, y, yaw) if math.hypot(x - rx, y - ry) > 0.06 else (rx, ry, yaw), self.stop)
            self.ports.capture()

    def recognize(self, b: Blob):
        """Face the blob, then recognise it (from the frames captured on the approach, if any)."""
        rx, ry, _ = self.ports.robot_pose()
        self.ports.navigate_to((rx, ry, math.atan2(b.y - ry, b.x - rx)), lambda: False)
        return self.ports.recognize(b.id, (b.x, b.y), list(self.remaining))

    def look(self, b: Blob):
        """``recognize(b)``; a look the camera could not make (no usable cloud: all NaN when it
        faces a wall too close, none, stale) backs off and looks again, ``blind_retries`` times."""
        rec = self.recognize(b)
        for _ in range(self.p.blind_retries):
            if rec.status != COULD_NOT_LOOK or self.stop():
                break
            moved = self.back_off(b)
            self.emit("recognize", f"object {b.id}: could not look ({rec.message}); "
                      + (f"backed off {moved:.2f} m" if moved > 0.02 else "could not back off")
                      + ", looking again", object_id=int(b.id), found=False, error=rec.message)
            rec = self.recognize(b)
        return rec

    def back_off(self, b: Blob) -> float:
        """``blind_backoff_m`` away from the blob (straight back, else 45 degrees to either
        side), facing it again; the metres driven."""
        rx, ry, yaw = self.ports.robot_pose()
        d = math.hypot(rx - b.x, ry - b.y)
        away = math.atan2(ry - b.y, rx - b.x) if d > 1e-3 else yaw + math.pi
        s, before = self.p.blind_backoff_m, self.ports.distance_travelled()
        for turn in (0.0, math.pi / 4, -math.pi / 4):
            x, y = rx + s * math.cos(away + turn), ry + s * math.sin(away + turn)
            nav = self.ports.navigate_to((x, y, math.atan2(b.y - y, b.x - x)), self.stop)
            if nav.ok or self.stop() or self.ports.distance_travelled() - before > 0.5 * s:
                break
        return self.ports.distance_travelled() - before

    # ------------------------------------------------------------------ the loop
    def run(self) -> MissionResult:
        self.emit("detect", f"mission: find {', '.join(self.queries)} with strategy '{self.p.strategy}'",
                  queries=list(self.queries), strategy=self.p.strategy)
        try:
            status, message = self.strategy.search(self)
        except Cancelled:
            status, message = "cancelled", "mission cancelled"
        except RecognizerDown as e:
            status, message = "error", f"the near recognizer failed {self.recognizer_failures} times in a row: {e}"
        if not self.remaining:
            status, message = "succeeded", f"found all {len(self.queries)} queries"
        self.take_notices()
        self.emit("done", f"{status}: {message}; found {len(self.found)}/{len(self.queries)} in "
                  f"{self.ports.distance_travelled():.1f} m", status=status)
        return MissionResult(status, message, self.p.strategy, list(self.queries), list(self.found),
                             float(self.ports.distance_travelled()), float(self.ports.time()),
                             self.n_recognitions, self.n_viewpoints, list(self.events), list(self.visits),
                             list(self.notices))

    def search_loop(self) -> tuple[str, str]:
        """Decide and act until every query is found or there is nothing left (status, message)."""
        it = 0
        while self.remaining:
            if self.cancelled:
                raise Cancelled()
            why = self.over_budget()
            if why:
                return "budget", why
            it += 1
            if it > self.p.max_iterations:
                return "budget", f"{self.p.max_iterations} decision points used"
            if not self.decide(it):
                if not self.next_phase():
                    return "exhausted", "no candidate, no unresolved object, no frontier left"
        return "exhausted", "nothing left to look at"

    def decide(self, it: int) -> bool:
        """One decision point; False when there is nothing to do and nowhere to explore."""
        self.emit("detect", "detect from far", iteration=it)
        self.take_notices()
        blobs = self.sense()
        by_id = {b.id: b for b in blobs}
        structure = self.on_structure(blobs)   # one labelling of the map per decision
        self.direct_recognitions(blobs, structure)
        if not self.remaining:
            return True
        if self.strategy.uses_far_guess:
            self.emit("guess", "far guess and beliefs", beliefs={b.id: self.similar(b) for b in blobs})
        cands = self.candidates(blobs, structure)
        return self.strategy.step(self, cands, by_id) or self.exploration.step(blobs)

    def take_notices(self) -> None:
        """What the ports say happened to the stack (a perception node restarted): events, and
        the result's ``notices``."""
        for n in self.ports.notices():
            self.notices.append((float(self.ports.time()), n))
            self.emit("detect", n, notice=True)

    def next_phase(self) -> bool:
        """Enter the next phase (phases.py) and say so; False when none is left."""
        ph = self.phases.advance()
        if ph is None:
            return False
        self.strategy.on_phase(ph)
        if ph == Phase.RELAXED:
            self.emit("guess", f"nothing left at EP >= {self.p.ep_threshold:g}: looking at blobs with EP "
                      f">= {self.p.fallback_ep_threshold:g}")
        elif ph == Phase.COVERAGE:
            self.emit("explore", f"map explored: searching the floor not yet seen from within "
                      f"{self.p.coverage_range_m:g} m")
        else:
            self.emit("guess", f"no candidate and no frontier left: a last pass over the objects never "
                      f"seen up close (EP {self.p.sweep_ep:g})")
        return True
