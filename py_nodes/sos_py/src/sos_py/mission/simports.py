"""Mission ports on the simulator (``sos_py.sim.World``), in lockstep: what the benchmarks run.

No ROS and no wall-clock waiting: the robot moves by ``World.step`` at the control period, and
every step is a camera frame for the perception, rendered only when a pipeline needs it, so a
mission's result does not depend on the machine's speed. The pipelines are the ones the ROS
nodes run, each called as its node calls it:

* floor detection and tracks: ``floor.pipeline.FloorPipeline`` (node ``floor_segmenter``);
* far guess: ``far.guess.FarGuesser.observe_crop`` (node ``far_guess``);
* map: the OctoMap tool (``mapport.MapPort`` on ``octomap_mapper_tool serve``, node ``octomap_mapper``);
* navigation: ``nav.navigator.Navigator`` (node ``navigator``);
* near recognition: the C++ recognizer (``nearport.NearPort`` on ``sos_near_classify --serve``,
  node ``near_recognizer``) with the committed model ($SOS_NEAR_MODEL overrides).

A missing tool or model is an error (``PortError``), not a stand-in. Ground truth (``truth()``)
is served only to the oracle strategy, the ground-truth perceptions and scoring.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sos_py.floor.pipeline import Frame as FloorFrame
from sos_py.nav.grid import Grid
from sos_py.sim.kinematics import pose_matrix
from sos_py.common.transforms import wire_matrix, wire_pose

from .model import NavOutcome, PortError, Recognition, blob_from

__all__ = ["PortError", "SimConfig", "SimPorts"]


@dataclass
class SimConfig:
    dt: float = 0.1                  # s, control period
    record_every_s: float = 1.0      # rosbag: images at reduced rate
    # evaluation only, like the oracle strategy: "camera" is the real far perception; the others
    # come from ground truth (sos_py.evaluation.ground_truth)
    perception: str = "camera"


class SimPorts:
    """Ports of the mission core on a simulated arena. ``recorder`` (optional) gets every frame,
    detection, belief, plan and pose for the bag (mission/record.py)."""

    def __init__(self, world, queries, far_model, floor_params, nav_params, far_settings: dict,
                 config: SimConfig | None = None, recorder=None, near_model=None):
        from sos_py.evaluation.ground_truth import PERCEPTIONS
        self.w = world
        self.cfg = config or SimConfig()
        if self.cfg.perception not in PERCEPTIONS:
            raise PortError(f"perception {self.cfg.perception!r}: one of {', '.join(PERCEPTIONS)}")
        self.queries = list(queries)
        self.recorder = recorder
        self.far_model = far_model
        self._make_pipelines(floor_params, nav_params, far_settings, near_model)
        self.travelled = 0.0
        self.path = [self._odom()]
        self._views = []
        self._last_record = -1e9
        self._frames = []            # frames captured along the last approach
        self.eval_poses = []         # (t, odom pose, true pose) at recognitions: scoring only
        self.far_scores: dict[int, list] = {}   # track id -> each far view's scores: the report
        if self.w.time_ns == 0:
            self.w.step(0.0, 0.0, self.cfg.dt)    # the first tick is one still step in: as the simulator node's
        self._perceive()

    def _make_pipelines(self, floor_params, nav_params, far_settings, near_model) -> None:
        from sos_py.far.guess import FarGuesser
        from sos_py.floor.pipeline import FloorPipeline, PipelineParams
        from sos_py.floor.segmenter import FloorSegmenter
        from sos_py.nav.navigator import Navigator

        from .mapport import MapPort
        from .nearport import NearPort
        # the frames' lens distortion (zeros for the ideal camera), as camera_info.D gives it
        self.floor = FloorPipeline(FloorSegmenter(floor_params, self.w.camera, distortion=self.w.sensor.D),
                                   self.w.T_base_optical, PipelineParams.from_floor(floor_params))
        self.guesser = FarGuesser(self.far_model, self.queries, **far_settings)
        self.navigator = Navigator(nav_params)
        # the octomap_mapper node's map, parameters and extent (octomap_mapper.yaml): the same
        # grid cells as the robot's, whatever the room (an arena-sized grid put its cells on other
        # coordinates and the plans parted from the ROS stack's by 1e-15 m, then by metres)
        self.mapper = MapPort(None)
        self.recognizer = NearPort(near_model)
        self.truth_perception = None
        if self.cfg.perception != "camera":
            from sos_py.evaluation.ground_truth import TruePerception
            self.truth_perception = TruePerception(self.w, self.cfg.perception, self.queries,
                                                   self.floor.p.max_range_m,
                                                   floor_params.localization_depth_max_m)

    # --------------------------------------------------------------- state
    def _odom(self) -> tuple[float, float, float]:
        """The odometry pose as the nodes read it from /odom and tf (wire_pose)."""
        return wire_pose(*self.w.odom_pose())

    def robot_pose(self):
        return self._odom()

    def views(self):
        return list(self._views)

    def distance_travelled(self) -> float:
        return self.travelled

    def time(self) -> float:
        return float(self.w.time)

    def grid(self) -> Grid:
        return self.mapper.grid()

    def known_objects(self):
        return list(self.far_model.objects)

    def truth(self):
        return [(o.class_name, o.x, o.y, o.yaw) for o in self.w.object_truth()]

    def notices(self):
        return []                 # one process: nothing restarts under the mission

    def publish(self, kind, data):
        if self.recorder is not None:
            self.recorder.publish(kind, data, self.time())

    def T_map_optical(self):
        return wire_matrix(*self.w.odom_pose()) @ self.w.T_base_optical

    @property
    def tracker(self):
        return self.truth_perception.tracker if self.truth_perception else self.floor.tracker

    # --------------------------------------------------------------- perception
    def blobs(self):
        out = []
        for tr in self.tracker.tracks.values():
            b = blob_from(tr, self.guesser.summary(tr.id))
            eps = self.truth_perception.eps(tr.id) if self.truth_perception else None
            if eps is not None:
                b.eps = eps
            out.append(b)
        return out

    def _perceive(self) -> None:
        """This step's frame to the map and the floor pipeline, rendered only if one wants it."""
        pose, t = self._odom(), self.time()
        T = wire_matrix(*self.w.odom_pose())
        Ts = T @ self.w.T_base_optical
        box = []

        def frame():
            if not box:
                box.append(self.w.render())
            return box[0]
        if self.mapper.wants(Ts, T):        # the mapper's insertion gate (sos_cpp::map::Mapper)
            f = frame()
            self.mapper.insert(f.cloud(), Ts, T)
            self._views.append(tuple(float(v) for v in pose))
            self._record_frame(f)
        pair = self.floor.next_pair(t, T, lambda: _floor_frame(frame()))
        if pair is None:
            return
        if self.truth_perception is not None:
            self._detected_truth(pair, frame())
            return
        up = self.floor.segment(pair)
        base_xy = (pair.T2[0, 3], pair.T2[1, 3])
        for s in up.sightings:         # the far guess of every sighting, as the far_guess node does it,
            # cut from the (rectified) frame the detections' pixels belong to
            self._far(s.track_id, up.frame.rgb, s.detection.bbox, s.detection.mask, (s.x, s.y), base_xy)
        if self.recorder is not None:
            self.recorder.detections(up.sightings, self.floor.pending, self.guesser, self.time())

    def _detected_truth(self, pair, f) -> None:
        """Evaluation: the objects the second frame shows instead of the floor segmenter's."""
        base_xy = (pair.T2[0, 3], pair.T2[1, 3])
        for tr, bbox, mask in self.truth_perception.detect(f, tuple(self.w.odom_pose()), pair.t):
            if self.cfg.perception == "true_blobs":
                self._far(tr.id, f.rgb, bbox, mask, (tr.x, tr.y), base_xy)

    def _far(self, track_id, rgb, bbox, mask, xy, base_xy) -> None:
        try:
            obs = self.guesser.observe_crop(track_id, rgb, bbox, mask, xy, base_xy)
        except RuntimeError as e:   # far.model.ModelError: a model of other features
            raise PortError(f"far guess: {e} (retrain: ./sos train far --library)") from None
        if obs.updated:             # every view's scores, for the report (evaluation)
            self.far_scores.setdefault(track_id, []).append([round(obs.scores[q], 4) for q in self.queries])

    def _record_frame(self, f) -> None:
        if self.recorder is not None and self.time() - self._last_record >= self.cfg.record_every_s:
            self._last_record = self.time()
            self.recorder.frame(f, self.time())

    # --------------------------------------------------------------- motion
    def _step(self, v, w) -> None:
        before = self._odom()
        self.w.step(v, w, self.cfg.dt)
        after = self._odom()
        self.travelled += math.hypot(after[0] - before[0], after[1] - before[1])
        if math.hypot(after[0] - self.path[-1][0], after[1] - self.path[-1][1]) > 0.05:
            self.path.append(tuple(after))
            if self.recorder is not None:
                self.recorder.pose(after, self.time())
        self._perceive()

    def navigate_to(self, pose, stop) -> NavOutcome:
        from sos_py.nav.planner import NavStatus
        nav = self.navigator
        g = self.mapper.grid()
        nav.set_grid(g)
        goal_yaw = wire_pose(0.0, 0.0, pose[2])[2] if len(pose) > 2 else None   # the goal's quaternion
        st = nav.start(pose[:2], goal_yaw, self._odom(), self.time())
        if st != NavStatus.ACTIVE:
            return NavOutcome(False, nav.message)
        while True:
            if stop():
                nav.cancel("mission stopped")
                return NavOutcome(False, "stopped")
            if self.mapper.grid() is not g:
                g = self.mapper.grid()
                nav.set_grid(g)
            r = nav.step(self._odom(), self.time(), self.cfg.dt)
            if r.status != NavStatus.ACTIVE:
                if self.floor.pending:      # one more frame, so the pair is not lost
                    self._step(0.0, 0.0)
                return NavOutcome(r.status == NavStatus.SUCCEEDED, r.message)
            self._step(r.v, r.w)

    def capture(self) -> None:
        self._frames.append((self.w.render(), self.T_map_optical()))

    def recognize(self, object_id, xy, queries) -> Recognition:
        """Recognise the object near ``xy`` from the frames captured on the approach (or, when
        there were none, from the current view)."""
        frames = self._frames or [(self.w.render(), self.T_map_optical())]
        self._frames = []
        rec = self.recognizer.recognize(frames, xy)
        self.eval_poses.append((self.time(), tuple(self.w.odom_pose()), tuple(self.w.robot_pose())))
        if self.recorder is not None:
            self.recorder.recognition(object_id, xy, rec, self.time())
        return rec


def _floor_frame(f) -> FloorFrame:
    return FloorFrame(f.rgb, f.depth)


def world_position(ports: SimPorts, track) -> tuple | None:
    """Evaluation: where a track lies in the world frame (the odometry drift undone)."""
    if ports.truth_perception is not None:
        return ports.truth_perception.world_xy.get(track.id)
    T_w = pose_matrix(*ports.w.robot_pose()) @ np.linalg.inv(pose_matrix(*ports.w.odom_pose()))
    return tuple(float(v) for v in (T_w @ np.array([track.x, track.y, 0.0, 1.0]))[:2])
