"""``./sos demo``: a search mission in a simulated arena, headless, with a report.

    ./sos demo [--seed S] [--queries a,b,c] [--strategy full] [--out out/<run>]

Writes ``report.json``, ``report.md``, ``path.png`` (the arena from above with the path, the
viewpoints and what was recognised where) and ``mission.bag`` into the run folder, with
progress lines while it runs. Ctrl-C cancels the mission and still writes everything.
"""
from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from dataclasses import asdict
from pathlib import Path

from sos_py.common.config import (ConfigError, add_params_argument, check_package, load_params, section,
                                  workspace_root)

from .model import STRATEGIES, MissionInputError, MissionParams, np_free


def _arena_dict(arena) -> dict:
    return {"seed": arena.seed, "bounds": list(arena.bounds), "room": list(arena.room),
            "furniture": [{"kind": f.kind, "x": f.x, "y": f.y, "yaw": f.yaw, "size": list(f.size)}
                          for f in arena.furniture],
            "robot_start": list(arena.robot_start), "floor_type": arena.floor_type}


def _blob_dict(ports, b, truth) -> dict:
    """A blob for the report; with, for evaluation, its world position, the nearest true object
    and the far scores of each view (what tells why a query was missed)."""
    from .simports import world_position
    out = {"id": b.id, "x": round(b.x, 3), "y": round(b.y, 3), "n_views": b.n_views,
           "n_depth_points": b.n_depth_points, "eps": {q: round(e, 3) for q, e in b.eps.items()}}
    tr = ports.tracker.tracks.get(b.id)
    wxy = world_position(ports, tr) if tr is not None else None
    if wxy is not None:
        wx, wy = wxy
        near = min(truth, key=lambda o: math.hypot(o["x"] - wx, o["y"] - wy), default=None)
        out |= {"world_xy": [round(wx, 3), round(wy, 3)], "far_scores": ports.far_scores.get(b.id, [])}
        if near is not None:
            out |= {"nearest_truth": near["id"], "nearest_class": near["class_name"],
                    "nearest_m": round(math.hypot(near["x"] - wx, near["y"] - wy), 3)}
    return out


# the --params sections a simulated mission reads (planner and exploration: from mission.yaml)
DEMO_SECTIONS = ("mission", "navigation", "floor", "far", "vop", "sim")
MAX_TRIALS = 1000          # trials of a seed: seed and trial make one simulator/strategy seed


def trial_seed(seed: int, trial: int) -> int:
    """The simulator's and the strategy's seed of trial ``trial`` of arena ``seed``."""
    if seed < 0 or not 0 <= trial < MAX_TRIALS:
        raise MissionInputError(f"arena seed must be >= 0 and trial in [0, {MAX_TRIALS - 1}], "
                                f"got seed {seed}, trial {trial}")
    return seed * MAX_TRIALS + trial


def far_override(overrides: dict | None) -> str | None:
    """The far model a --params file names (``far: {model: ...}``), workspace-relative like far.yaml."""
    m = ((overrides or {}).get("far") or {}).get("model")
    if not m:
        return None
    return str(m if Path(m).is_absolute() else workspace_root() / m)


def vop_dir_override(overrides: dict | None) -> Path | None:
    d = ((overrides or {}).get("vop") or {}).get("dir")
    if not d:
        return None
    return Path(d) if Path(d).is_absolute() else workspace_root() / d


def pipeline_params(overrides: dict | None = None) -> dict:
    """The parameter files the launch files load, with a --params file's sections on top, for
    the lockstep ports (this entry point reads them)."""
    from sos_py.common.config import load_yaml
    from sos_py.floor.params import FloorParams
    from sos_py.nav.navigator import NavigatorParams

    from .models import far_params
    return {"floor_params": FloorParams.from_dict(section("floor", overrides)),
            "nav_params": NavigatorParams.from_dict(section("navigation", overrides), load_yaml("robot.yaml")["robot"]),
            "far_settings": far_params(overrides),
            "odom": section("sim", overrides).get("odom", {})}


