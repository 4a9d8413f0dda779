"""One benchmark trial through the ROS stack: ``roslaunch sos_bringup search.launch lockstep:=true``
on a master of its own, a FindObjects goal, and the report of what came back, scored against the
simulator's ground truth as ``./sos demo`` scores it (``./sos bench mission --stack ros``).

Run in a fresh process per trial (the benchmark does): rospy may be initialised once per process.
"""
from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import tempfile
import threading
import time
from pathlib import Path


# what a trial's bag holds: the mission's decisions and the far stage's inputs and outputs
BAG_TOPICS = ("/mission/meta", "/mission/status", "/mission/found", "/mission/report", "/detections", "/beliefs",
              "/odom", "/map", "/viewpoints", "/plan", "/recognitions", "/tf", "/tf_static", "/clock",
              "/lockstep/step")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Drift:
    """world <- odom at each claim, from the simulator's true and drifting odometry (scoring)."""

    def __init__(self):
        import rospy
        from nav_msgs.msg import Odometry
        self.lock, self.odom, self.true = threading.Lock(), {}, {}
        rospy.Subscriber("odom", Odometry, self._on, callback_args=self.odom, queue_size=50)
        rospy.Subscriber("sim_ground_truth/odom", Odometry, self._on, callback_args=self.true, queue_size=50)

    def _on(self, m, into):
        from sos_py.common.transforms import yaw_of
        p = m.pose.pose
        with self.lock:
            into[m.header.stamp.to_sec()] = (p.position.x, p.position.y, yaw_of(p.orientation))
            if len(into) > 400:
                del into[min(into)]

    def snapshot(self):
        """(odom pose, true pose) at the latest stamp with both, None before the first pair."""
        with self.lock:
            both = set(self.odom) & set(self.true)
            return (self.odom[max(both)], self.true[max(both)]) if both else None

    @staticmethod
    def world_of(snap, x, y) -> tuple[float, float]:
        if snap is None:
            return x, y
        (xo, yo, ao), (xw, yw, aw) = snap
        c, s = math.cos(aw - ao), math.sin(aw - ao)
        dx, dy = x - xo, y - yo
        return xw + c * dx - s * dy, yw + s * dx + c * dy


def _launch(seed, trial, strategy, queries, budget_m, port, log_path, camera):
    args = ["roslaunch", "-p", str(port), "--wait", "sos_bringup", "search.launch", f"seed:={seed}",
            f"trial:={trial}", "lockstep:=true", f"strategy:={strategy}", f"queries:={','.join(queries)}"]
    if camera:
        args.append(f"ideal_camera:={'true' if camera == 'ideal' else 'false'}")
    if budget_m is not None:
        args.append(f"budget_m:={budget_m}")
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_HOSTNAME="127.0.0.1")
    master = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    stack = subprocess.Popen(args, env=env, stdout=open(log_path, "w"), stderr=subprocess.STDOUT,
                             start_new_session=True)
    return master, stack


def _stop(*procs) -> None:
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)


def run_trial_ros(seed: int, queries, strategy: str = "full", trial: int = 0, budget_m: float | None = None,
                  budget_s: float = 900.0, camera: str | None = None, timeout_s: float = 3600.0,
                  bag: str | None = None) -> dict:
    """The trial's report (the keys ``./sos bench mission`` keeps) through the ROS stack;
    ``bag``: a path to ``rosbag record`` the mission's topics (BAG_TOPICS) into."""
    from sos_py.sim.arena import DEFAULT_QUERIES
    queries = list(queries or DEFAULT_QUERIES)
    port = free_port()
    log_path = Path(tempfile.mkdtemp(prefix="sos_ros_trial_")) / "roslaunch.log"
    t_wall = time.time()
    master, stack = _launch(seed, trial, strategy, queries, budget_m, port, log_path, camera)
    os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_HOSTNAME="127.0.0.1")
    rec = subprocess.Popen(["rosbag", "record", "-O", str(bag), *BAG_TOPICS], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, start_new_session=True) if bag else None
    try:
        return _mission(seed, trial, strategy, queries, budget_s, timeout_s, t_wall, log_path)
    finally:
        _stop(*([rec] if rec else []), stack, master)


