"""CPU of the robot stack's nodes over one fixed replay of driver data, per cloud rate.

For each ``--cloud-rates`` value, ``robot.launch use_sim_time:=true cloud_rate:=R`` runs on its
own master (``--port``), the driver bag (``sos_py.sim.driver_bag``; recorded first when
``--bag`` does not exist) is played once with ``rosbag play --clock -r RATE`` after the nodes
have subscribed, and each node's CPU time over the playback (psutil, user + system, children
included) is divided by the playback's wall time: 1.0 = one core.

    python -m sos_py.ros.replay_bench --bag out/robot/replay10hz.bag --cloud-rates 0,5 --out out/robot/cpu.json
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

NODES = ("octomap_mapper", "near_recognizer", "cloud_throttle", "floor_segmenter", "far_guess",
         "navigator", "executive", "planner", "viewpoint_planner")
CLOUD = "/camera/depth_registered/points"


def _node_processes(launch_pid: int) -> dict:
    """node name -> psutil.Process of the roslaunch's children (by their __name:= argument)."""
    import psutil
    out = {}
    for p in psutil.Process(launch_pid).children(recursive=True):
        try:
            args = p.cmdline()
        except psutil.Error:
            continue
        for a in args:
            if a.startswith("__name:="):
                out.setdefault(a.split(":=", 1)[1], p)
    return out


def _cpu_s(proc) -> float:
    import psutil
    try:
        t = proc.cpu_times()
        return t.user + t.system + t.children_user + t.children_system
    except psutil.Error:
        return float("nan")


def _cloud_counts(nodes, seen: dict) -> None:
    """Add to ``seen`` (node, connection) -> clouds received so far, from each node's
    getBusStats (message counts: roscpp's byte counts are 32-bit and wrap). Polled during the
    playback: a connection's counts go when its publisher (rosbag play) does."""
    import xmlrpc.client

    import rosgraph
    master = rosgraph.Master("/replay_bench")
    for n in nodes:
        try:
            r = xmlrpc.client.ServerProxy(master.lookupNode("/" + n)).getBusStats("/replay_bench")
        except (OSError, rosgraph.MasterError, xmlrpc.client.Error):
            continue
        sub = (r[2] if isinstance(r[0], int) else r)[1]    # rospy: [code, text, stats]; roscpp: stats
        for topic, conns in sub:
            if topic.startswith(CLOUD):
                for c in conns:
                    seen[(n, topic, c[0])] = max(seen.get((n, topic, c[0]), 0), int(c[2]))


def _wait_subscribed(topics: list[str], timeout_s: float) -> list[str]:
    """Topics still without a subscriber after ``timeout_s`` wall s ([] = all have one)."""
    import rosgraph
    master = rosgraph.Master("/replay_bench")
    end = time.monotonic() + timeout_s
    missing = topics
    while time.monotonic() < end:
        try:
            subs = {t for t, nodes in master.getSystemState()[1] if nodes}
            missing = [t for t in topics if t not in subs]
        except OSError:
            pass
        if not missing:
            return []
        time.sleep(1.0)
    return missing


def run_one(bag: str, cloud_rate: float, play_rate: float, port: int, settle_s: float) -> dict:
    """One launch, one playback: {node: cores} plus the playback's wall s."""
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    launch = subprocess.Popen(["roslaunch", "-p", str(port), "sos_bringup", "robot.launch",
                               "use_sim_time:=true", f"cloud_rate:={cloud_rate:g}"],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        cloud_in = CLOUD + ("_throttled" if cloud_rate > 0 else "")
        missing = _wait_subscribed([CLOUD, cloud_in, "/camera/rgb/image_raw"], 300.0)
        if missing:
            raise RuntimeError(f"robot.launch: no subscriber on {missing} after 300 s")
        time.sleep(settle_s)          # start-up work (model loading) out of the figures
        procs = _node_processes(launch.pid)
        before = {n: _cpu_s(p) for n, p in procs.items()}
        seen0, seen = {}, {}
        _cloud_counts(NODES[:3], seen0)
        t0 = time.monotonic()
        play = subprocess.Popen(["rosbag", "play", "--clock", "-q", "-r", str(play_rate), bag], env=env,
                                stdout=subprocess.DEVNULL)
        while play.poll() is None:
            _cloud_counts(NODES[:3], seen)
            time.sleep(0.5)
        wall = time.monotonic() - t0
        _cloud_counts(NODES[:3], seen)
        if play.returncode != 0:
            raise RuntimeError(f"rosbag play {bag} failed ({play.returncode})")
        cores = {n: round((_cpu_s(p) - before[n]) / wall, 3) for n, p in procs.items() if n in NODES}
        got = {}
        for (n, topic, cid), v in seen.items():
            got[n] = got.get(n, 0) + v - seen0.get((n, topic, cid), 0)
        return {"cloud_rate_hz": cloud_rate, "play_wall_s": round(wall, 1), "cores": cores,
                "clouds_received": got}
    finally:
        launch.send_signal(signal.SIGINT)
        try:
            launch.wait(60)
        except subprocess.TimeoutExpired:
            launch.kill()


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="replay_bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--bag", default="out/robot/replay10hz.bag", help="driver bag (recorded if missing)")
    ap.add_argument("--frames", type=int, default=100, help="frames of a recorded bag (default 100: 10 s at 10 Hz, 1.1 GB)")
    ap.add_argument("--frame-dt", type=float, default=0.1, help="s between a recorded bag's frames (default 0.1: 10 Hz)")
    ap.add_argument("--rate", type=float, default=1.0, help="rosbag play -r (default 1)")
    ap.add_argument("--cloud-rates", default="0,5", help="robot.launch cloud_rate values, Hz (0: no throttle)")
    ap.add_argument("--port", type=int, default=11761, help="port of the bench's own master")
    ap.add_argument("--settle", type=float, default=20.0, help="wall s after start-up before playing")
    ap.add_argument("--out", default=None, help="JSON file for the figures")
    a = ap.parse_args(argv)
    try:
        rates = [float(v) for v in a.cloud_rates.split(",") if v.strip()]
    except ValueError:
        print(f"replay_bench: --cloud-rates wants numbers, got {a.cloud_rates!r}", file=sys.stderr)
        return 2
    if not Path(a.bag).exists():
        from sos_py.sim.driver_bag import record_driver
        rec = record_driver(a.bag, frames=a.frames, frame_dt=a.frame_dt, truth=False)
        print(f"recorded {a.bag}: {rec.images} frames, {rec.size_mb:.0f} MB")
    runs = []
    for r in rates:
        runs.append(run_one(a.bag, r, a.rate, a.port, a.settle))
        c = runs[-1]["cores"]
        print(f"cloud_rate {r:g} Hz: playback {runs[-1]['play_wall_s']} s; " +
              ", ".join(f"{n} {c[n]:.2f}" for n in NODES if n in c) +
              f"; cloud nodes {sum(c.get(n, 0.0) for n in NODES[:3]):.2f} cores; clouds received: "
              + ", ".join(f"{n} {v}" for n, v in runs[-1]["clouds_received"].items()))
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    out = {"bag": a.bag, "play_rate": a.rate, "load_avg_1min": round(load, 2), "runs": runs}
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
