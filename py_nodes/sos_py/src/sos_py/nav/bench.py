"""``./sos bench mapping``: the OctoMap mapper's throughput and accuracy, and exploration.

1. Mapping: a generated arena (furniture + floor objects) is scanned from a few poses (a full
   turn at each); the scans go through the C++ tool (the same sos_map code as the node).
   Figures: points inserted per second, update latency per scan, OcTree memory and the tool's
   peak RSS, and the projected grid against the simulator's ground truth (share of occupied
   cells that are truly occupied, share of truly occupied seen cells found, share of seen
   floor marked free).
2. Exploration of an empty arena: closest-frontier goals (paper 000 section 4.4), the
   navigator driving the simulated base, the map updated from the rendered depth: share of the
   floor seen against the distance travelled.
"""
from __future__ import annotations

import argparse
import json
import math
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

from sos_py.common.config import add_params_argument, params_from_args

from .explore import Explorer
from .frontier import FrontierParams
from .grid import FREE, OCCUPIED, UNKNOWN, Grid
from .maptool import MapServer, find_tool, frame_scan, map_options, run_batch, write_scans
from .navigator import Navigator, NavigatorParams
from .planner import NavStatus


def _rect_mask(grid: Grid, x, y, yaw, hx, hy) -> np.ndarray:
    h, w = grid.shape
    xs = grid.origin_x + (np.arange(w) + 0.5) * grid.resolution
    ys = grid.origin_y + (np.arange(h) + 0.5) * grid.resolution
    dx, dy = xs[None, :] - x, ys[:, None] - y
    c, s = math.cos(yaw), math.sin(yaw)
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    return (np.abs(lx) <= hx) & (np.abs(ly) <= hy)


