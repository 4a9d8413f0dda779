"""``./sos sim capture NAME --out CAPTURE.bag``: what a user records to enroll an object.

One catalogue object alone on the floor at the origin of an empty room; the robot drives a
scripted path around it facing it: a circle whose radius swings between 0.8 and 1.5 m (the
near views), then a pass from 5 m to 3 m (the far views). The bag has the Kinect driver's and
the base's topics as the ``simulator`` node publishes them (rgb8 image, 32FC1 depth, both
camera_infos, odom, /tf odom -> base_footprint, /tf_static of the URDF's camera chain, /clock)
and the truth under sim_ground_truth/ for scoring only.

    ./sos sim capture mug --out out/enroll/mug.bag [--duration 60] [--fps 2] [--arc 360]

``--arc`` below 360 deg leaves the back of the object unseen (a one-sided capture).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field


from .record_bag import TOPICS, URDF

CIRCLE_R = (0.8, 1.5)      # m, near part of the capture
PASS_R = (5.0, 3.0)        # m, far pass: from 5 m to 3 m
CIRCLE_SHARE = 0.75        # of the frames on the circle, the rest on the pass


@dataclass
class Capture:
    path: str
    frames: int
    duration_s: float
    size_mb: float = 0.0
    wall_s: float = 0.0
    counts: dict = field(default_factory=dict)


def capture_poses(n_frames: int, arc_deg: float = 360.0, start_deg: float = 0.0) -> list[tuple]:
    """(x, y, yaw, phase) of the base for each frame, facing the object at the origin; the
    camera sits ``camera_x`` ahead of the base, so distances are the camera's, set later."""
    n_circle = max(1, int(round(n_frames * CIRCLE_SHARE)))
    out = []
    for k in range(n_frames):
        if k < n_circle:
            s = k / max(1, n_circle - 1)
            # a full circle does not end where it began; an arc reaches both ends
            steps = n_circle if arc_deg >= 360.0 else max(1, n_circle - 1)
            az = math.radians(start_deg + arc_deg * k / steps)
            r = CIRCLE_R[0] + (CIRCLE_R[1] - CIRCLE_R[0]) * 0.5 * (1 - math.cos(3 * math.pi * s))
            phase = "circle"
        else:
            s = (k - n_circle) / max(1, n_frames - n_circle - 1)
            az = math.radians(start_deg + 0.5 * arc_deg)
            r = PASS_R[0] + (PASS_R[1] - PASS_R[0]) * s
            phase = "pass"
        out.append((r * math.cos(az), r * math.sin(az), az + math.pi, phase))
    return out