def _open_bag(out_dir, bag, log):
    if out_dir is None:
        return None
    out_dir.mkdir(parents=True, exist_ok=True)
    if not bag:
        return None
    try:
        from sos_msgs.msg import GroundTruthObjectArray, MissionStatus  # noqa: F401
    except ImportError as e:
        log(f"sos demo: no mission.bag: the sos_msgs Python messages are not importable ({e}); run ./sos setup")
        return None
    from .record import BagRecorder
    return BagRecorder(out_dir / "mission.bag")


def run_trial(seed: int, queries=None, strategy: str = "full", out_dir: Path | None = None,
              trial: int = 0, budget_m: float | None = None, budget_s: float | None = None,
              far_model_path: str | None = None, n_objects: int = 20, bag: bool = True,
              picture: bool = True, log=print, cancel_hook=None, perception: str = "camera",
              camera: str | None = None, overrides: dict | None = None) -> dict:
    """One mission; returns the report dict. ``trial`` > 0 changes the object yaws and the
    robot's start pose (same layout), as the benchmark asks. ``perception`` other than "camera"
    replaces far perception by ground truth (evaluation only: sos_py.evaluation.ground_truth).
    ``camera``: the simulated Kinect, 'ideal', 'realistic' or None (kinect.yaml's realism).
    ``overrides``: {section: values} from a --params file (``common.config.load_params``),
    laid over the package's parameter files; explicit arguments win over both."""
    from sos_py.sim.arena import DEFAULT_QUERIES, generate_arena, with_trial
    from sos_py.sim.camera_model import KinectRealism, camera_choice
    from sos_py.sim.kinematics import OdomNoise
    from sos_py.sim.world import World
    from sos_py.vop.config import viewpoint_params

    from .core import Mission
    from .models import load_far_model, load_vops
    from .simports import SimConfig, SimPorts

    t_wall = time.time()
    queries = list(queries or DEFAULT_QUERIES)
    explicit = {"strategy": strategy, "budget_m": budget_m, "budget_s": budget_s, "seed": trial_seed(seed, trial)}
    params = MissionParams.from_dict(section("mission", overrides) | {k: v for k, v in explicit.items()
                                                                       if v is not None})
    far_model, far_path = load_far_model(far_model_path or far_override(overrides))
    bad = [q for q in queries if q not in far_model.objects]
    if bad:
        raise MissionInputError(f"unknown quer{'y' if len(bad) == 1 else 'ies'} {', '.join(map(repr, bad))}; "
                                f"known objects: {', '.join(far_model.objects)}")
    pp = pipeline_params(overrides)
    arena = with_trial(generate_arena(seed, n_objects=n_objects, queries=tuple(queries)), seed, trial)
    # the simulator node's odometry error (config/sim.yaml): the same robot in both
    world = World(arena, seed=trial_seed(seed, trial), odom_noise=OdomNoise(**pp.pop("odom")),
                  sensor=KinectRealism.from_yaml(camera_choice(camera)))
    vops, vop_src = load_vops(queries, vop_dir_override(overrides))
    rec = _open_bag(out_dir, bag, log)
    ports = SimPorts(world, queries, far_model, config=SimConfig(perception=perception), recorder=rec, **pp)
    meta = {"strategy": strategy, "seed": seed, "trial": trial, "queries": queries, "arena": _arena_dict(arena),
            "far_model": str(far_path), "vops": vop_src,
            "interim": [f"VOP of {c}: {v}" for c, v in vop_src.items() if v.startswith("interim")]}
    vp_over = ((overrides or {}).get("vop") or {}).get("viewpoints")
    mission = Mission(ports, queries, params, vops, viewpoint_params(vp_over),
                      _progress(rec, strategy, queries, params, log, lambda: mission.found))
    if rec is not None:
        rec.grid_fn, rec.path_fn = ports.grid, (lambda: ports.path)
        rec.string("/mission/meta", meta, 0.0)
        rec.truth(world.object_truth())
    if cancel_hook is not None:
        cancel_hook(mission)
    try:
        res = mission.run()
        if rec is not None:
            rec.string("/mission/report", res.to_dict(), ports.time())
    finally:
        if rec is not None:
            rec.close(ports.time())
    rep = _report(ports, world, res, meta, perception, time.time() - t_wall)
    if out_dir is not None:
        _write(out_dir, rep, ports, arena, picture, bag)
    world.close()
    return rep


