"""The mission core's ports on the ROS stack (``mission.model.Ports``), for the executive node.

Blobs are built from the floor segmenter's tracks and the far guess's beliefs by the same
``mission.model.blob_from`` the lockstep ports use; navigation is the ``move_base`` action, near
recognition the ``recognize`` and ``capture`` services. With ``lockstep`` (the simulator in strict
lockstep, ``ros/lockstep.py``) every read waits until the tick's detections, beliefs, map and
odometry have all arrived, and a frame pair left waiting after a goal gets its second frame.
A perception node that restarts (its /diagnostics status names another process) is a notice
the mission reports (``notices()``).
"""
from __future__ import annotations

import math
import threading
import time

import actionlib
import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from visualization_msgs.msg import Marker, MarkerArray

from sos_msgs.msg import CvopGrid, ExistenceBeliefArray, FloorObjectArray, GroundTruthObjectArray, SearchPlan
from sos_msgs.msg import RecognitionResult
from sos_msgs.msg import ViewpointArray
from sos_msgs.srv import Recognize, RecognizeRequest
from std_srvs.srv import Trigger
from sos_py.common.health import Restarts
from sos_py.common.wire import decimal_of_f32
from sos_py.ros.tfwait import lookup_at
from sos_py.common.transforms import quat_of_yaw, yaw_of
from sos_py.mission.model import NavOutcome, Recognition, blob_from
from sos_py.mission.record import build_msgs
from sos_py.near.answer import ERROR, recognition
from sos_py.nav.grid import Grid

from .lockstep import Inputs
from .messages import far_summary_of, stamp_of, track_of

INPUTS = ("detections", "beliefs", "map", "odom")