def record_capture(name: str, path, duration_s: float = 60.0, fps: float = 2.0, arc_deg: float = 360.0,
                   yaw_deg: float = 0.0, noise_seed: int = 0, camera: str | None = None,
                   compression: str = "lz4", log=print) -> Capture:
    """Write the capture bag of catalogue object ``name``; ValueError on bad arguments."""
    import rosbag
    from rosgraph_msgs.msg import Clock
    from tf2_msgs.msg import TFMessage

    from sos_py.common.config import data_path
    from sos_py.common.executor import progress
    from sos_py.sim import ros_convert as rc
    from sos_py.sim.arena import empty_arena
    from sos_py.sim.camera_model import KinectRealism, camera_choice
    from sos_py.sim.objects import get_class
    from sos_py.sim.world import World

    get_class(name, "capture")
    if not (math.isfinite(duration_s) and 2.0 <= duration_s <= 600.0):
        raise ValueError(f"--duration must be in [2, 600] s, got {duration_s}")
    if not (math.isfinite(fps) and 0.5 <= fps <= 10.0):
        raise ValueError(f"--fps must be in [0.5, 10], got {fps}")
    if not (math.isfinite(arc_deg) and 30.0 <= arc_deg <= 360.0):
        raise ValueError(f"--arc must be in [30, 360] deg, got {arc_deg}")
    wall0 = time.monotonic()
    n = int(round(duration_s * fps))
    dt = 1.0 / fps
    arena, _ = empty_arena(room=(14.0, 14.0), origin=(-7.0, -7.0)).with_object(
        name, 0.0, 0.0, math.radians(yaw_deg), role="query")
    world = World(arena, seed=noise_seed, sensor=KinectRealism.from_yaml(camera_choice(camera)))
    F = rc.FRAMES
    counts = dict.fromkeys(TOPICS, 0)
    try:
        urdf = data_path(URDF).read_text()
        cx = world.base.camera_x
        poses = [(x - cx * math.cos(yaw), y - cx * math.sin(yaw), yaw, ph)
                 for x, y, yaw, ph in capture_poses(n, arc_deg)]
        from pathlib import Path
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with rosbag.Bag(str(path), "w", compression=compression) as bag:
            def write(key, msg, t):
                bag.write(TOPICS[key], msg, t)
                counts[key] += 1

            prev = None
            for k, (x, y, yaw, _) in enumerate(progress(poses, desc=f"capture {name}", unit="frame")):
                t_s = (k + 1) * dt
                world.set_robot_pose(x, y, yaw)
                t = rc.stamp(t_s)
                v = 0.0 if prev is None else math.hypot(x - prev[0], y - prev[1]) / dt
                w = 0.0 if prev is None else math.atan2(math.sin(yaw - prev[2]), math.cos(yaw - prev[2])) / dt
                prev = (x, y, yaw)
                write("clock", Clock(clock=t), t)
                if k == 0:
                    write("tf_static", TFMessage(transforms=rc.urdf_fixed_chain(urdf, F["base"], F["camera"], t)), t)
                    write("gt_objects", rc.ground_truth_objects(world.object_truth(), F["world"], t), t)
                odom = rc.odometry(world.odom_pose(), v, w, F["odom"], F["base"], t)
                write("odom", odom, t)
                write("tf", TFMessage(transforms=[rc.odom_transform(odom)]), t)
                write("gt_odom", rc.odometry(world.robot_pose(), v, w, F["world"], F["base"], t), t)
                f = world.render()
                info = rc.camera_info(world.camera, F["camera"], t, f.distortion)
                write("rgb_info", info, t)
                write("depth_info", info, t)
                write("depth", rc.image(f.depth, "32FC1", F["camera"], t), t)
                write("rgb", rc.image(f.rgb, "rgb8", F["camera"], t), t)
    finally:
        world.close()
    return Capture(str(path), n, n * dt, os.path.getsize(path) / 1e6, time.monotonic() - wall0, counts)


def main(argv: list[str]) -> int:
    from .camera_model import add_camera_argument
    ap = argparse.ArgumentParser(prog="./sos sim capture", description=__doc__.split("\n\n")[0])
    ap.add_argument("name", help="catalogue object to capture")
    ap.add_argument("--out", required=True, help="bag file to write")
    ap.add_argument("--duration", type=float, default=60.0, help="s of capture (default 60)")
    ap.add_argument("--fps", type=float, default=2.0, help="camera frames per s (default 2)")
    ap.add_argument("--arc", type=float, default=360.0, help="deg of the circle driven (default 360)")
    ap.add_argument("--yaw", type=float, default=0.0, help="deg, the object's yaw on the floor")
    ap.add_argument("--noise-seed", type=int, default=0)
    add_camera_argument(ap)
    a = ap.parse_args(argv)
    try:
        cap = record_capture(a.name, a.out, a.duration, a.fps, a.arc, a.yaw, a.noise_seed, a.camera)
    except (ValueError, OSError, RuntimeError) as e:
        print(f"sos sim capture: {e}", file=sys.stderr)
        return 2
    print(f"{cap.path}: {cap.frames} frames over {cap.duration_s:.0f} s simulated, {cap.size_mb:.1f} MB, "
          f"{cap.wall_s:.1f} s to record")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
