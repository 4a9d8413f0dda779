"""Write a mission to a rosbag (rosbag's Python API needs no master) under the topic names
the live stack publishes and ``launch/record.launch`` records (``mission/topics.py``), so
``./sos inspect`` reads both alike. Frame ``odom`` (the map frame of the stack: odom at start).

Beyond the report topics of ``topics.REPORT_TOPICS`` (``/odom`` every 5 cm, ``/map`` every 5 s
and at the end, ``/record/rgb/image_raw`` 320x240 at ``record_every_s``), it writes what the
stack publishes for rviz: ``/detections``, ``/beliefs``, ``/viewpoints``, ``/viewpoint_poses``,
``/cvops``, ``/cvop_map``, ``/plan``, ``/plan_path``, and ``/path`` (nav_msgs/Path, the path so
far: the demo's only topic the live stack has not).
"""
from __future__ import annotations

import json
import math

import numpy as np


def _stamp(t):
    import rospy
    return rospy.Time.from_sec(max(float(t), 1e-3))


def _quat(yaw):
    from geometry_msgs.msg import Quaternion
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def grid_msg(grid, t):
    from nav_msgs.msg import OccupancyGrid
    m = OccupancyGrid()
    m.header.stamp, m.header.frame_id = _stamp(t), "odom"
    m.info.resolution = float(grid.resolution)
    m.info.height, m.info.width = (int(v) for v in grid.data.shape)
    m.info.origin.position.x, m.info.origin.position.y = float(grid.origin_x), float(grid.origin_y)
    m.info.origin.orientation.w = 1.0
    m.data = np.asarray(grid.data, np.int8).ravel().tolist()
    return m


def path_msg(path, t):
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    m = Path()
    m.header.stamp, m.header.frame_id = _stamp(t), "odom"
    for x, y, yaw in path:
        p = PoseStamped()
        p.header.frame_id = "odom"
        p.pose.position.x, p.pose.position.y = float(x), float(y)
        p.pose.orientation = _quat(float(yaw))
        m.poses.append(p)
    return m


class BagRecorder:
    def __init__(self, path, every_s: float = 5.0):
        import rosbag
        self.bag = rosbag.Bag(str(path), "w")
        self.every = every_s
        self._last_map = -1e9
        self.grid_fn = None
        self.path_fn = None
        self.closed = False

    def write(self, topic, msg, t):
        if not self.closed:
            self.bag.write(topic, msg, _stamp(t))

    def string(self, topic, obj, t):
        from std_msgs.msg import String
        self.write(topic, String(json.dumps(obj)), t)

    def truth(self, objects, t=0.0):
        from sos_msgs.msg import GroundTruthObject, GroundTruthObjectArray
        a = GroundTruthObjectArray()
        for o in objects:
            g = GroundTruthObject()
            g.id, g.class_name = int(o.id), o.class_name
            g.pose.position.x, g.pose.position.y = float(o.x), float(o.y)
            g.pose.orientation = _quat(float(o.yaw))
            g.size.x, g.size.y, g.size.z = (float(v) for v in o.size)
            a.objects.append(g)
        self.write("/sim_ground_truth/objects", a, t)

    def event(self, ev, strategy, queries, found, budget_s):
        for topic, m in event_msgs(ev, strategy, queries, found, budget_s, _stamp(ev.t)):
            self.write("/" + topic, m, ev.t)
        if ev.t - self._last_map >= self.every and self.grid_fn is not None:
            self._last_map = ev.t
            self.write("/map", grid_msg(self.grid_fn(), ev.t), ev.t)
            self.write("/path", path_msg(self.path_fn(), ev.t), ev.t)

    def pose(self, p, t):
        from nav_msgs.msg import Odometry
        m = Odometry()
        m.header.stamp, m.header.frame_id, m.child_frame_id = _stamp(t), "odom", "base_footprint"
        m.pose.pose.position.x, m.pose.pose.position.y = float(p[0]), float(p[1])
        m.pose.pose.orientation = _quat(float(p[2]))
        self.write("/odom", m, t)

    def frame(self, f, t):
        import cv2
        from sensor_msgs.msg import Image
        small = cv2.resize(f.rgb, (320, 240), interpolation=cv2.INTER_AREA)
        m = Image()
        m.header.stamp, m.header.frame_id = _stamp(t), "camera_rgb_optical_frame"
        m.height, m.width, m.encoding, m.step = 240, 320, "rgb8", 960
        m.data = small.tobytes()
        self.write("/record/rgb/image_raw", m, t)

    def detections(self, sightings, pending, guesser, t):
        """What the floor_segmenter and far_guess nodes publish for a segmented pair."""
        from std_msgs.msg import Header

        from sos_msgs.msg import ExistenceBeliefArray
        from sos_py.ros.messages import existence_belief, floor_object_array
        h = Header(stamp=_stamp(t), frame_id="odom")
        a = floor_object_array(sightings, h, pending)
        self.write("/detections", a, t)
        b = ExistenceBeliefArray(header=h)
        for o in a.objects:
            b.beliefs.append(existence_belief(o.id, o.ground_pose, guesser.summary(o.id), guesser.queries,
                                              guesser.belief.is_candidate(o.id), h))
        self.write("/beliefs", b, t)

    def publish(self, kind, data, t):
        for topic, msg in build_msgs(kind, data, t, self.grid_fn() if self.grid_fn else None):
            self.write(topic, msg, t)

    def recognition(self, oid, xy, rec, t):
        from sos_msgs.msg import RecognitionResult
        m = RecognitionResult()
        m.header.stamp, m.header.frame_id = _stamp(t), "odom"
        m.object_id, m.success = max(0, int(oid)), rec.label is not None
        m.status, m.error = rec.status, rec.message
        p = rec.xy or xy
        m.position.x, m.position.y = float(p[0]), float(p[1])
        m.classes = list(rec.probabilities)       # every model class, as the node answers
        m.probabilities = [float(v) for v in rec.probabilities.values()]
        m.best_class, m.confidence = rec.label or "", float(rec.probability)
        m.n_points, m.n_frames = int(rec.n_points), int(rec.frames)
        self.write("/recognitions", m, t)

    def close(self, t=None):
        if self.closed:
            return
        if self.grid_fn is not None and t is not None:
            self.write("/map", grid_msg(self.grid_fn(), t), t)
            self.write("/path", path_msg(self.path_fn(), t), t)
        self.closed = True
        self.bag.close()