def _progress(rec, strategy, queries, params, log, found):
    def on_event(ev):
        if rec is not None:
            rec.event(ev, strategy, queries, found(), params.budget_s)
        if ev.phase in ("recognize", "recognize_direct", "plan", "explore", "done") or \
                (ev.phase == "navigate" and "could not" in ev.message):
            log(f"[{ev.t:6.1f} s {ev.path_length_m:5.1f} m] {ev.phase:>16}: {ev.message}")
    return on_event


def _report(ports, world, res, meta, perception, wall_s) -> dict:
    """The mission's report: what it did, scored against ground truth (evaluation)."""
    import numpy as np

    from sos_py.report.summary import missed, path_by_activity, score
    from sos_py.sim.kinematics import pose_matrix
    truth = [{"id": o.id, "class_name": o.class_name, "x": o.x, "y": o.y, "yaw": o.yaw, "role": o.role}
             for o in world.object_truth()]
    found = [asdict(f) for f in res.found]
    # score in the world frame: undo the odometry drift at the time of each claim (evaluation only)
    for f in found:
        ev = min(ports.eval_poses, key=lambda e: abs(e[0] - f["t"]), default=None)
        f["x_odom"], f["y_odom"] = f["x"], f["y"]
        if ev is not None:
            p = pose_matrix(*ev[2]) @ np.linalg.inv(pose_matrix(*ev[1])) @ np.array([f["x"], f["y"], 0.0, 1.0])
            f["x"], f["y"] = float(p[0]), float(p[1])
    seg = ports.floor.seg_ms
    rep = {"strategy": meta["strategy"], "seed": meta["seed"], "trial": meta["trial"], "perception": perception,
           "camera": "realistic" if world.sensor.enabled else "ideal",
           "queries": meta["queries"], "status": res.status, "message": res.message, "found": found,
           **score(found, truth, meta["queries"]),
           "path_length_m": round(res.path_length_m, 3), "sim_s": round(res.sim_s, 2),
           "wall_s": round(wall_s, 2), "recognitions": res.recognitions,
           "viewpoints_visited": res.viewpoints_visited, "detections": ports.floor.n_detections,
           "tracks": len(ports.tracker.tracks),
           "segmentation_ms_mean": round(float(np.mean(seg)), 1) if seg else None,
           "far_model": meta["far_model"], "vops": meta["vops"], "interim": meta["interim"], "visits": np_free(res.visits),
           "blobs": [_blob_dict(ports, b, truth) for b in ports.blobs()],
           "events": [np_free(e.to_dict()) for e in res.events],
           "path": [[round(v, 3) for v in p] for p in ports.path], "truth": truth, "arena": meta["arena"]}
    rep["missed"] = missed(rep)
    rep["path_by_activity"] = path_by_activity(rep)
    return rep


def _write(out_dir, rep, ports, arena, picture, bag) -> None:
    from sos_py.report.summary import write
    if picture:
        from sos_py.report.draw import draw_mission
        g = ports.grid()
        grid = {"data": g.data.ravel().tolist(), "width": g.data.shape[1], "height": g.data.shape[0],
                "resolution": g.resolution, "origin_x": g.origin_x, "origin_y": g.origin_y}
        draw_mission(out_dir / "path.png", arena.bounds, rep["arena"]["furniture"], rep["truth"], ports.path,
                     rep["visits"], rep["found"], rep["queries"], grid,
                     f"{rep['strategy']}, seed {rep['seed']}: {'all found' if rep['recovered_all'] else 'not all found'}"
                     f" in {rep['path_length_m']:.1f} m")
        rep["path_png"] = str(out_dir / "path.png")
    if bag:
        rep["bag"] = str(out_dir / "mission.bag")
    write(out_dir, rep)


