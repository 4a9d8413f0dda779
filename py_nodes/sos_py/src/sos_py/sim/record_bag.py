"""Record a short simulator drive to a rosbag without ROS running (rosbag's API needs no master).

The robot drives straight at ``speed`` through a seeded arena (the ROS-free World); every
simulator step writes /clock, odom, /tf (odom -> base_footprint) and the true pose, every
``frame_dt`` the Kinect frame (rgb8 image, 32FC1 depth, both camera_infos), as the `simulator`
node publishes them; /tf_static holds the URDF's fixed chain base_footprint -> ... ->
camera_rgb_optical_frame (what robot_state_publisher adds), and sim_ground_truth/objects the
truth beside it (at the start and once per simulated second, as the node does).

    python -m sos_py.sim.record_bag out/floor/drive.bag --seed 1 --frames 9 --frame-dt 0.5

Images are recorded at 2 Hz by default (the node's 10 Hz costs 2.1 MB per frame): the floor
segmenter needs ~0.25 m between the frames it compares, so a short bag must space its frames.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

TOPICS = {
    "clock": "/clock",
    "rgb": "/camera/rgb/image_raw",
    "rgb_info": "/camera/rgb/camera_info",
    "depth": "/camera/depth_registered/image_raw",
    "depth_info": "/camera/depth_registered/camera_info",
    "odom": "/odom",
    "tf": "/tf",
    "tf_static": "/tf_static",
    "gt_objects": "/sim_ground_truth/objects",
    "gt_odom": "/sim_ground_truth/odom",
}
URDF = Path("src/sos_bringup/urdf/turtlebot2_kinect.urdf")
COMPRESSIONS = ("none", "bz2", "lz4")


@dataclass
class Recording:
    path: str
    images: int
    steps: int
    duration_s: float           # simulated
    distance_m: float           # truth
    counts: dict = field(default_factory=dict)
    size_mb: float = 0.0
    wall_s: float = 0.0
    bumped: str | None = None
    truth_ahead: list = field(default_factory=list)   # (class, distance m) of objects in view at the start


def _check(name, value, lo, hi):
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {value}")


def record(path, seed: int = 1, frames: int = 9, frame_dt: float = 0.5, rate: float = 10.0,
           speed: float = 0.3, start: tuple | None = None, noise_seed: int = 0,
           compression: str = "none", arena=None, camera: str | None = None) -> Recording:
    """Drive straight and write the bag to ``path``; returns what was written.

    ``start`` (x, y, yaw in the world frame) teleports the robot first (odometry restarts
    there, so odom = world as in the simulator). ``camera`` is 'ideal', 'realistic' or None
    (kinect.yaml's realism). ValueError on bad arguments.
    """
    import rosbag
    from rosgraph_msgs.msg import Clock
    from tf2_msgs.msg import TFMessage

    from sos_py.common.config import data_path
    from sos_py.sim import ros_convert as rc
    from sos_py.sim.arena import generate_arena
    from sos_py.sim.camera_model import KinectRealism, camera_choice
    from sos_py.sim.urdf import link_transform
    from sos_py.sim.world import World

    if not isinstance(frames, int) or not 1 <= frames <= 200:
        raise ValueError(f"frames must be an integer in [1, 200], got {frames!r}")
    _check("rate", rate, 1.0, 30.0)
    _check("frame_dt", frame_dt, 1.0 / rate - 1e-9, 10.0)
    _check("speed", speed, -0.7, 0.7)
    if compression not in COMPRESSIONS:
        raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
    every = max(1, int(round(frame_dt * rate)))
    if abs(every / rate - frame_dt) > 1e-6:
        raise ValueError(f"frame_dt {frame_dt} s is not a multiple of the step 1/{rate} s")
    wall0 = time.monotonic()
    F = rc.FRAMES
    dt = 1.0 / rate
    world = World(arena if arena is not None else generate_arena(seed), seed=noise_seed,
                  sensor=KinectRealism.from_yaml(camera_choice(camera)))
    try:
        if start is not None:
            world.set_robot_pose(*start)
        urdf = data_path(URDF).read_text()
        T = link_transform(urdf, F["base"], F["camera"])
        if np.abs(T - world.T_base_optical).max() > 2e-3:
            raise ValueError(f"{URDF} disagrees with robot.yaml's camera mount: the images would "
                             "not match the tf chain")
        x0, y0, _ = world.robot_pose()
        truth = world.object_truth()
        ahead = []
        cam, T_wo = world.camera, world.T_world_optical()
        for o in truth:
            p = np.linalg.inv(T_wo) @ np.array([o.x, o.y, o.z, 1.0])
            if p[2] > 0.3:
                u, v = cam.project(p[None, :3])[0]
                if 0 <= u < cam.width and 0 <= v < cam.height:
                    ahead.append((o.class_name, round(float(math.hypot(o.x - x0, o.y - y0)), 2)))
        steps = 1 + (frames - 1) * every
        counts = dict.fromkeys(TOPICS, 0)
        rec = Recording(str(path), frames, steps, 0.0, 0.0, counts, truth_ahead=sorted(ahead, key=lambda a: a[1]))
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with rosbag.Bag(str(path), "w", compression=compression) as bag:
            def write(key, msg, t):
                bag.write(TOPICS[key], msg, t)
                counts[key] += 1

            for k in range(steps):
                # the simulator steps, then publishes the frame at the new time (never t = 0)
                r = world.step(speed, 0.0, dt)
                if r.bumped and rec.bumped is None:
                    rec.bumped = r.bumped
                t = rc.stamp(world.time)
                write("clock", Clock(clock=t), t)
                if k == 0:
                    static = rc.urdf_fixed_chain(urdf, F["base"], F["camera"], t)
                    write("tf_static", TFMessage(transforms=static), t)
                if k % int(rate) == 0 or k == steps - 1:
                    write("gt_objects", rc.ground_truth_objects(world.object_truth(), F["world"], t), t)
                odom = rc.odometry(world.odom_pose(), r.v, r.w, F["odom"], F["base"], t)
                write("odom", odom, t)
                write("tf", TFMessage(transforms=[rc.odom_transform(odom)]), t)
                write("gt_odom", rc.odometry(world.robot_pose(), r.v, r.w, F["world"], F["base"], t), t)
                if k % every == 0:
                    f = world.render()
                    info = rc.camera_info(world.camera, F["camera"], t, f.distortion)
                    write("rgb_info", info, t)
                    write("depth_info", info, t)
                    write("depth", rc.image(f.depth, "32FC1", F["camera"], t), t)
                    write("rgb", rc.image(f.rgb, "rgb8", F["camera"], t), t)
        x1, y1, _ = world.robot_pose()
        rec.duration_s = steps * dt
        rec.distance_m = float(math.hypot(x1 - x0, y1 - y0))
        rec.size_mb = os.path.getsize(path) / 1e6
        rec.wall_s = time.monotonic() - wall0
        return rec
    finally:
        world.close()


def _start(text: str) -> tuple:
    try:
        x, y, yaw = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--start wants x,y,yaw_deg (m, m, deg), got {text!r}") from None
    return x, y, math.radians(yaw)


def add_drive_arguments(ap: argparse.ArgumentParser, out_example: str, frames: int, rate_help: str) -> None:
    """The arguments of a recorded straight drive (this tool and ``sim.driver_bag``)."""
    from sos_py.sim.camera_model import add_camera_argument
    ap.add_argument("out", help=f"bag file to write (e.g. {out_example})")
    ap.add_argument("--seed", type=int, default=1, help="arena seed (default 1)")
    ap.add_argument("--frames", type=int, default=frames, help=f"camera frames (default {frames})")
    ap.add_argument("--frame-dt", type=float, default=0.5, help="s between camera frames (default 0.5)")
    ap.add_argument("--rate", type=float, default=10.0, help=f"{rate_help} (default 10)")
    ap.add_argument("--speed", type=float, default=0.3, help="m/s straight ahead (default 0.3)")
    ap.add_argument("--start", type=_start, default=None, help="x,y,yaw_deg start pose (default: the arena's)")
    ap.add_argument("--noise-seed", type=int, default=0, help="seed of image, depth and odometry noise")
    add_camera_argument(ap)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="record_bag", description=__doc__.split("\n\n")[0])
    add_drive_arguments(ap, "out/floor/drive.bag", 9, "simulator steps per s: clock, odom, tf")
    ap.add_argument("--compression", choices=COMPRESSIONS, default="none")
    a = ap.parse_args(argv)
    try:
        rec = record(a.out, a.seed, a.frames, a.frame_dt, a.rate, a.speed, a.start, a.noise_seed,
                     a.compression, camera=a.camera)
    except (ValueError, OSError, RuntimeError) as e:
        print(f"record_bag: {e}", file=sys.stderr)
        return 2
    print(f"{rec.path}: {rec.images} frames, {rec.steps} steps, {rec.duration_s:.1f} s simulated, "
          f"{rec.distance_m:.2f} m driven, {rec.size_mb:.1f} MB, {rec.wall_s:.1f} s to record")
    print("messages: " + ", ".join(f"{TOPICS[k]} {n}" for k, n in rec.counts.items()))
    if rec.truth_ahead:
        print("in view at the start: " + ", ".join(f"{c} {d} m" for c, d in rec.truth_ahead))
    if rec.bumped:
        print(f"warning: the base touched a {rec.bumped} and stopped", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
