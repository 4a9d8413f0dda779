"""``./sos sim``: render an arena: the robot's camera at a distance from an object, and a top view.

    ./sos sim --seed 3 --out out/sim/seed3            # camera.png at 5 m from the first query
    ./sos sim --world arena.json --target cup --distance 2 --out out/sim/cup

Writes arena.json (the world file, loadable by sim.launch world_file:=...), camera.png,
camera_labels.png (ground-truth boxes), depth.png (colour-mapped, black = no return),
segmentation.png and topview.png (labelled).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import cv2
import numpy as np

from .camera_model import KinectRealism, add_camera_argument, camera_choice


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="./sos sim", description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0, help="arena seed (default 0)")
    ap.add_argument("--world", help="load this arena JSON instead of generating one")
    ap.add_argument("--n-objects", type=int, default=20)
    ap.add_argument("--queries", default=None, help="comma-separated query classes")
    ap.add_argument("--no-furniture", action="store_true")
    ap.add_argument("--floor", choices=("wood", "tiles", "carpet"), default=None)
    ap.add_argument("--target", help="class or id of the object to look at (default: first query)")
    ap.add_argument("--distance", type=float, default=5.0, help="camera-to-object distance, m")
    ap.add_argument("--out", required=True, help="output folder")
    add_camera_argument(ap)
    return ap


def _free_viewpoint(world, target, distance: float):
    """A collision-free base pose ``distance`` from the target, facing it (None if none)."""
    from .kinematics import circle_hits
    obstacles = world.arena.obstacles()
    x0, y0, x1, y1 = world.arena.bounds
    r = world.base.radius + 0.05
    cx = world.base.camera_x
    best = None
    for k in range(72):
        az = math.radians(180.0 + 5.0 * ((k + 1) // 2) * (1 if k % 2 else -1))  # from -x first
        bx = target.x + (distance + cx) * math.cos(az)
        by = target.y + (distance + cx) * math.sin(az)
        inside = x0 + r < bx < x1 - r and y0 + r < by < y1 - r
        if inside and circle_hits(bx, by, r, obstacles) is None:
            best = (bx, by, az + math.pi)
            break
    return best


def main(argv: list[str]) -> int:
    args = _parser().parse_args(argv)
    if not (math.isfinite(args.distance) and 0.3 <= args.distance <= 15.0):
        print(f"sos sim: --distance must be in [0.3, 15] m, got {args.distance}", file=sys.stderr)
        return 2
    from . import arena as arena_mod
    from .objects import UnknownObjectClass
    from .world import SEG_FLOOR, World
    try:
        if args.world:
            arena = arena_mod.Arena.load(args.world)
        else:
            queries = (tuple(q.strip() for q in args.queries.split(",") if q.strip())
                       if args.queries is not None else arena_mod.DEFAULT_QUERIES)
            arena = arena_mod.generate_arena(args.seed, args.n_objects, queries,
                                             furniture=not args.no_furniture,
                                             floor_type=args.floor)
    except (ValueError, UnknownObjectClass) as e:
        print(f"sos sim: {e}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    arena.save(out / "arena.json")
    world = World(arena, sensor=KinectRealism.from_yaml(camera_choice(args.camera)))
    truth = world.object_truth()
    if not truth:
        print("sos sim: the arena has no objects to look at", file=sys.stderr)
        return 2
    target = None
    if args.target:
        target = next((t for t in truth if t.class_name == args.target or str(t.id) == args.target),
                      None)
        if target is None:
            print(f"sos sim: no object '{args.target}' in the arena; it has: "
                  + ", ".join(f"{t.id}:{t.class_name}" for t in truth), file=sys.stderr)
            return 2
    else:
        queries = [t for t in truth if t.role == "query"]
        target = (queries or truth)[0]
    pose = _free_viewpoint(world, target, args.distance)
    if pose is None:
        print(f"sos sim: no free spot {args.distance} m from {target.class_name}", file=sys.stderr)
        return 2
    world.set_robot_pose(*pose)
    frame = world.render()
    cv2.imwrite(str(out / "camera.png"), frame.rgb[:, :, ::-1])
    d = frame.depth
    vis = cv2.applyColorMap(np.nan_to_num((d - 0.5) / 4.0 * 255, nan=0).clip(0, 255)
                            .astype(np.uint8), cv2.COLORMAP_JET)
    vis[np.isnan(d)] = 0
    cv2.imwrite(str(out / "depth.png"), vis)
    seg = frame.seg
    rng = np.random.default_rng(0)
    pal = rng.integers(60, 255, (int(max(seg.max(), 0)) + 1, 3)).astype(np.uint8)
    seg_img = np.zeros(seg.shape + (3,), np.uint8)
    seg_img[seg > 0] = pal[seg[seg > 0]]
    seg_img[seg == SEG_FLOOR] = (60, 60, 60)
    cv2.imwrite(str(out / "segmentation.png"), seg_img)
    names = {t.id: t.class_name for t in truth}
    labelled = frame.rgb[:, :, ::-1].copy()
    for oid in sorted({int(s) for s in np.unique(seg) if s > 0}):
        vs, us = np.nonzero(seg == oid)
        x0, y0, x1, y1 = us.min() - 2, vs.min() - 2, us.max() + 2, vs.max() + 2
        colour = (255, 0, 255) if oid == target.id else (0, 255, 255)
        cv2.rectangle(labelled, (int(x0), int(y0)), (int(x1), int(y1)), colour, 1)
        cv2.putText(labelled, f"{oid}:{names[oid]}", (int(x0), int(y0) - 3),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.35, colour, 1, cv2.LINE_AA)
    cv2.imwrite(str(out / "camera_labels.png"), labelled)
    top = world.topview(m_per_px=0.01)
    cv2.imwrite(str(out / "topview.png"), top[:, :, ::-1])
    visible = sorted({int(s) for s in np.unique(seg) if s > 0})
    print(f"arena seed {arena.seed}: {len(truth)} objects, floor {arena.floor_type}, "
          f"queries {', '.join(arena.queries)}")
    print(f"camera at ({pose[0]:.2f}, {pose[1]:.2f}, {math.degrees(pose[2]):.0f} deg), "
          f"{args.distance:.1f} m from {target.id}:{target.class_name}; visible: "
          + ", ".join(f"{i}:{names[i]}" for i in visible))
    for name in ("arena.json", "camera.png", "camera_labels.png", "depth.png", "segmentation.png",
                 "topview.png"):
        print(out / name)
    world.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