class Stalled(RuntimeError):
    """The ROS stack stopped advancing (in a strict lockstep the clock stands still)."""


def wait_result(client, timeout_s: float, stall_s: float = 120.0, poll_s: float = 0.2) -> None:
    """Wait in wall time for an actionlib goal's end (its wait_for_result counts in sim time,
    which never ends when a lockstep stalls); raise Stalled naming the simulated time at which
    the clock stopped for ``stall_s``, TimeoutError after ``timeout_s``."""
    import rospy
    from actionlib import SimpleGoalState
    end = time.monotonic() + timeout_s
    last_t, last_change = rospy.get_time(), time.monotonic()
    while client.simple_state != SimpleGoalState.DONE:
        now = time.monotonic()
        if rospy.is_shutdown():
            raise RuntimeError("rospy shut down while waiting for the result")
        if now > end:
            raise TimeoutError(f"no result in {timeout_s:.0f} s (simulated time {rospy.get_time():.1f} s)")
        t = rospy.get_time()
        if t != last_t:
            last_t, last_change = t, now
        elif now - last_change > stall_s:
            raise Stalled(f"the ROS stack stalled: the simulated clock stood at {t:.2f} s for {stall_s:.0f} s")
        time.sleep(poll_s)


def _mission(seed, trial, strategy, queries, budget_s, timeout_s, t_wall, log_path) -> dict:
    import actionlib
    import rospy

    from sos_msgs.msg import FindObjectsAction, FindObjectsGoal, GroundTruthObjectArray, MissionStatus
    from sos_py.report.summary import score
    rospy.init_node(f"sos_bench_trial_{os.getpid()}", anonymous=False, disable_signals=True)
    drift = _Drift()
    events = []
    rospy.Subscriber("mission/status", MissionStatus, lambda m: events.append(_event(m)), queue_size=1000)
    client = actionlib.SimpleActionClient("find_objects", FindObjectsAction)
    if not client.wait_for_server(rospy.Duration(300)):
        raise RuntimeError(f"the ROS stack did not start (no find_objects server); see {log_path}")
    truth_msg = rospy.wait_for_message("sim_ground_truth/objects", GroundTruthObjectArray, timeout=120)
    claimed = {}

    def feedback(fb):           # the odometry drift when each claim was made
        for q in fb.found_so_far:
            if q not in claimed:
                claimed[q] = drift.snapshot()
    client.send_goal(FindObjectsGoal(queries=queries, strategy=strategy, time_budget_s=budget_s),
                     feedback_cb=feedback)
    try:
        wait_result(client, timeout_s)
    except (Stalled, TimeoutError) as e:
        raise RuntimeError(f"FindObjects: {e}; see {log_path}") from None
    res = client.get_result()
    truth = [{"id": int(o.id), "class_name": o.class_name, "x": o.pose.position.x, "y": o.pose.position.y}
             for o in truth_msg.objects]
    found = []
    for f in res.found:
        x, y = drift.world_of(claimed.get(f.query) or drift.snapshot(), f.position.point.x, f.position.point.y)
        found.append({"query": f.query, "x": x, "y": y, "x_odom": f.position.point.x,
                      "y_odom": f.position.point.y})
    summary = score(found, truth, queries)
    status = res.message.split(":")[0] if res.message else "failed"
    return {"strategy": strategy, "seed": seed, "trial": trial, "stack": "ros", "status": status,
            "message": res.message, "queries": queries, "found": found, **summary,
            "path_length_m": round(float(res.distance_m), 3), "sim_s": round(float(res.elapsed_s), 2),
            "wall_s": round(time.time() - t_wall, 2), "recognitions": None, "viewpoints_visited": None,
            "events": events, "log": str(log_path)}


def _event(m) -> dict:
    """A mission/status message as ./sos demo's report.json holds the event."""
    try:
        data = json.loads(m.data_json) if m.data_json else {}
    except ValueError:
        data = {"data_json": m.data_json}
    return {"phase": m.phase, "message": m.message, "t": float(m.elapsed_s),
            "path_length_m": float(m.distance_m), "data": data}