class RosPorts:
    def __init__(self, map_frame: str, base_frame: str, known: list[str], nav_timeout_s: float,
                 recognize_timeout_s: float, lockstep: bool = False, lockstep_timeout_s: float = 30.0,
                 view_every_m: float = 0.3, view_every_rad: float = 0.35, settle_s: float = 0.3,
                 settle_timeout_s: float = 5.0, diag=None):
        """``diag``: the node's ``ros.diagnostics.Diagnostics`` (inputs, tf, errors), or None."""
        self.map_frame, self.base_frame = map_frame, base_frame
        self.known = list(known)
        self.nav_timeout, self.rec_timeout = nav_timeout_s, recognize_timeout_s
        self.lockstep, self.lockstep_timeout = lockstep, lockstep_timeout_s
        self.settle_s, self.settle_timeout = settle_s, settle_timeout_s
        self.view_gate = (view_every_m, view_every_rad)
        self.inputs = Inputs(INPUTS)
        self.diag = diag
        self.lock = threading.Lock()
        self._tracks, self._far, self._pending, self._grid, self._truth = {}, {}, False, None, None
        self._odom_last, self.travelled, self._views, self._view_last = None, 0.0, [], None
        self.t0 = rospy.get_time()
        self.tf = tf2_ros.Buffer()
        self._tfl = tf2_ros.TransformListener(self.tf)
        rospy.Subscriber("detections", FloorObjectArray, self._on_dets, queue_size=50)
        rospy.Subscriber("beliefs", ExistenceBeliefArray, self._on_beliefs, queue_size=50)
        rospy.Subscriber("map", OccupancyGrid, self._on_map, queue_size=5)
        rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=50)
        self.restarts, self._notices = Restarts(), []
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diagnostics, queue_size=20)
        self.move_base = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.step_pub = rospy.Publisher("lockstep/step", TwistStamped, queue_size=5) if lockstep else None
        self.pubs = {"/viewpoints": rospy.Publisher("viewpoints", ViewpointArray, queue_size=2, latch=True),
                     "/cvops": rospy.Publisher("cvops", CvopGrid, queue_size=20),
                     "/plan": rospy.Publisher("plan", SearchPlan, queue_size=2, latch=True),
                     "/viewpoint_poses": rospy.Publisher("viewpoint_poses", PoseArray, queue_size=2, latch=True),
                     "/cvop_map": rospy.Publisher("cvop_map", OccupancyGrid, queue_size=2, latch=True),
                     "/plan_path": rospy.Publisher("plan_path", Path, queue_size=2, latch=True)}
        self.markers = rospy.Publisher("candidates", MarkerArray, queue_size=2, latch=True)
        # every answer, for the recording (mission/topics.py): what ./sos inspect draws as visits
        self.recognitions = rospy.Publisher("recognitions", RecognitionResult, queue_size=20)
        self._truth_sub = None

    # --------------------------------------------------------------- callbacks
    def _saw(self, topic: str, stamp: float) -> None:
        self.inputs.saw(topic, stamp)
        if self.diag:
            self.diag.ok(topic)

    def _error(self, message: str) -> None:
        rospy.logwarn("executive: %s", message)
        if self.diag:
            self.diag.error(message)

    def _on_dets(self, msg):
        with self.lock:
            for d in msg.objects:
                self._tracks[int(d.id)] = track_of(d)
            self._pending = bool(msg.pending)
        self._saw("detections", msg.header.stamp.to_sec())

    def _on_beliefs(self, msg):
        with self.lock:
            for b in msg.beliefs:
                self._far[int(b.object_id)] = far_summary_of(b)
        self._saw("beliefs", msg.header.stamp.to_sec())

    def _on_map(self, msg):
        if abs(yaw_of(msg.info.origin.orientation)) > 1e-3:
            rospy.logwarn_throttle(30, "map origin is rotated; the mission assumes an axis-aligned grid")
        try:
            g = Grid.from_flat(msg.data, msg.info.width, msg.info.height, decimal_of_f32(msg.info.resolution),
                               msg.info.origin.position.x, msg.info.origin.position.y)
        except ValueError as e:         # data shorter than width x height: the last good map stays
            if self.diag:
                self.diag.refuse("map", "bad grid", f"executive: map refused: {e}")
            else:
                rospy.logwarn_throttle(30, "executive: map refused: %s", e)
            return
        with self.lock:
            self._grid = g
        self._saw("map", msg.header.stamp.to_sec())

    def _on_odom(self, msg):
        p = msg.pose.pose.position
        yaw = yaw_of(msg.pose.pose.orientation)
        with self.lock:
            if self._odom_last is not None:
                self.travelled += math.hypot(p.x - self._odom_last[0], p.y - self._odom_last[1])
            self._odom_last = (p.x, p.y)
            last = self._view_last
            # a view for the search coverage where the map takes a cloud (its insertion gate)
            if last is None or math.hypot(p.x - last[0], p.y - last[1]) >= self.view_gate[0] or \
                    abs(math.remainder(yaw - last[2], 2 * math.pi)) >= self.view_gate[1]:
                self._view_last = (p.x, p.y, yaw)
                self._views.append((p.x, p.y, yaw))
        self._saw("odom", msg.header.stamp.to_sec())

    def _on_diagnostics(self, msg):
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            if "started" in values:
                note = self.restarts.seen(st.name.split(":")[0], values["started"], values.get("pid", ""))
                if note:
                    rospy.logwarn("executive: %s", note)
                    with self.lock:
                        self._notices.append(note)

    def _on_truth(self, msg):
        self._truth = [(o.class_name, o.pose.position.x, o.pose.position.y, yaw_of(o.pose.orientation))
                       for o in msg.objects]

    # --------------------------------------------------------------- lockstep
    def sync(self) -> None:
        """Lockstep: wait until every input of the current tick has arrived."""
        if self.lockstep and not self.inputs.wait_for(rospy.get_time(), self.lockstep_timeout, rospy.is_shutdown):
            rospy.logwarn("executive: lockstep inputs incomplete at %.2f s: %s", rospy.get_time(),
                          self.inputs.stamps)

    def still_step(self) -> None:
        """Lockstep: one control period standing still, and wait for its inputs."""
        t = rospy.get_time()
        cmd = TwistStamped()
        cmd.header.stamp = stamp_of(t)
        self.step_pub.publish(cmd)
        if self.inputs.wait_past(t, self.lockstep_timeout, rospy.is_shutdown) is None:
            rospy.logwarn("executive: lockstep: no tick after %.2f s", t)

    # --------------------------------------------------------------- ports
    def reset(self):
        """A new mission: nothing of the last one's detections, beliefs or path."""
        with self.lock:
            self._tracks, self._far, self._views, self._view_last = {}, {}, [], None
            self.travelled, self.t0, self._notices = 0.0, rospy.get_time(), []

    def wait_ready(self, timeout_s: float) -> str:
        """'' when map, tf and move_base are there; else what is missing. Wall time: in lockstep
        the simulated clock stands still until the mission moves."""
        end = time.monotonic() + timeout_s
        while not rospy.is_shutdown() and time.monotonic() < end:
            if self._grid is not None and self._pose_or_none() is not None:
                break
            time.sleep(0.2)
        if self._grid is None:
            return "no map received on 'map'"
        if self._pose_or_none() is None:
            return f"no tf {self.map_frame} -> {self.base_frame}"
        while not self.move_base.wait_for_server(rospy.Duration(0.5)):
            if rospy.is_shutdown() or time.monotonic() > end:
                return "no move_base action server"
        return ""

    def blobs(self):
        self.sync()
        with self.lock:
            return [blob_from(self._tracks[i], self._far.get(i)) for i in sorted(self._tracks)]

    def grid(self):
        with self.lock:
            return self._grid

    def _pose_or_none(self, timeout_s: float = 0.2):
        try:
            t = lookup_at(self.tf, self.map_frame, self.base_frame, rospy.Time(0), timeout_s)
        except (tf2_ros.LookupException, tf2_ros.ExtrapolationException, tf2_ros.ConnectivityException) as e:
            if self.diag:
                self.diag.tf_failed(self.map_frame, self.base_frame, e)
            return None
        if self.diag:
            self.diag.tf(self.map_frame, self.base_frame, t)
        tr = t.transform
        return (tr.translation.x, tr.translation.y, yaw_of(tr.rotation))

    def robot_pose(self):
        p = self._pose_or_none()
        return p if p is not None else (0.0, 0.0, 0.0)

    def views(self):
        with self.lock:
            return list(self._views)

    def distance_travelled(self):
        return self.travelled

    def time(self):
        return rospy.get_time() - self.t0

    def known_objects(self):
        return self.known

    def notices(self):
        with self.lock:
            out, self._notices = self._notices, []
        return out

    def navigate_to(self, pose, stop) -> NavOutcome:
        g = MoveBaseGoal()
        g.target_pose.header.frame_id = self.map_frame
        g.target_pose.header.stamp = rospy.Time.now()
        g.target_pose.pose.position.x, g.target_pose.pose.position.y = float(pose[0]), float(pose[1])
        q = quat_of_yaw(float(pose[2]))
        o = g.target_pose.pose.orientation
        o.x, o.y, o.z, o.w = q
        self.move_base.send_goal(g)
        out = self._wait_result(stop)
        if self.lockstep:
            self.sync()
            if self._pending:             # one more frame, so the pair is not lost
                self.still_step()
        elif out.ok and self.settle_s > 0:
            self.settle()
        return out

    def settle(self) -> bool:
        """Real time: what the mission decides at a reached goal comes from frames taken there, as
        in lockstep (deciding at once used detections of frames taken on the way, and a pair started
        at arrival was never seen). Waits, bounded in wall time, until detections and beliefs are
        stamped ``settle_s`` after arrival (a frame pair's gap: its second frame is answered)."""
        t = rospy.get_time() + self.settle_s
        if self.inputs.wait_for(t, self.settle_timeout, rospy.is_shutdown, names=("detections", "beliefs")):
            return True
        rospy.logwarn("executive: no detections and beliefs of %.2f s (a goal reached %.2f s before) within "
                      "%.1f s wall (newest: %s): deciding on what there is", t, self.settle_s,
                      self.settle_timeout, self.inputs.stamps)
        return False

    def _wait_result(self, stop) -> NavOutcome:
        end = rospy.get_time() + self.nav_timeout
        while not rospy.is_shutdown():
            if self.move_base.wait_for_result(rospy.Duration(0.1)):
                st = self.move_base.get_state()
                return NavOutcome(st == actionlib.GoalStatus.SUCCEEDED, self.move_base.get_goal_status_text())
            if stop() or rospy.get_time() > end:
                self.move_base.cancel_goal()
                self.move_base.wait_for_result(rospy.Duration(5.0))
                return NavOutcome(False, "stopped" if stop() else "navigation timed out")
        return NavOutcome(False, "shutdown")

    def capture(self) -> None:
        """The near recognizer stores its newest cloud as an approach frame
        (``near_recognizer/capture``): the frames the next recognition registers."""
        self._frames = getattr(self, "_frames", 0) + 1
        try:
            rospy.wait_for_service("near_recognizer/capture", timeout=min(2.0, self.rec_timeout))
            res = rospy.ServiceProxy("near_recognizer/capture", Trigger)()
        except (rospy.ROSException, rospy.ServiceException) as e:
            self._error(f"no approach frame captured: {e}")
            return
        if not res.success:
            self._error(res.message)

    def recognize(self, object_id, xy, queries) -> Recognition:
        req = RecognizeRequest()
        req.target = PointStamped()
        req.target.header.frame_id, req.target.header.stamp = self.map_frame, rospy.Time.now()
        req.target.point.x, req.target.point.y = float(xy[0]), float(xy[1])
        req.queries = list(queries)   # the answer's best class is over every model class anyway
        # the captured approach frames when there are any, else this many buffered ones
        req.n_frames = int(getattr(self, "_frames", 0) or 0)
        self._frames = 0
        try:
            rospy.wait_for_service("recognize", timeout=self.rec_timeout)
            res = rospy.ServiceProxy("recognize", Recognize)(req).result
        except (rospy.ROSException, rospy.ServiceException) as e:
            self._error(f"recognize service: {e}")
            return Recognition(None, 0.0, message=f"recognize service: {e}", failed=True, status=ERROR)
        res.object_id, res.header.stamp = max(0, int(object_id)), rospy.Time.now()
        self.recognitions.publish(res)
        pos = (res.position.x, res.position.y) if res.n_points else None
        return recognition(res.status or ERROR, res.classes, res.probabilities, res.n_points, res.n_returns,
                           res.n_frames, len(res.frame_status) or 1, pos, res.error)

    def truth(self):
        if self._truth_sub is None:   # only an oracle mission ever subscribes to ground truth
            self._truth_sub = rospy.Subscriber("sim_ground_truth/objects", GroundTruthObjectArray,
                                               self._on_truth, queue_size=1)
            end = time.monotonic() + 5.0
            while self._truth is None and time.monotonic() < end and not rospy.is_shutdown():
                time.sleep(0.1)
        return self._truth or []

    def publish(self, kind, data):
        t = rospy.get_time()
        if kind == "blobs":
            self._markers(data)
            return
        for topic, msg in build_msgs(kind, data, max(t, 1e-3), self.grid()):
            msg.header.frame_id = self.map_frame
            self.pubs[topic].publish(msg)

    def _markers(self, blobs):
        arr = MarkerArray()
        clear = Marker()
        clear.action = Marker.DELETEALL
        arr.markers.append(clear)
        for b, sim in blobs:
            m = Marker()
            m.header.frame_id, m.header.stamp = self.map_frame, rospy.Time.now()
            m.ns, m.id, m.type = "ep", int(b.id), Marker.TEXT_VIEW_FACING
            m.pose.position.x, m.pose.position.y, m.pose.position.z = b.x, b.y, 0.3
            m.pose.orientation.w = 1.0
            m.scale.z = 0.15
            m.color.a, m.color.r, m.color.g = 1.0, 1.0 if sim else 0.6, 0.2 if sim else 0.6
            m.color.b = 0.2 if sim else 0.6
            m.text = f"{b.id}: " + (", ".join(f"{q} {e:.2f}" for q, e in sim.items()) if sim else "-")
            arr.markers.append(m)
        self.markers.publish(arr)