def _warn(line: str) -> None:
    print(line, file=sys.stderr)


def _parser():
    p = argparse.ArgumentParser(prog="sos demo", description=__doc__.split("\n\n")[0])
    p.add_argument("--seed", type=int, default=1, help="arena seed (default 1)")
    p.add_argument("--queries", default=None,
                   help="comma-separated object classes (default shampoo_bottle,cookie_pack,tool_pack)")
    p.add_argument("--strategy", default=None,
                   help=f"one of {', '.join(STRATEGIES)} (default: mission.yaml's, i.e. full)")
    p.add_argument("--out", default=None, help="run folder (default out/demo_<strategy>_<seed>)")
    p.add_argument("--trial", type=int, default=0, help="trial number: other object yaws and start pose")
    p.add_argument("--budget-m", type=float, default=None, help="path budget in m (mission.yaml)")
    p.add_argument("--budget-s", type=float, default=None, help="simulated time budget in s (mission.yaml)")
    p.add_argument("--objects", type=int, default=20, help="objects in the arena (default 20)")
    p.add_argument("--far-model", default=None, help="far GMM model file (default from far.yaml)")
    p.add_argument("--no-bag", action="store_true", help="do not write mission.bag")
    from sos_py.sim.camera_model import add_camera_argument
    add_camera_argument(p)
    add_params_argument(p)
    return p


def main(argv: list[str]) -> int:
    args = _parser().parse_args(argv)
    from .models import ModelMissing
    from .simports import PortError
    try:
        overrides = load_params(args.params, DEMO_SECTIONS, _warn) if args.params else None
        check_package(DEMO_SECTIONS)
        args.strategy = args.strategy or section("mission", overrides)["strategy"]
        trial_seed(args.seed, args.trial)
    except (ConfigError, MissionInputError) as e:
        print(f"sos demo: {e}", file=sys.stderr)
        return 2
    if args.strategy not in STRATEGIES:
        print(f"sos demo: unknown strategy '{args.strategy}'; one of {', '.join(STRATEGIES)}", file=sys.stderr)
        return 2
    queries = [q.strip() for q in args.queries.split(",") if q.strip()] if args.queries is not None else None
    if queries is not None and not queries:
        print("sos demo: --queries is empty: name at least one object", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else workspace_root() / "out" / f"demo_{args.strategy}_{args.seed}"
    from sos_py.sim.arena import DEFAULT_QUERIES

    from .models import fallbacks
    for note in fallbacks(queries or DEFAULT_QUERIES, args.far_model or far_override(overrides),
                          vop_dir_override(overrides)):
        _warn(f"sos demo: note: {note}")
    holder = {}

    def hook(m):
        holder["m"] = m

    def on_sigint(signum, frame):
        if "m" in holder:
            print("sos demo: cancelling the mission (Ctrl-C again to abort)", file=sys.stderr)
            holder["m"].cancel()
            signal.signal(signal.SIGINT, signal.default_int_handler)

    signal.signal(signal.SIGINT, on_sigint)
    print(f"sos demo: seed {args.seed}, strategy {args.strategy}, run folder {out}")
    try:
        rep = run_trial(args.seed, queries, args.strategy, out, args.trial, args.budget_m, args.budget_s,
                        args.far_model, args.objects, bag=not args.no_bag, cancel_hook=hook,
                        log=lambda s: print(s, flush=True), camera=args.camera, overrides=overrides)
    except (MissionInputError, ModelMissing, PortError, ValueError) as e:
        print(f"sos demo: {e}", file=sys.stderr)
        return 2
    print(f"sos demo: {rep['status']}: {rep['n_correct']}/{len(rep['queries'])} queries found correctly, "
          f"{rep['false_claims']} false claims, path {rep['path_length_m']:.1f} m, "
          f"sim {rep['sim_s']:.0f} s, wall {rep['wall_s']:.0f} s")
    print(f"sos demo: wrote {out}/report.json, report.md, path.png" + ("" if args.no_bag else ", mission.bag"))
    return 0 if rep["recovered_all"] else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