def truth_grid(arena, objects, grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """(occupied, inside_room) masks on ``grid``'s cells from the arena's ground truth; a cell is
    occupied when it overlaps a wall, furniture footprint or object footprint."""
    x0, y0, x1, y1 = arena.bounds
    e = grid.resolution / 2  # cell half size: overlap, not centre-inside
    h, w = grid.shape
    xs = grid.origin_x + (np.arange(w) + 0.5) * grid.resolution
    ys = grid.origin_y + (np.arange(h) + 0.5) * grid.resolution
    inside = ((xs[None, :] > x0) & (xs[None, :] < x1)) & ((ys[:, None] > y0) & (ys[:, None] < y1))
    occ = ~(((xs[None, :] > x0 + e) & (xs[None, :] < x1 - e)) & ((ys[:, None] > y0 + e) & (ys[:, None] < y1 - e)))
    for f in arena.furniture:
        occ |= _rect_mask(grid, f.x, f.y, f.yaw, f.size[0] / 2 + e, f.size[1] / 2 + e)
    for o in objects:
        occ |= _rect_mask(grid, o.x, o.y, o.yaw, o.size[0] / 2 + e, o.size[1] / 2 + e)
    return occ, inside


def map_accuracy(grid: Grid, arena, objects) -> dict:
    """Occupied-cell precision/recall (one cell of slack for the discretisation) and floor."""
    occ_t, inside = truth_grid(arena, objects, grid)
    ring = ndimage.binary_dilation(inside, iterations=2)  # the room and its walls' inner face
    m_occ = (grid.data == OCCUPIED) & ring
    m_free = (grid.data == FREE) & inside
    known = grid.data != UNKNOWN
    near_t = ndimage.binary_dilation(occ_t, iterations=1)
    near_m = ndimage.binary_dilation(m_occ, iterations=1)
    seen_t = occ_t & ring & ndimage.binary_dilation(known, iterations=1)
    free_t = ~near_t & inside
    return {
        "occupied_cells": int(m_occ.sum()),
        "occupied_correct": float((m_occ & near_t).sum() / max(1, m_occ.sum())),
        "occupied_correct_strict": float((m_occ & occ_t).sum() / max(1, m_occ.sum())),
        "occupied_found": float((seen_t & near_m).sum() / max(1, seen_t.sum())),
        "free_correct": float((m_free & free_t).sum() / max(1, (known & free_t).sum())),
        "floor_seen": float((m_free & free_t).sum() / max(1, free_t.sum())),
    }


def _free_poses(arena, rng, n: int, clearance: float = 0.6):
    from sos_py.sim.kinematics import circle_hits
    x0, y0, x1, y1 = arena.bounds
    obstacles = arena.obstacles()
    poses = [tuple(arena.robot_start)]
    tries = 0
    while len(poses) < n and tries < 1000:
        tries += 1
        x, y = rng.uniform(x0 + 1, x1 - 1), rng.uniform(y0 + 1, y1 - 1)
        if circle_hits(x, y, clearance, obstacles) is None and all(
                math.hypot(x - p[0], y - p[1]) > 1.5 for p in poses):
            poses.append((x, y, 0.0))
    return poses


def bench_mapping(tool, seed: int, n_poses: int, headings: int, resolution: float,
                  max_range: float, out_dir: Path, sensor=None) -> dict:
    from sos_py.sim.arena import generate_arena
    from sos_py.sim.world import World
    arena = generate_arena(seed)
    world = World(arena, seed=seed, sensor=sensor)
    try:
        rng = np.random.default_rng(seed)
        scans = []
        for x, y, _ in _free_poses(arena, rng, n_poses):
            for k in range(headings):
                world.set_robot_pose(x, y, 2 * math.pi * k / headings)
                scans.append(frame_scan(world.render()))
        objects = world.object_truth()
    finally:
        world.close()
    scans_path = out_dir / "mapping_scans.bin"
    write_scans(scans_path, scans)
    grid_path, bt_path = out_dir / "mapping_grid.bin", out_dir / "mapping.bt"
    x0, y0, x1, y1 = arena.bounds
    bounds = (x0 - 0.5, y0 - 0.5, x1 + 0.5, y1 + 0.5)
    stats = run_batch(tool, scans_path, map_options(resolution, max_range, bounds=bounds),
                      grid_path, bt_path)
    from .maptool import read_grid_file
    grid = read_grid_file(grid_path)
    acc = map_accuracy(grid, arena, objects)
    n_pts = sum(int(np.isfinite(p).all(axis=1).sum()) for p, _ in scans)
    return {"seed": seed, "frames": len(scans), "points_per_frame": n_pts / max(1, len(scans)),
            "resolution": resolution, "max_range": max_range, **stats,
            "peak_rss_bytes": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024,
            "accuracy": acc, "bt": str(bt_path), "bt_bytes": bt_path.stat().st_size}


def drive_in_sim(world, nav: Navigator, server: MapServer, goal, t: float = 0.0, dt: float = 0.1,
                 render_every: int = 3, max_time: float = 120.0):
    """Drive the simulated base to ``goal`` (x, y[, yaw]) with the map updated from its depth
    frames through the C++ tool. Returns (status, message, true trajectory (N, 3), t)."""
    pose = world.robot_pose()
    status = None
    traj = [pose]
    step = 0
    t_end = t + max_time
    while t < t_end:
        if step % render_every == 0:
            pts, origin = frame_scan(world.render())
            _, grid = server.insert(pts, origin)
            nav.set_grid(grid)
        if status is None:
            yaw = goal[2] if len(goal) > 2 else None
            status = nav.start(goal[:2], yaw, pose, t)
            if status != NavStatus.ACTIVE:
                return status, nav.message, np.array(traj), t
        r = nav.step(pose, t, dt)
        if r.status != NavStatus.ACTIVE:
            return r.status, r.message, np.array(traj), t
        pose = world.step(r.v, r.w, dt).pose
        traj.append(pose)
        t += dt
        step += 1
    nav.cancel("simulation time budget")
    return NavStatus.TIMEOUT, "simulation time budget", np.array(traj), t


def bench_exploration(tool, max_distance: float, max_time: float, resolution: float,
                      max_range: float, camera_scale: float, seed: int = 0, sensor=None,
                      overrides: dict | None = None) -> dict:
    from sos_py.common.camera import kinect
    from sos_py.sim.arena import empty_arena
    from sos_py.sim.world import World
    arena = empty_arena()
    world = World(arena, camera=kinect().scaled(camera_scale), seed=seed, sensor=sensor)
    from sos_py.common.config import load_yaml, section
    params = NavigatorParams.from_dict(section("navigation", overrides), load_yaml("robot.yaml")["robot"])
    nav = Navigator(params)
    ex = section("exploration", overrides)
    explorer = Explorer(FrontierParams(robot_radius=params.plan.lethal_radius,
                                       **{k: ex[k] for k in ("min_size", "blacklist_radius", "min_distance")
                                          if k in ex}),
                        view_distance=float(ex.get("view_distance", 1.0)),
                        footprint_radius=params.plan.robot_radius)
    x0, y0, x1, y1 = arena.bounds
    opts = map_options(resolution, max_range, bounds=(x0 - 0.3, y0 - 0.3, x1 + 0.3, y1 + 0.3))
    dt, render_every = 0.1, 3
    curve, latencies, goals, failures = [], [], 0, {}
    travelled, t, step = 0.0, 0.0, 0
    status = NavStatus.SUCCEEDED
    wall0 = time.perf_counter()
    reason = "distance budget"
    try:
        with MapServer(tool, opts) as server:
            grid = None
            while travelled < max_distance and t < max_time:
                if step % render_every == 0:
                    pts, origin = frame_scan(world.render())
                    stats, grid = server.insert(pts, origin)
                    latencies.append(stats["insert_ms"] + stats["project_ms"])
                    nav.set_grid(grid)
                    seen = map_accuracy(grid, arena, [])["floor_seen"]
                    curve.append((round(travelled, 3), round(seen, 4)))
                pose = world.robot_pose()
                explorer.mark_visited(pose[0], pose[1])
                if nav.status != NavStatus.ACTIVE:
                    if nav.status not in (NavStatus.SUCCEEDED, NavStatus.ACTIVE):
                        failures[nav.status.value] = failures.get(nav.status.value, 0) + 1
                    goal, _ = explorer.next_goal(grid, pose)
                    if goal is None:
                        reason = "no reachable frontier left"
                        break
                    goals += 1
                    status = nav.start((goal.x, goal.y), goal.yaw, pose, t)
                    if status != NavStatus.ACTIVE:
                        failures[status.value] = failures.get(status.value, 0) + 1
                        continue
                r = nav.step(pose, t, dt)
                res = world.step(r.v, r.w, dt)
                travelled += math.hypot(res.pose[0] - pose[0], res.pose[1] - pose[1])
                t += dt
                step += 1
            else:
                reason = "time budget" if t >= max_time else reason
    finally:
        world.close()
    final = curve[-1][1] if curve else 0.0

    def dist_at(share):
        for d, s in curve:
            if s >= share:
                return d
        return None

    return {"arena": "empty 8 x 8 m", "camera_scale": camera_scale, "stop": reason,
            "goals": goals, "failures": failures, "distance_m": round(travelled, 2),
            "sim_time_s": round(t, 1), "wall_time_s": round(time.perf_counter() - wall0, 1),
            "floor_seen_final": final,
            "distance_to_50pct": dist_at(0.5), "distance_to_80pct": dist_at(0.8),
            "distance_to_90pct": dist_at(0.9),
            "mean_update_ms": float(np.mean(latencies)) if latencies else None,
            "curve_distance_seen": curve[:: max(1, len(curve) // 40)] + curve[-1:]}


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="sos bench mapping", description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write the figures to this JSON file")
    ap.add_argument("--tool", help="path of octomap_mapper_tool (default: the workspace build)")
    ap.add_argument("--seed", type=int, default=1, help="arena seed for the mapping run")
    ap.add_argument("--poses", type=int, default=4, help="scan poses (a full turn at each)")
    ap.add_argument("--headings", type=int, default=8, help="frames per turn")
    ap.add_argument("--resolution", type=float, default=0.05, help="voxel size, m")
    ap.add_argument("--max-range", type=float, default=4.0, help="sensor max range, m")
    ap.add_argument("--explore-distance", type=float, default=40.0, help="exploration budget, m")
    ap.add_argument("--explore-time", type=float, default=300.0, help="exploration budget, sim s")
    ap.add_argument("--camera-scale", type=float, default=0.5,
                    help="image scale during exploration (0.5 = 320 x 240, for speed)")
    ap.add_argument("--skip-exploration", action="store_true")
    add_params_argument(ap)
    from sos_py.sim.camera_model import KinectRealism, add_camera_argument, camera_choice
    add_camera_argument(ap)
    args = ap.parse_args(argv)
    sensor = KinectRealism.from_yaml(camera_choice(args.camera))
    try:
        overrides = params_from_args(args, "sos bench mapping", ("navigation", "exploration"))
        tool = find_tool(args.tool)
    except (FileNotFoundError, ValueError) as e:
        print(f"sos bench mapping: {e}", file=sys.stderr)
        return 2
    out_root = Path(tempfile.mkdtemp(prefix="sos_bench_mapping_"))
    try:
        from sos_py.common.config import workspace_root
        out_root = workspace_root() / "out" / "bench_mapping"
        out_root.mkdir(parents=True, exist_ok=True)
    except (RuntimeError, OSError):
        pass
    try:
        result = {"tool": str(tool), "camera": "realistic" if sensor.enabled else "ideal",
                  "mapping": bench_mapping(tool, args.seed, args.poses, args.headings,
                                           args.resolution, args.max_range, out_root, sensor)}
        if not args.skip_exploration:
            result["exploration"] = bench_exploration(tool, args.explore_distance, args.explore_time,
                                                      args.resolution, args.max_range,
                                                      args.camera_scale, sensor=sensor, overrides=overrides)
    except RuntimeError as e:
        print(f"sos bench mapping: {e}", file=sys.stderr)
        return 1
    m = result["mapping"]
    print(f"mapping: {m['frames']} frames, {m['points']} points, {m['points_per_s'] / 1e6:.2f} M points/s,"
          f" update {m['mean_insert_ms']:.1f} ms mean / {m['max_insert_ms']:.1f} ms max,"
          f" projection {m['project_ms']:.1f} ms, OcTree {m['memory_bytes'] / 2**20:.1f} MiB,"
          f" peak RSS {m['peak_rss_bytes'] / 2**20:.0f} MiB")
    a = m["accuracy"]
    print(f"accuracy: occupied correct {a['occupied_correct']:.3f} (1-cell slack; "
          f"{a['occupied_correct_strict']:.3f} strict), occupied found "
          f"{a['occupied_found']:.3f}, free correct {a['free_correct']:.3f}, floor seen {a['floor_seen']:.3f}")
    if "exploration" in result:
        e = result["exploration"]
        print(f"exploration: {e['floor_seen_final']:.3f} of the floor seen after {e['distance_m']} m "
              f"({e['goals']} frontier goals, stop: {e['stop']}); 50%/80%/90% at "
              f"{e['distance_to_50pct']}/{e['distance_to_80pct']}/{e['distance_to_90pct']} m")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2))
        print(f"wrote {args.json}")
    return 0