def found_msg(f, frame: str = "odom"):
    """A find (``mission.model.Found``) as the executive and the bag give it."""
    from sos_msgs.msg import FoundObject
    m = FoundObject()
    m.query, m.object_id, m.confidence = f.query, max(0, int(f.object_id)), float(f.probability)
    m.position.header.frame_id = frame
    m.position.point.x, m.position.point.y = float(f.x), float(f.y)
    return m


def status_msg(ev, strategy, queries, found, budget_s, stamp, frame: str = "odom"):
    """A mission event (``mission.model.Event``) as ``mission/status``: the same on both stacks."""
    from sos_msgs.msg import MissionStatus
    m = MissionStatus()
    m.header.stamp, m.header.frame_id = stamp, frame
    m.phase, m.strategy, m.queries = ev.phase, strategy, list(queries)
    m.found = [found_msg(f, frame) for f in found]
    m.n_candidates = int(len(ev.data.get("candidates", [])))
    m.distance_m, m.elapsed_s, m.budget_s = ev.path_length_m, ev.t, budget_s
    m.message = ev.message
    m.data_json = json.dumps(ev.data)
    return m


def event_msgs(ev, strategy, queries, found, budget_s, stamp, frame: str = "odom") -> list:
    """(topic, message) pairs of a mission event: ``mission/status``, and ``mission/found`` when
    the event is a find (the newest of ``found``)."""
    m = status_msg(ev, strategy, queries, found, budget_s, stamp, frame)
    out = [("mission/status", m)]
    if ev.phase == "recognize" and ev.data.get("found") and m.found:
        out.append(("mission/found", m.found[-1]))
    return out


def build_msgs(kind, data, t, grid=None) -> list:
    """(topic, message) pairs for what the mission core publishes (viewpoints, cvops, plan)."""
    out = []
    if kind == "viewpoints":
        from sos_msgs.msg import Viewpoint, ViewpointArray
        a = ViewpointArray()
        a.header.stamp, a.header.frame_id = _stamp(t), "odom"
        for v in data:
            m = Viewpoint()
            m.id, m.object_ids = int(v.id), [max(0, int(o)) for o in v.object_ids]
            m.success_per_blob = [float(v.success_by_object.get(o, 0.0)) for o in v.object_ids]
            m.pose.position.x, m.pose.position.y = float(v.pose[0]), float(v.pose[1])
            m.pose.orientation = _quat(float(v.pose[2]))
            m.potential, m.success_probability = float(v.potential), float(v.success_probability)
            m.path_length_m = float(v.path_length_m) if math.isfinite(v.path_length_m) else -1.0
            m.approach = path_msg(v.approach, t)
            a.viewpoints.append(m)
        out.append(("/viewpoints", a))
        from geometry_msgs.msg import Pose, PoseArray
        pa = PoseArray()
        pa.header = a.header
        for v in data:      # rviz shows PoseArray, not our Viewpoint message
            q = Pose()
            q.position.x, q.position.y = float(v.pose[0]), float(v.pose[1])
            q.orientation = _quat(float(v.pose[2]))
            pa.poses.append(q)
        out.append(("/viewpoint_poses", pa))
    elif kind == "cvops" and grid is not None:
        from sos_msgs.msg import CvopGrid
        for oid, cv in data.items():
            m = CvopGrid()
            m.header.stamp, m.header.frame_id = _stamp(t), "odom"
            m.object_id = max(0, int(oid))
            m.info.resolution = float(grid.resolution)
            m.info.height, m.info.width = (int(v) for v in cv.shape)
            m.info.origin.position.x, m.info.origin.position.y = float(grid.origin_x), float(grid.origin_y)
            m.info.origin.orientation.w = 1.0
            m.data = np.asarray(cv, np.float32).ravel().tolist()
            out.append(("/cvops", m))
        if data:            # all CVOPs as one OccupancyGrid (0-100) for rviz's Map display
            from nav_msgs.msg import OccupancyGrid
            stack = np.max(np.stack([np.asarray(c, float) for c in data.values()]), axis=0)
            g = OccupancyGrid()
            g.header.stamp, g.header.frame_id = _stamp(t), "odom"
            g.info = m.info
            g.data = np.clip(np.round(stack * 100), 0, 100).astype(np.int8).ravel().tolist()
            out.append(("/cvop_map", g))
    elif kind == "plan":
        from sos_msgs.msg import SearchPlan
        m = SearchPlan()
        m.header.stamp, m.header.frame_id = _stamp(t), "odom"
        m.expected_utility, m.optimal = float(data["expected_utility"]), bool(data["optimal"])
        m.utility_bound, m.chosen_viewpoints = float(data["bound"]), [int(v) for v in data["chosen"]]
        m.planning_ms = float(data["ms"])
        out.append(("/plan", m))
        vp = {v["id"]: v for v in data.get("viewpoints", [])}
        out.append(("/plan_path", path_msg([vp[i]["pose"] for i in data["chosen"] if i in vp], t)))
    return out
