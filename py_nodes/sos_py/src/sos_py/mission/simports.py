"""Mission ports on the ROS-free modules and the simulator (sos_py.sim.World), in lockstep.

No ROS and no wall-clock waiting: the robot moves by ``World.step`` at the control period, frames
are rendered when the perception needs them, so a mission's result does not depend on the
machine's speed. What each port uses:

* detection from far: ``sos_py.floor.segmenter.FloorSegmenter`` on two frames 0.2 s apart, taken
  every ``detect_every_m`` of travel; blobs tracked here by map position (``BlobTracker``);
* far guess: ``sos_py.far.guess.FarGuesser`` (GMMs, pose, BBN) on each view of each track;
* map: the OctoMap tool (``mapport.MapPort`` on ``octomap_mapper_tool serve``, clouds at every
  2nd row and column); only when the tool is not built, ``GridMapper`` below, an **interim**
  2-D ray-casting grid from the depth frames (named in ``interim``, so in every report);
* navigation: ``sos_py.nav.navigator.Navigator`` (grid planning + pure pursuit) driving the base;
* near recognition: the C++ recognizer (``nearport.NearPort`` on ``sos_near_classify --serve``:
  floor removal, clustering near the blob's position, ICP over the approach frames, PFHRGB BoW +
  SVM) with the committed model ``cpp_nodes/sos_cpp/models/near_library`` ($SOS_NEAR_MODEL
  overrides); only when the tool or model is missing, the **interim** ``AppearanceRecognizer``:
  the far GMMs applied to the near crop (named in ``interim``). Neither reads ground truth.

Ground truth (``truth()``) is served only to the 'oracle' strategy and to scoring.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sos_py.common.config import load_yaml
from sos_py.nav.grid import Grid
from sos_py.sim.kinematics import pose_matrix, wrap_angle

from .model import PERCEPTIONS, Blob, NavOutcome, Recognition

FLOOR_Z = 0.025          # m, returns below this are floor
MAX_OBSTACLE_Z = 1.0     # m, returns above this do not block the base (table tops count: < 1 m)


class PortError(RuntimeError):
    """A module the ports drive cannot work (e.g. a model file of another version)."""


# ----------------------------------------------------------------------------- map (interim)
class GridMapper:
    """Interim 2-D occupancy from depth frames: free along each ray, occupied at returns
    between FLOOR_Z and MAX_OBSTACLE_Z. A stand-in for the OctoMap mapper (issue 7)."""

    def __init__(self, bounds, resolution: float = 0.05, max_range: float = 4.0, stride: int = 6):
        x0, y0, x1, y1 = bounds
        self.res = resolution
        self.ox, self.oy = x0, y0
        self.w, self.h = int(math.ceil((x1 - x0) / resolution)), int(math.ceil((y1 - y0) / resolution))
        self.hits = np.zeros((self.h, self.w), np.int16)
        self.miss = np.zeros((self.h, self.w), np.int16)
        self.max_range, self.stride = max_range, stride
        self._grid = None

    def insert(self, cloud_opt: np.ndarray, T_map_optical: np.ndarray) -> None:
        pts = cloud_opt[:: self.stride, :: self.stride].reshape(-1, 3)
        pts = pts[np.isfinite(pts).all(axis=1)]
        if len(pts) == 0:
            return
        W = pts @ T_map_optical[:3, :3].T + T_map_optical[:3, 3]
        o = T_map_optical[:3, 3]
        d = np.hypot(W[:, 0] - o[0], W[:, 1] - o[1])
        W, d = W[d <= self.max_range], d[d <= self.max_range]
        obst = (W[:, 2] > FLOOR_Z) & (W[:, 2] < MAX_OBSTACLE_Z)
        # free cells: samples along each ray up to just before the return
        n = np.maximum(1, (d / self.res).astype(int))
        t = np.concatenate([np.arange(k) / k for k in n])
        idx = np.repeat(np.arange(len(W)), n)
        end = np.where(obst[idx], 0.98, 1.0)
        fx = o[0] + (W[idx, 0] - o[0]) * t * end
        fy = o[1] + (W[idx, 1] - o[1]) * t * end
        self._add(self.miss, fx, fy)
        floor = ~obst & (W[:, 2] <= FLOOR_Z)
        self._add(self.miss, W[floor, 0], W[floor, 1])
        self._add(self.hits, W[obst, 0], W[obst, 1], 4)
        self._grid = None

    def _add(self, arr, x, y, w=1):
        c = ((np.asarray(x) - self.ox) / self.res).astype(int)
        r = ((np.asarray(y) - self.oy) / self.res).astype(int)
        ok = (r >= 0) & (r < self.h) & (c >= 0) & (c < self.w)
        np.add.at(arr, (r[ok], c[ok]), w)
        np.clip(arr, 0, 30000, out=arr)

    def mark_free_disc(self, x, y, radius):
        rr, cc = np.ogrid[: self.h, : self.w]
        cx, cy = (x - self.ox) / self.res, (y - self.oy) / self.res
        m = (cc + 0.5 - cx) ** 2 + (rr + 0.5 - cy) ** 2 <= (radius / self.res) ** 2
        self.miss[m] += 1
        self._grid = None

    def grid(self) -> Grid:
        if self._grid is None:
            data = np.full((self.h, self.w), -1, np.int8)
            seen = (self.hits + self.miss) > 0
            data[seen] = 0
            data[(self.hits >= 4) & (self.hits >= self.miss)] = 100
            self._grid = Grid(data, self.res, self.ox, self.oy)
        return self._grid


# ----------------------------------------------------------------------------- tracking
@dataclass
class Track:
    id: int
    x: float
    y: float
    var: float
    n_views: int = 1
    n_depth_points: int = 0
    distance_m: float = math.inf
    last_seen: float = 0.0
    crops: list = field(default_factory=list)
    # evaluation only (the report; the mission never reads them): where the latest detection
    # lies in the world frame, and every view's far scores
    world_xy: tuple | None = None
    scores: list = field(default_factory=list)


class BlobTracker:
    """One track per physical object: detections joined by map position (Mahalanobis-ish gate)."""

    def __init__(self, gate_m: float = 0.35):
        self.tracks: dict[int, Track] = {}
        self.gate = gate_m
        self._next = 1

    def add(self, xy, var, n_depth, dist, t) -> Track:
        tr = Track(self._next, float(xy[0]), float(xy[1]), float(var), 1, n_depth, dist, t)
        self.tracks[tr.id] = tr
        self._next += 1
        return tr

    def update(self, xy, var, n_depth, dist, t) -> Track:
        best, bd = None, math.inf
        for tr in self.tracks.values():
            d = math.hypot(tr.x - xy[0], tr.y - xy[1])
            g = max(self.gate, 2.5 * math.sqrt(tr.var + var))
            if d < g and d < bd:
                best, bd = tr, d
        if best is None:
            return self.add(xy, var, n_depth, dist, t)
        k = best.var / (best.var + var)
        best.x += k * (xy[0] - best.x)
        best.y += k * (xy[1] - best.y)
        best.var = best.var * var / (best.var + var)
        best.n_views += 1
        best.n_depth_points = n_depth
        best.distance_m = dist
        best.last_seen = t
        return best


# ----------------------------------------------------------------------------- recognition
class AppearanceRecognizer:
    """Interim near recognizer (until the C++ BoW + SVM recognizer is trained in the workspace):
    the object's pixels are the depth returns within ``roi_m`` of the position standing above
    the floor; their RGB crop is scored by the far GMMs over every known class, and the frames'
    log posteriors are added. Reads no ground truth."""

    def __init__(self, far_model, search_m: float = 0.6, min_pixels: int = 60, max_extent_m: float = 0.35,
                 floor_z: float = 0.015):
        self.model = far_model
        self.search, self.min_px, self.max_extent, self.floor_z = search_m, min_pixels, max_extent_m, floor_z

    def crop(self, frame, T_map_optical, xy):
        """The RGB crop and mask of the small cluster of above-floor returns nearest ``xy``
        (within ``search_m``: far positions can be tens of centimetres off)."""
        from scipy import ndimage
        cloud = frame.cloud()
        W = cloud @ T_map_optical[:3, :3].T + T_map_optical[:3, 3]
        ok = np.isfinite(W).all(axis=2)
        Wn = np.where(ok[..., None], W, 0.0)
        near = ok & (np.hypot(Wn[..., 0] - xy[0], Wn[..., 1] - xy[1]) <= self.search)
        obj = near & (Wn[..., 2] > self.floor_z) & (Wn[..., 2] < 0.4)
        if int(obj.sum()) < self.min_px:
            return None, int(obj.sum()), None
        # clusters: 2 cm cells on the floor plane, 8-connected
        cell = 0.02
        pts = Wn[obj]
        ij = np.floor((pts[:, :2] - np.asarray(xy) + self.search) / cell).astype(int)
        n = int(2 * self.search / cell) + 2
        occ = np.zeros((n, n), bool)
        occ[ij[:, 1].clip(0, n - 1), ij[:, 0].clip(0, n - 1)] = True
        lab, k = ndimage.label(occ, structure=np.ones((3, 3), bool))
        pl = lab[ij[:, 1].clip(0, n - 1), ij[:, 0].clip(0, n - 1)]
        best, bd = None, np.inf
        for c in range(1, k + 1):
            m = pl == c
            if m.sum() < self.min_px:
                continue
            q = pts[m]
            ext = np.ptp(q[:, :2], axis=0).max()
            if ext > self.max_extent:
                continue                      # furniture legs, walls: not a small object
            d = float(np.hypot(*(q[:, :2].mean(axis=0) - np.asarray(xy))))
            if d < bd:
                best, bd = c, d
        if best is None:
            return None, 0, None
        mask = np.zeros(obj.shape, bool)
        ys, xs = np.nonzero(obj)
        sel = pl == best
        mask[ys[sel], xs[sel]] = True
        y0, y1, x0, x1 = ys[sel].min(), ys[sel].max() + 1, xs[sel].min(), xs[sel].max() + 1
        cen = pts[sel].mean(axis=0)
        return (frame.rgb[y0:y1, x0:x1], mask[y0:y1, x0:x1]), int(sel.sum()), (float(cen[0]), float(cen[1]))

    def recognize(self, frames, xy) -> Recognition:
        from sos_py.far import features as F
        logp, n_total, used, cens = None, 0, 0, []
        for frame, T in frames:
            c, n, cen = self.crop(frame, T, xy)
            n_total += n
            if c is None:
                continue
            try:
                z = self.model.project(F.describe(c[0], c[1], self.model.descriptor))
            except (F.FeatureError, ValueError):
                continue
            post = self.model.posterior(self.model.log_likelihood(z))[0]
            lp = np.log(np.clip(post, 1e-9, 1.0))
            logp = lp if logp is None else logp + lp
            used += 1
            cens.append(cen)
        if logp is None:
            return Recognition(None, 0.0, {}, n_total, len(frames), None,
                               f"no object cluster near ({xy[0]:.2f}, {xy[1]:.2f}) ({n_total} points)")
        p = np.exp(logp - logp.max())
        p /= p.sum()
        k = int(np.argmax(p))
        probs = {o: float(v) for o, v in zip(self.model.objects, p)}
        cen = tuple(np.mean(cens, axis=0))
        return Recognition(self.model.objects[k], float(p[k]), probs, n_total, used, cen)


# ----------------------------------------------------------------------------- the ports
@dataclass
class SimConfig:
    dt: float = 0.1                  # s, control period
    detect_every_m: float = 0.5      # m of travel between far detections (and 20 degrees turned)
    detect_every_rad: float = 0.35
    frame_gap_steps: int = 2         # control periods between the two frames of a detection
    map_every_m: float = 0.3
    max_detect_range_m: float = 6.5
    record_every_s: float = 1.0      # rosbag: images at reduced rate
    # evaluation only, like the oracle strategy: "camera" is the real far perception; "true_blobs"
    # makes every object in view (>= true_min_px pixels) a blob at its true place, guessed from
    # its own pixels; "true_ids" also gives each blob its true identity as EP. They measure how
    # much of a mission's path is owed to far perception and how much to search itself.
    perception: str = "camera"
    true_min_px: int = 6             # the floor segmenter's min_area_px


class SimPorts:
    """Ports of the mission core on a simulated arena. ``recorder`` (optional) gets every frame,
    detection, belief, plan and pose for the bag (mission/record.py)."""

    def __init__(self, world, queries, far_model=None, recognizer=None, config: SimConfig | None = None,
                 recorder=None, log=None, overrides: dict | None = None):
        from sos_py.floor.params import FloorParams
        from sos_py.floor.segmenter import FloorSegmenter
        from sos_py.nav.navigator import Navigator, NavigatorParams
        self.w = world
        self.cfg = config or SimConfig()
        if self.cfg.perception not in PERCEPTIONS:
            raise PortError(f"perception {self.cfg.perception!r}: one of {', '.join(PERCEPTIONS)}")
        self._true_tracks: dict[int, Track] = {}     # object id -> its track (true_* perception)
        self._true_class: dict[int, str] = {}         # track id -> class (true_ids)
        self.queries = list(queries)
        self.recorder = recorder
        self.log = log or (lambda s: None)
        # floor / navigation / far settings: the package's files with a --params file's on top
        from sos_py.common.config import section
        self.segmenter = FloorSegmenter(FloorParams.from_dict(section("floor", overrides)), world.camera)
        self.navigator = Navigator(NavigatorParams.from_dict(section("navigation", overrides),
                                                            load_yaml("robot.yaml")["robot"]))
        x0, y0, x1, y1 = world.arena.bounds
        # the map covers the room plus a margin; its size is not knowledge of the objects
        bounds = (x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0)
        self.interim = []            # stand-ins used in this run: every report names them
        from .mapport import MapPort, MapPortError
        try:
            self.mapper = MapPort(bounds, floor_max_z=FLOOR_Z)
        except MapPortError as e:
            self.mapper = GridMapper(bounds)
            self.interim.append(f"map: interim 2-D ray-casting grid (mission.simports.GridMapper), not the "
                                f"OctoMap tool ({e})")
        self.tracker = BlobTracker()
        self.far_model = far_model
        self.guesser = None
        if far_model is not None:
            from sos_py.far.guess import FarGuesser
            from .models import far_params
            self.guesser = FarGuesser(far_model, self.queries, **far_params(overrides))
        self.recognizer = recognizer
        if recognizer is None:
            from .nearport import NearPort, NearPortError
            try:
                self.recognizer = NearPort()
            except NearPortError as e:
                if far_model is not None:
                    self.recognizer = AppearanceRecognizer(far_model)
                    self.interim.append("near recognition: interim appearance recognizer (far GMMs on the near "
                                        f"crop), not the C++ BoW+SVM ({e})")
                else:
                    self.interim.append(f"near recognition: none ({e})")
        self.travelled = 0.0
        self.path = [tuple(world.odom_pose())]
        self._views = []
        self._last_detect = None
        self._last_map = None
        self._last_record = -1e9
        self._frames = []            # frames registered along the last approach
        self.n_detections = 0
        self.seg_ms = []
        self.eval_poses = []        # (t, odom pose, true pose) at recognitions: scoring only
        self.mapper.mark_free_disc(*world.odom_pose()[:2], 0.3)
        self._perceive(force=True)

    # --------------------------------------------------------------- state
    def robot_pose(self):
        return tuple(float(v) for v in self.w.odom_pose())

    def views(self):
        return list(self._views)

    def distance_travelled(self) -> float:
        return self.travelled

    def time(self) -> float:
        return float(self.w.time)

    def grid(self) -> Grid:
        return self.mapper.grid()

    def known_objects(self):
        if self.far_model is not None:
            return list(self.far_model.objects)
        from sos_py.sim.objects import LIBRARY
        return sorted(LIBRARY)

    def truth(self):
        return [(o.class_name, o.x, o.y, o.yaw) for o in self.w.object_truth()]

    def publish(self, kind, data):
        if self.recorder is not None:
            self.recorder.publish(kind, data, self.time())

    def T_map_optical(self):
        return pose_matrix(*self.w.odom_pose()) @ self.w.T_base_optical

    # --------------------------------------------------------------- perception
    def blobs(self) -> list[Blob]:
        out = []
        for tr in self.tracker.tracks.values():
            b = Blob(tr.id, tr.x, tr.y, math.sqrt(tr.var), tr.n_depth_points, tr.distance_m, tr.n_views)
            if self.cfg.perception == "true_ids":
                b.eps = {q: (0.99 if self._true_class.get(tr.id) == q else 0.01) for q in self.queries}
            elif self.guesser is not None and tr.id in self.guesser.belief.blobs:
                bb = self.guesser.belief.blobs[tr.id]
                # a blob no view could describe has its prior 0.5: no evidence, no EP
                for q, st in (bb.queries.items() if bb.n_views > 0 else ()):
                    b.eps[q] = st.ep
                    if st.yaw_log_belief is not None:
                        b.yaw_deg[q] = st.yaw_deg
                        b.yaw_bins_deg[q] = np.asarray(st.yaw_bins_deg)
                        b.yaw_belief[q] = np.asarray(st.yaw_belief)
            out.append(b)
        return out

    def _perceive(self, force=False):
        """Map and detect when the robot has moved enough since the last time."""
        pose = self.w.odom_pose()
        if force or self._last_map is None or math.hypot(pose[0] - self._last_map[0],
                                                         pose[1] - self._last_map[1]) >= self.cfg.map_every_m \
                or abs(wrap_angle(pose[2] - self._last_map[2])) >= self.cfg.detect_every_rad:
            f = self.w.render()
            self._views.append(tuple(float(v) for v in pose))
            self.mapper.insert(f.cloud(), self.T_map_optical())
            self.mapper.mark_free_disc(pose[0], pose[1], 0.2)
            self._last_map = pose
            self._record_frame(f)
            self._maybe_detect(f, pose, force)

    def _maybe_detect(self, f1, pose1, force):
        if not force and self._last_detect is not None:
            d = math.hypot(pose1[0] - self._last_detect[0], pose1[1] - self._last_detect[1])
            turned = abs(wrap_angle(pose1[2] - self._last_detect[2]))
            if d < self.cfg.detect_every_m and turned < self.cfg.detect_every_rad:
                return
        self._pending = (f1, pose1)
        self._pend_tries = 0

    def _after_step(self):
        """Called every control period: the second frame of a pending detection."""
        pend = getattr(self, "_pending", None)
        if pend is None:
            return
        self._pend_steps = getattr(self, "_pend_steps", 0) + 1
        if self._pend_steps < self.cfg.frame_gap_steps:
            return
        self._pend_steps = 0
        f1, pose1 = pend
        pose2 = self.w.odom_pose()
        if math.hypot(pose2[0] - pose1[0], pose2[1] - pose1[1]) < 0.02:
            # turning on the spot gives no parallax: start the pair again from here and wait
            # (a while) for the base to drive
            self._pend_tries = getattr(self, "_pend_tries", 0) + 1
            self._pending = (self.w.render(), pose2) if self._pend_tries < 30 else None
            return
        self._pending = None
        f2 = self.w.render()
        self.detect(f1, pose1, f2, pose2)

    def detect(self, f1, pose1, f2, pose2):
        if self.cfg.perception != "camera":
            return self._detect_true(f2, pose2)
        T1 = pose_matrix(*pose1) @ self.w.T_base_optical
        T2 = pose_matrix(*pose2) @ self.w.T_base_optical
        T_c2_c1 = np.linalg.inv(T2) @ T1
        res = self.segmenter.segment(f1.rgb, f2.rgb, T_c2_c1, self.w.T_base_optical, f2.depth,
                                     pose_matrix(*pose2))
        self.seg_ms.append(res.ms)
        self._last_detect = pose2
        self.n_detections += 1
        kept = []
        for det in res.objects:
            if det.world_xy is None or det.distance_m is None or det.distance_m > self.cfg.max_detect_range_m:
                continue
            var = float(np.trace(det.world_cov) / 2) if det.world_cov is not None else 0.05
            tr = self.tracker.update(det.world_xy, max(var, 1e-4), det.n_depth_points,
                                     det.distance_m, self.time())
            det.track_id = tr.id
            T_w = pose_matrix(*self.w.robot_pose()) @ np.linalg.inv(pose_matrix(*pose2))
            tr.world_xy = tuple(float(v) for v in (T_w @ np.array([tr.x, tr.y, 0.0, 1.0]))[:2])
            kept.append(det)
            if self.guesser is not None:
                x0, y0, x1, y1 = det.bbox
                self._far_guess(tr, f2.rgb[y0:y1, x0:x1], det.mask, pose2)
        if self.recorder is not None:
            self.recorder.detections(kept, self.blobs(), self.time())

    def _far_guess(self, tr, rgb_crop, mask_crop, pose):
        """One far view of a track's blob into the far guess (its scores kept for the report)."""
        from sos_py.far.guess import Blob as FBlob
        bearing = math.degrees(math.atan2(tr.y - pose[1], tr.x - pose[0]))
        try:
            obs = self.guesser.observe(FBlob(tr.id, np.ascontiguousarray(rgb_crop),
                                             mask_crop.astype(np.uint8), None, bearing_deg=bearing))
        except RuntimeError as e:   # far.model.ModelError: a model of other features
            raise PortError(f"far guess: {e} (retrain: ./sos train far --library)") from None
        if obs.updated:
            tr.scores.append([round(obs.scores[q], 4) for q in self.queries])

    def _detect_true(self, f2, pose2):
        """The true_* perceptions: the objects the frame shows, where they are (evaluation only)."""
        self._last_detect = pose2
        self.n_detections += 1
        T_odom_world = pose_matrix(*pose2) @ np.linalg.inv(pose_matrix(*self.w.robot_pose()))
        for o in self.w.object_truth():
            mask = f2.seg == o.id
            if int(mask.sum()) < self.cfg.true_min_px:
                continue
            x, y = (T_odom_world @ np.array([o.x, o.y, 0.0, 1.0]))[:2]
            dist = math.hypot(x - pose2[0], y - pose2[1])
            if dist > self.cfg.max_detect_range_m:
                continue
            z = f2.depth[mask]      # C_s counted as the segmenter counts it (objects.localize_depth)
            n_depth = int((np.isfinite(z) & (z > 0.1) & (z < self.segmenter.p.localization_depth_max_m)).sum())
            tr = self._true_tracks.get(o.id)
            if tr is None:      # one track per object, however near another it lies
                tr = self._true_tracks[o.id] = self.tracker.add((x, y), 1e-4, n_depth, dist, self.time())
                self._true_class[tr.id] = o.class_name
            else:
                tr.x, tr.y = float(x), float(y)
                tr.n_views += 1
                tr.n_depth_points, tr.distance_m, tr.last_seen = n_depth, dist, self.time()
            tr.world_xy = (o.x, o.y)
            if self.guesser is not None and self.cfg.perception == "true_blobs":
                vs, us = np.nonzero(mask)
                y0, y1, x0, x1 = vs.min(), vs.max() + 1, us.min(), us.max() + 1
                self._far_guess(tr, f2.rgb[y0:y1, x0:x1], mask[y0:y1, x0:x1], pose2)
        if self.recorder is not None:
            self.recorder.detections([], self.blobs(), self.time())

    def _record_frame(self, f):
        if self.recorder is not None and self.time() - self._last_record >= self.cfg.record_every_s:
            self._last_record = self.time()
            self.recorder.frame(f, self.time())

    # --------------------------------------------------------------- motion
    def _step(self, v, w):
        before = self.w.odom_pose()
        self.w.step(v, w, self.cfg.dt)
        after = self.w.odom_pose()
        self.travelled += math.hypot(after[0] - before[0], after[1] - before[1])
        if math.hypot(after[0] - self.path[-1][0], after[1] - self.path[-1][1]) > 0.05:
            self.path.append(tuple(after))
            if self.recorder is not None:
                self.recorder.pose(after, self.time())
        self._after_step()
        self._perceive()

    def navigate_to(self, pose, stop) -> NavOutcome:
        from sos_py.nav.planner import NavStatus
        nav = self.navigator
        nav.set_grid(self.mapper.grid())
        st = nav.start(pose[:2], pose[2] if len(pose) > 2 else None, self.w.odom_pose(), self.time())
        if st != NavStatus.ACTIVE:
            return NavOutcome(False, nav.message)
        version = id(self.mapper._grid)
        while True:
            if stop():
                nav.cancel("mission stopped")
                return NavOutcome(False, "stopped")
            g = self.mapper.grid()
            if id(g) != version:
                nav.set_grid(g)
                version = id(g)
            r = nav.step(self.w.odom_pose(), self.time(), self.cfg.dt)
            if r.status != NavStatus.ACTIVE:
                # finish any pending detection so the frame pair is not lost
                if getattr(self, "_pending", None) is not None:
                    self._step(0.0, 0.0)
                return NavOutcome(r.status == NavStatus.SUCCEEDED, r.message)
            self._step(r.v, r.w)

    def approach(self, poses, frames, stop) -> NavOutcome:
        """Drive along the approach trajectory, registering ``frames`` frames on the way."""
        from sos_py.vop.viewpoints import frame_indices
        idx = sorted(set(int(i) for i in frame_indices(len(poses), max(1, frames))))
        self._frames = []
        last = NavOutcome(True)
        for i in idx:
            if stop():
                return NavOutcome(False, "stopped")
            x, y, yaw = poses[i]
            if math.hypot(x - self.w.odom_pose()[0], y - self.w.odom_pose()[1]) > 0.06:
                last = self.navigate_to((x, y, yaw), stop)
            self._turn_to(yaw, stop)
            self._frames.append((self.w.render(), self.T_map_optical()))
        return last

    def _turn_to(self, yaw, stop, tol=0.05):
        for _ in range(100):
            e = wrap_angle(yaw - self.w.odom_pose()[2])
            if abs(e) < tol or stop():
                return
            self._step(0.0, float(np.clip(2.0 * e, -1.5, 1.5)))

    def recognize(self, object_id, xy, queries) -> Recognition:
        """Recognise the object near ``xy`` from the frames of the last approach (or, when
        there was none, from the current view, after turning to face it)."""
        pose = self.w.odom_pose()
        self._turn_to(math.atan2(xy[1] - pose[1], xy[0] - pose[0]), lambda: False)
        frames = self._frames or [(self.w.render(), self.T_map_optical())]
        self._frames = []
        if self.recognizer is None:
            return Recognition(None, 0.0, message="no near recognizer available")
        rec = self.recognizer.recognize(frames, xy)
        self.eval_poses.append((self.time(), tuple(self.w.odom_pose()), tuple(self.w.robot_pose())))
        if self.recorder is not None:
            self.recorder.recognition(object_id, xy, rec, self.time())
        return rec
