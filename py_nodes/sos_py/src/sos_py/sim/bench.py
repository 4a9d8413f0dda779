"""``./sos bench sim``: simulator frames per second (lockstep, one core) and memory.

Each frame does what the simulator node does per frame: a diff-drive step, the render
(TinyRenderer objects + plane warps + Kinect depth model) and the conversion of rgb, depth,
organized XYZRGB cloud and segmentation into message byte buffers. ROS serialization is not
included (see the README for the node's own rate).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import sys
import time
from pathlib import Path


def _rss_mb() -> float:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="./sos bench sim", description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--n-objects", type=int, default=20)
    ap.add_argument("--json", help="write the figures to this JSON file")
    ap.add_argument("--all-cores", action="store_true", help="do not pin to one core")
    ap.add_argument("--still", action="store_true", help="the robot stands still (no motion blur)")
    from sos_py.common.config import ConfigError, add_params_argument, params_from_args, section

    from .camera_model import KinectRealism, add_camera_argument, camera_choice
    add_camera_argument(ap)
    add_params_argument(ap)
    args = ap.parse_args(argv)
    try:
        odom = section("sim", params_from_args(args, "sos bench sim", ("sim",))).get("odom", {})
    except ConfigError as e:
        print(f"sos bench sim: {e}", file=sys.stderr)
        return 2
    if args.frames < 5:
        print("sos bench sim: --frames must be >= 5", file=sys.stderr)
        return 2
    if not args.all_cores and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    import cv2
    cv2.setNumThreads(1)
    import numpy as np

    from . import arena as arena_mod
    from .world import World
    rss0 = _rss_mb()
    t0 = time.perf_counter()
    try:
        arena = arena_mod.generate_arena(args.seed, args.n_objects)
    except ValueError as e:
        print(f"sos bench sim: {e}", file=sys.stderr)
        return 2
    from .kinematics import OdomNoise
    world = World(arena, seed=args.seed, odom_noise=OdomNoise(**odom),
                  sensor=KinectRealism.from_yaml(camera_choice(args.camera)))
    t_init = time.perf_counter() - t0
    world.render()  # warm up (texture upload, caches)
    render_s, convert_s, sensor_ms = [], [], []
    n_bytes = 0
    t_loop = time.perf_counter()
    cpu0 = time.process_time()
    for k in range(args.frames):
        # drive a slow curve so the views change like a search does
        world.step(0.0 if args.still else 0.3, 0.0 if args.still else 0.4 * math.sin(k / 10.0), 0.1)
        ta = time.perf_counter()
        f = world.render()
        tb = time.perf_counter()
        bufs = [f.rgb.tobytes(), f.depth.tobytes(), f.cloud_xyzrgb().tobytes(),
                f.seg.astype(np.int32).tobytes()]
        n_bytes = sum(len(b) for b in bufs)
        tc = time.perf_counter()
        render_s.append(tb - ta)
        convert_s.append(tc - tb)
        sensor_ms.append(world.sensor_ms)
    wall = time.perf_counter() - t_loop
    cpu = time.process_time() - cpu0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    res = {
        "benchmark": "sim",
        "seed": args.seed,
        "frames": args.frames,
        "n_objects": len(arena.objects),
        "resolution": [world.camera.width, world.camera.height],
        "one_core": not args.all_cores,
        "fps_lockstep": args.frames / wall,
        "fps_render_only": 1.0 / float(np.mean(render_s)),
        # CPU seconds per frame: the rate one free core gives, whatever else the machine runs
        "fps_cpu_time": args.frames / cpu,
        "cpu_ms_per_frame": 1000 * cpu / args.frames,
        "render_ms_mean": 1000 * float(np.mean(render_s)),
        "render_ms_p95": 1000 * float(np.percentile(render_s, 95)),
        "camera": "realistic" if world.sensor.enabled else "ideal",
        # CPU thread time of the realistic camera's step alone (0 for the ideal camera)
        "kinect_model_ms_mean": float(np.mean(sensor_ms)),
        "kinect_model_ms_p95": float(np.percentile(sensor_ms, 95)),
        "kinect_model_ms_min": float(np.min(sensor_ms)),
        "still": bool(args.still),
        "convert_ms_mean": 1000 * float(np.mean(convert_s)),
        "bytes_per_frame": n_bytes,
        "world_init_s": t_init,
        "rss_start_mb": rss0,
        "rss_end_mb": _rss_mb(),
        "peak_rss_mb": peak,
        "load_average_1min": os.getloadavg()[0],
        "target_fps": 10.0,
    }
    res["meets_target"] = res["fps_lockstep"] >= res["target_fps"]
    print(f"sim bench: {res['fps_lockstep']:.1f} frames/s in lockstep at "
          f"{res['resolution'][0]}x{res['resolution'][1]} ({args.frames} frames, "
          f"{'one core' if res['one_core'] else 'all cores'}; target 10)")
    print(f"  {res['fps_cpu_time']:.1f} frames per CPU second ({res['cpu_ms_per_frame']:.0f} ms "
          f"CPU/frame: the rate on an unshared core)")
    print(f"  camera {res['camera']}: its model {res['kinect_model_ms_mean']:.1f} ms CPU/frame "
          f"(p95 {res['kinect_model_ms_p95']:.1f}, min {res['kinect_model_ms_min']:.1f}) of the render"
          f"{' (standing still)' if args.still else ''}")
    print(f"  render {res['render_ms_mean']:.1f} ms (p95 {res['render_ms_p95']:.1f}), "
          f"message buffers {res['convert_ms_mean']:.1f} ms, "
          f"{n_bytes / 1e6:.1f} MB/frame")
    print(f"  memory: {res['rss_end_mb']:.0f} MB resident (peak {peak:.0f} MB); "
          f"world init {t_init:.1f} s; load average {res['load_average_1min']:.1f}")
    if args.json:
        p = Path(args.json)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(res, indent=1))
        print(f"  wrote {p}")
    world.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
