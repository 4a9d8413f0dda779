"""A bag of what a real TurtleBot 2 + Kinect driver stack publishes, recorded from the simulator
offline (rosbag's API needs no master), to replay through ``robot.launch`` with
``rosbag play --clock``.

Names and types as the drivers publish them (turtlebot_bringup minimal.launch + openni_launch
with ``depth_registration:=true``):

| topic | type | as |
| --- | --- | --- |
| camera/rgb/image_raw | Image bayer_grbg8 | openni_camera on a Kinect: the sensor's mosaic |
| camera/rgb/camera_info, camera/depth_registered/camera_info | CameraInfo plumb_bob, D of the lens | the RGB calibration (both, registered depth) |
| camera/depth_registered/image_raw | Image 16UC1, mm, 0 = none | the device's registration |
| camera/depth_registered/points | PointCloud2 x y z rgb, 32 B a point | depth_image_proc point_cloud_xyzrgb of the rectified images |
| odom, /tf odom -> base_footprint | Odometry | kobuki_node |
| mobile_base/sensors/imu_data | Imu | kobuki_node |
| joint_states | JointState (wheels) | kobuki_node |
| /tf wheels, /tf_static every fixed joint | TFMessage | robot_state_publisher on the URDF |

No /clock (``rosbag play --clock`` makes it), no kobuki_msgs topics (sensors/core, events:
kobuki_msgs is not packaged in Debian). ``truth`` adds sim_ground_truth/objects and /odom, which
no node of the stack reads, for tests to score against.

    python -m sos_py.sim.driver_bag out/robot/drive.bag --seed 1 --frames 16
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from sos_py.sim.record_bag import URDF, Recording, _check, add_drive_arguments

TOPICS = {
    "rgb": "/camera/rgb/image_raw",
    "rgb_info": "/camera/rgb/camera_info",
    "depth": "/camera/depth_registered/image_raw",
    "depth_info": "/camera/depth_registered/camera_info",
    "points": "/camera/depth_registered/points",
    "odom": "/odom",
    "imu": "/mobile_base/sensors/imu_data",
    "joints": "/joint_states",
    "tf": "/tf",
    "tf_static": "/tf_static",
    "gt_objects": "/sim_ground_truth/objects",
    "gt_odom": "/sim_ground_truth/odom",
}
WHEEL_RADIUS, WHEEL_SEPARATION = 0.035, 0.23     # m, the Kobuki's
LATCHED = {"latching": "1", "callerid": "/robot_state_publisher"}


def _qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def joint_transforms(joints: list[dict], positions: dict, t) -> list:
    """robot_state_publisher's tf of the moving joints at ``positions`` (name -> rad)."""
    from sos_py.sim import ros_convert as rc
    out = []
    for j in joints:
        if j["type"] == "fixed" or j["name"] not in positions:
            continue
        n = np.asarray(j["axis"], float)
        n = n / np.linalg.norm(n)
        h = 0.5 * positions[j["name"]]
        q = _qmul(rc.rpy_quat(*j["rpy"]), (*(n * math.sin(h)), math.cos(h)))
        out.append(rc.transform(j["parent"], j["child"], j["xyz"], q, t))
    return out


def frame_messages(f, cam, frame_id: str, t) -> dict:
    """The openni driver's messages of one Kinect frame ``f`` (World.render()): raw mosaic,
    registered depth in mm, the RGB camera_info, and the cloud of the rectified images."""
    from sos_py.common.camera import rectifier
    from sos_py.sim import ros_convert as rc
    from sos_py.sim.camera_model import bayer_mosaic
    info = rc.camera_info(cam, frame_id, t, f.distortion)
    r = rectifier(cam, info.D, info.P, info.distortion_model)
    depth_rect = r.depth(np.nan_to_num(f.depth, nan=0.0))     # nearest; 0 = no return
    depth_rect[~(depth_rect > 0)] = np.nan
    return {"rgb_info": info, "depth_info": info,
            "depth": rc.image(rc.depth_mm(f.depth), "16UC1", frame_id, t),
            "rgb": rc.image(bayer_mosaic(f.rgb, "GRBG"), "bayer_grbg8", frame_id, t),
            "points": rc.xyzrgb_points(depth_rect, r.image(f.rgb), r.rectified, frame_id, t)}


def base_messages(world, r, wheels: list, joints: list[dict], dt: float, t) -> dict:
    """kobuki_node's odometry (and its tf), IMU and wheel joint states after a step ``r``, and
    robot_state_publisher's tf of the wheels."""
    from sensor_msgs.msg import Imu, JointState
    from tf2_msgs.msg import TFMessage

    from sos_py.sim import ros_convert as rc
    F = rc.FRAMES
    odom = rc.odometry(world.odom_pose(), r.v, r.w, F["odom"], F["base"], t)
    half = WHEEL_SEPARATION / 2
    wheels[0] += (r.v - r.w * half) * dt / WHEEL_RADIUS
    wheels[1] += (r.v + r.w * half) * dt / WHEEL_RADIUS
    js = JointState(name=["wheel_left_joint", "wheel_right_joint"], position=list(wheels))
    js.header.stamp = t
    imu = Imu()
    imu.header.stamp, imu.header.frame_id = t, "gyro_link"
    q = imu.orientation
    q.x, q.y, q.z, q.w = rc.yaw_quat(world.robot_pose()[2])
    imu.angular_velocity.z = float(r.w)
    imu.orientation_covariance = [1e6, 0, 0, 0, 1e6, 0, 0, 0, 0.05]
    imu.linear_acceleration_covariance[0] = -1.0       # not provided (REP-145)
    tfs = [rc.odom_transform(odom)] + joint_transforms(joints, dict(zip(js.name, wheels)), t)
    return {"odom": odom, "imu": imu, "joints": js, "tf": TFMessage(transforms=tfs)}


