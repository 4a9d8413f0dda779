"""``./sos sim frames``: look at the simulated Kinect: RGB and depth PNGs of a short drive.

    ./sos sim frames --seed 5 --out out/sim/frames [--camera ideal|realistic] [--frames 6]
    ./sos sim frames --seed 5 --floor carpet --near-object --compare \\
        --real ../shared/data/pcl/milk_cartoon_all_small_clorox.pcd --out out/sim/frames

The robot starts at the arena's start (or, with --near-object, 1 m from the object nearest to
it, facing it), then drives forward at 0.3 m/s while turning at 0.5 rad/s, a frame every
0.2 s. Per frame k: ``rgb_K.png`` and ``depth_K.png`` (0.5-4.5 m colour-mapped, black = no
return). With --compare both cameras drive the same path and ``compare_K.png`` puts ideal |
realistic side by side (and the real PCD frame with --real), ``compare_depth_K.png`` the
depths; --scale shrinks those pictures (for a README).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import cv2
import numpy as np

from .camera_model import KinectRealism, add_camera_argument, camera_choice


def depth_picture(d: np.ndarray) -> np.ndarray:
    """BGR picture of a depth image: 0.5-4.5 m on the jet map, black where there is no return."""
    vis = cv2.applyColorMap(np.nan_to_num((d - 0.5) / 4.0 * 255, nan=0).clip(0, 255).astype(np.uint8),
                            cv2.COLORMAP_JET)
    vis[~np.isfinite(d)] = 0
    return vis


def _label(img: np.ndarray, text: str) -> np.ndarray:
    out = img.copy()
    cv2.putText(out, text, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(out, text, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="./sos sim frames", description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0, help="arena seed (default 0)")
    ap.add_argument("--floor", choices=("wood", "tiles", "carpet"), default=None)
    ap.add_argument("--frames", type=int, default=6, help="frames of the drive (1-100, default 6)")
    ap.add_argument("--near-object", action="store_true", help="start 1 m from the nearest object, facing it")
    ap.add_argument("--compare", action="store_true", help="also render the other camera: ideal | realistic")
    ap.add_argument("--real", default=None, help="a real organised PCD whose RGB goes beside (with --compare)")
    ap.add_argument("--scale", type=float, default=1.0, help="size of the comparison pictures (0.1-1)")
    add_camera_argument(ap)
    ap.add_argument("--out", required=True, help="output folder")
    return ap


def _start_pose(world, near_object: bool):
    x0, y0, yaw = world.arena.robot_start
    if not near_object or not world.object_truth():
        return x0, y0, yaw
    t = min(world.object_truth(), key=lambda o: math.hypot(o.x - x0, o.y - y0))
    ang = math.atan2(t.y - y0, t.x - x0)
    return t.x - math.cos(ang), t.y - math.sin(ang), ang


def main(argv: list[str]) -> int:
    a = _parser().parse_args(argv)
    if not 1 <= a.frames <= 100 or not 0.1 <= a.scale <= 1.0:
        print("sos sim frames: --frames must be in [1, 100] and --scale in [0.1, 1]", file=sys.stderr)
        return 2
    real = None
    if a.real:
        from sos_py.near.pcd import read_pcd
        try:
            real = read_pcd(a.real)
        except (OSError, ValueError) as e:
            print(f"sos sim frames: cannot read {a.real}: {e}", file=sys.stderr)
            return 2
    from .arena import generate_arena
    from .world import World
    arena = generate_arena(a.seed, floor_type=a.floor)
    main_cam = KinectRealism.from_yaml(camera_choice(a.camera))
    worlds = [World(arena, seed=a.seed, sensor=main_cam)]
    if a.compare:   # ideal first, then realistic
        worlds = [World(arena, seed=a.seed, sensor=main_cam.with_enabled(on)) for on in (False, True)]
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    pose = _start_pose(worlds[0], a.near_object)
    for w in worlds:
        w.set_robot_pose(*pose)
    written = []
    for k in range(a.frames):
        frames = [w.render() for w in worlds]
        f = frames[-1]
        for name, img in ((f"rgb_{k}.png", f.rgb[:, :, ::-1]), (f"depth_{k}.png", depth_picture(f.depth))):
            cv2.imwrite(str(out / name), img)
            written.append(name)
        if a.compare:
            written += _write_comparison(out, k, frames, real, a.scale)
        for w in worlds:
            w.step(0.3, 0.5, 0.2)
    for w in worlds:
        w.close()
    print(f"sim frames: arena seed {arena.seed} ({arena.floor_type} floor), camera "
          f"{'ideal | realistic' if a.compare else ('realistic' if main_cam.enabled else 'ideal')}, "
          f"{a.frames} frames -> {out}/ ({', '.join(written[:4])}{', ...' if len(written) > 4 else ''})")
    return 0


def _write_comparison(out: Path, k: int, frames, real, scale: float) -> list[str]:
    ideal, sim = frames
    rgb = [_label(ideal.rgb[:, :, ::-1], "ideal"), _label(sim.rgb[:, :, ::-1], "realistic")]
    dep = [_label(depth_picture(ideal.depth), "ideal"), _label(depth_picture(sim.depth), "realistic")]
    if real is not None:
        size = (ideal.rgb.shape[1], ideal.rgb.shape[0])
        xyz, real_rgb = real
        rgb.append(_label(cv2.resize(real_rgb, size)[:, :, ::-1], "real Kinect"))
        dep.append(_label(cv2.resize(depth_picture(xyz[..., 2]), size, interpolation=cv2.INTER_NEAREST),
                          "real Kinect"))
    names = []
    for name, row in ((f"compare_{k}.png", rgb), (f"compare_depth_{k}.png", dep)):
        img = np.hstack(row)
        if scale < 1.0:
            img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        cv2.imwrite(str(out / name), img)
        names.append(name)
    return names


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