def static_transforms(joints: list[dict], t):
    """robot_state_publisher's /tf_static: every fixed joint of the description."""
    from tf2_msgs.msg import TFMessage

    from sos_py.sim import ros_convert as rc
    return TFMessage(transforms=[rc.transform(j["parent"], j["child"], j["xyz"], rc.rpy_quat(*j["rpy"]), t)
                                 for j in joints if j["type"] == "fixed"])


def _validate(frames, frame_dt, rate, speed) -> int:
    if not isinstance(frames, int) or not 1 <= frames <= 200:
        raise ValueError(f"frames must be an integer in [1, 200], got {frames!r}")
    _check("rate", rate, 1.0, 50.0)
    _check("frame_dt", frame_dt, 1.0 / rate - 1e-9, 10.0)
    _check("speed", speed, -0.7, 0.7)
    every = max(1, int(round(frame_dt * rate)))
    if abs(every / rate - frame_dt) > 1e-6:
        raise ValueError(f"frame_dt {frame_dt} s is not a multiple of the step 1/{rate} s")
    return every


def record_driver(path, seed: int = 1, frames: int = 16, frame_dt: float = 0.5, rate: float = 10.0,
                  speed: float = 0.3, start: tuple | None = None, noise_seed: int = 0,
                  camera: str | None = None, truth: bool = True, arena=None) -> Recording:
    """Drive straight at ``speed`` and write the drivers' topics to ``path`` (``frames`` Kinect
    frames ``frame_dt`` apart, base topics every 1/``rate`` s); ValueError on bad arguments."""
    import rosbag

    from sos_py.common.config import data_path
    from sos_py.sim import ros_convert as rc
    from sos_py.sim.arena import generate_arena
    from sos_py.sim.camera_model import KinectRealism, camera_choice
    from sos_py.sim.urdf import joints as urdf_joints
    from sos_py.sim.world import World

    every = _validate(frames, frame_dt, rate, speed)
    wall0, dt = time.monotonic(), 1.0 / rate
    world = World(arena if arena is not None else generate_arena(seed), seed=noise_seed,
                  sensor=KinectRealism.from_yaml(camera_choice(camera)))
    try:
        if start is not None:
            world.set_robot_pose(*start)
        joints = urdf_joints(data_path(URDF).read_text())
        x0, y0, _ = world.robot_pose()
        steps = 1 + (frames - 1) * every
        rec = Recording(str(path), frames, steps, steps * dt, 0.0, dict.fromkeys(TOPICS, 0))
        wheels = [0.0, 0.0]
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with rosbag.Bag(str(path), "w") as bag:
            def write(msgs, t, latched=False):
                for key, msg in msgs.items():
                    header = None if not latched else dict(
                        LATCHED, topic=TOPICS[key], type=msg._type, md5sum=msg._md5sum,
                        message_definition=msg._full_text)
                    bag.write(TOPICS[key], msg, t, connection_header=header)
                    rec.counts[key] += 1

            for k in range(steps):
                r = world.step(speed, 0.0, dt)
                rec.bumped = rec.bumped or r.bumped
                t = rc.stamp(world.time)
                if k == 0:
                    write({"tf_static": static_transforms(joints, t)}, t, latched=True)
                write(base_messages(world, r, wheels, joints, dt, t), t)
                if truth:
                    F = rc.FRAMES
                    write({"gt_odom": rc.odometry(world.robot_pose(), r.v, r.w, F["world"], F["base"], t)}, t)
                    if k % int(rate) == 0:
                        write({"gt_objects": rc.ground_truth_objects(world.object_truth(), F["world"], t)}, t)
                if k % every == 0:
                    write(frame_messages(world.render(), world.camera, rc.FRAMES["camera"], t), t)
        x1, y1, _ = world.robot_pose()
        rec.distance_m = float(math.hypot(x1 - x0, y1 - y0))
        rec.size_mb, rec.wall_s = os.path.getsize(path) / 1e6, time.monotonic() - wall0
        return rec
    finally:
        world.close()


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="driver_bag", description=__doc__.split("\n\n")[0])
    add_drive_arguments(ap, "out/robot/drive.bag", 16, "base topics per s: odom, tf, imu")
    ap.add_argument("--no-truth", action="store_true", help="leave sim_ground_truth/* out")
    a = ap.parse_args(argv)
    try:
        rec = record_driver(a.out, a.seed, a.frames, a.frame_dt, a.rate, a.speed, a.start,
                            a.noise_seed, a.camera, truth=not a.no_truth)
    except (ValueError, OSError, RuntimeError) as e:
        print(f"driver_bag: {e}", file=sys.stderr)
        return 2
    print(f"{rec.path}: {rec.images} frames, {rec.duration_s:.1f} s simulated, {rec.distance_m:.2f} m "
          f"driven, {rec.size_mb:.1f} MB, {rec.wall_s:.1f} s to record")
    print("messages: " + ", ".join(f"{TOPICS[k]} {n}" for k, n in rec.counts.items() if n))
    if rec.bumped:
        print(f"warning: the base touched a {rec.bumped} and stopped", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
