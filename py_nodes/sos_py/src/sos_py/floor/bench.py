"""``./sos bench segmentation``: floor segmentation against the depth-only baseline on simulated pairs.

For each seed an arena is generated; the robot is put at a few random free poses looking into
the room and drives ``--baseline`` metres forward (with a little turn) between the two frames;
odometry is the simulator's noisy dead reckoning.  Ground truth (segmentation ids, object poses)
is used only for scoring.  Figures per distance bin x object-height bin: recall, pixel IoU of the
found objects, ground localisation error; per frame: false positives, pixel IoU, milliseconds of
CPU time on one core (thread time, so other processes on the machine do not inflate it), and
that time scaled to the machine of the issue (where SLIC 640x480 at 10 iterations takes 90 ms).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import asdict
from pathlib import Path

import cv2
import numpy as np

from sos_py.common.camera import rectify
from sos_py.common.config import add_params_argument, params_from_args, section
from sos_py.common.executor import interactive, progress
from sos_py.near.tools import ToolError
from sos_py.sim.camera_model import KinectRealism, add_camera_argument, camera_choice

from .baseline import CPP_METHOD, cpp_status, run_depth_baseline
from .evaluate import score_frame
from .params import FloorParams
from .segmenter import FloorSegmenter
from .superpixels import superpixels

DIST_BINS = [(1.0, 2.0), (2.0, 4.0), (4.0, 6.0)]
HEIGHT_BINS = [(0.01, 0.02), (0.02, 0.05), (0.05, 0.10), (0.10, 0.30)]
MIN_VISIBLE_PX = 4

# each changes the defaults (config/floor.yaml) in one respect, to show what that choice costs
VARIANTS = {
    "one-size-10px": {"superpixels_far_region_size": 0, "superpixels_region_size": 10},
    "slic-2it": {"superpixels_iterations": 2},
    "slic-1it": {"superpixels_iterations": 1},
    "scale-1.0": {"superpixels_scale": 1.0},
    "scale-0.5": {"superpixels_scale": 0.5},
    "seeds": {"superpixels_method": "seeds"},
    "grid": {"superpixels_method": "grid"},
    "lk-grid-residual": {"residual_mode": "grid"},
    "no-appearance": {"appearance_weight": 0.0, "blobs_min_appearance": 0.0},
    "no-colour-refine": {"blobs_refine_novelty": 0.0},
    "no-depth-objects": {"depth_objects_enabled": False},
}


def parse_seeds(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part[1:]:
            a, b = part.split("-", 1)
            out.extend(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    if not out:
        raise ValueError("no seeds given")
    return out


SMALL_CLASSES = ("battery_aa", "marker_pen", "remote_control", "soap_bar", "sponge", "battery_9v")


def add_small_objects(arena, n: int, rng: np.random.Generator):
    """The generated arenas hold few objects under 5 cm: scatter ``n`` more so those bins count."""
    from sos_py.sim.kinematics import circle_hits

    x0, y0, x1, y1 = arena.bounds
    obstacles = arena.obstacles()
    for _ in range(20 * n):
        if n <= 0:
            break
        x, y = rng.uniform(x0 + 0.4, x1 - 0.4), rng.uniform(y0 + 0.4, y1 - 0.4)
        if circle_hits(x, y, 0.15, obstacles) or any(math.hypot(o.x - x, o.y - y) < 0.4
                                                      for o in arena.objects):
            continue
        if math.hypot(x - arena.robot_start[0], y - arena.robot_start[1]) < 0.6:
            continue
        cls = SMALL_CLASSES[int(rng.integers(len(SMALL_CLASSES)))]
        arena, _ = arena.with_object(cls, x, y, float(rng.uniform(-math.pi, math.pi)))
        n -= 1
    return arena


def make_pairs(seed: int, n_pairs: int, baseline: float, extra_small: int = 0, sensor=None):
    """Yield (frame1, frame2, odom1, odom2, truth objects, T_base_optical) for one arena;
    ``sensor`` (sim.camera_model.KinectRealism) picks the camera, None: kinect.yaml's."""
    from sos_py.sim.arena import generate_arena
    from sos_py.sim.kinematics import circle_hits
    from sos_py.sim.world import World

    arena = add_small_objects(generate_arena(seed), extra_small, np.random.default_rng(500 + seed))
    world = World(arena, seed=seed, sensor=sensor)
    try:
        rng = np.random.default_rng(1000 + seed)
        obstacles = arena.obstacles()
        x0, y0, x1, y1 = arena.bounds
        truth = world.object_truth()
        made, tries = 0, 0
        while made < n_pairs and tries < 200:
            tries += 1
            if made == 0:
                x, y, yaw = arena.robot_start
            else:
                x, y = rng.uniform(x0 + 0.6, x1 - 0.6), rng.uniform(y0 + 0.6, y1 - 0.6)
                cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
                yaw = math.atan2(cy - y, cx - x) + rng.uniform(-0.7, 0.7)
            if circle_hits(x, y, 0.45, obstacles) is not None:
                continue
            if any(math.hypot(o.x - x, o.y - y) < 0.45 for o in truth):
                continue
            # the view must stay clear for the first metre (no furniture right in front)
            if circle_hits(x + 1.2 * math.cos(yaw), y + 1.2 * math.sin(yaw), 0.3, obstacles):
                continue
            world.set_robot_pose(x, y, yaw)
            f1 = world.render()
            o1 = world.odom_pose()
            w = float(rng.uniform(-0.08, 0.08))
            st = world.step(baseline, w, 1.0)
            if st.bumped:
                continue
            f2 = world.render()
            o2 = world.odom_pose()
            made += 1
            yield f1, f2, o1, o2, truth, world.T_base_optical
    finally:
        world.close()


def _pose(x, y, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 3] = [x, y]
    return T


def object_rows(f2, truth, T_base_optical, score, seg=None):
    """Per visible object: distance from the camera, height, and the score's match; ``seg``:
    the labels the score used (default the frame's own)."""
    T_bw = np.linalg.inv(f2.T_world_base)
    cam_xy = T_base_optical[:2, 3]
    by_id = {s.obj_id: s for s in score.objects}
    seg = f2.seg if seg is None else seg
    rows = []
    for o in truth:
        vis = int((seg == o.id).sum())
        if vis < MIN_VISIBLE_PX or o.id not in by_id:
            continue
        pb = T_bw @ [o.x, o.y, 0.0, 1.0]
        d = float(np.hypot(*(pb[:2] - cam_xy)))
        s = by_id[o.id]
        rows.append({"id": o.id, "class": o.class_name, "distance_m": d, "height_m": float(o.size[2]),
                     "visible_px": vis, "detected": s.detected, "iou": s.iou,
                     "loc_error_m": s.loc_error_m})
    return rows


def truth_base_xy(f2, truth):
    T_bw = np.linalg.inv(f2.T_world_base)
    return {o.id: (T_bw @ [o.x, o.y, 0.0, 1.0])[:2] for o in truth}


def summarize(rows: list[dict], frames: list[dict]) -> dict:
    bins = []
    for dl, dh in DIST_BINS:
        for hl, hh in HEIGHT_BINS:
            sel = [r for r in rows if dl <= r["distance_m"] < dh and hl <= r["height_m"] < hh]
            found = [r for r in sel if r["detected"]]
            loc = [r["loc_error_m"] / r["distance_m"] for r in found if r["loc_error_m"] is not None]
            loc_m = [r["loc_error_m"] for r in found if r["loc_error_m"] is not None]
            bins.append({"distance_m": [dl, dh], "height_m": [hl, hh], "n": len(sel),
                         "recall": len(found) / len(sel) if sel else None,
                         "iou": float(np.mean([r["iou"] for r in found])) if found else None,
                         "loc_error_rel_median": float(np.median(loc)) if loc else None,
                         "loc_error_m_median": float(np.median(loc_m)) if loc_m else None})
    ms = [f["ms"] for f in frames]
    return {"bins": bins,
            "frames": len(frames),
            "fp_per_frame": float(np.mean([f["fp"] for f in frames])) if frames else None,
            "pixel_iou": float(np.mean([f["pixel_iou"] for f in frames])) if frames else None,
            "ms_per_frame": float(np.mean(ms)) if ms else None,
            "ms_p95": float(np.percentile(ms, 95)) if ms else None,
            "diagnostics": sorted({f["diagnostic"] for f in frames if f.get("diagnostic")})}


def targets(rows: list[dict], summary: dict) -> dict:
    """The issue's targets, evaluated on the figures."""
    def recall(dmax, hl, hh):
        sel = [r for r in rows if 1.0 <= r["distance_m"] < dmax and hl <= r["height_m"] < hh]
        return (sum(r["detected"] for r in sel) / len(sel)) if sel else None

    r510 = recall(5.0, 0.05, 0.10)
    r25 = recall(3.0, 0.02, 0.05)
    locs = [r["loc_error_m"] / r["distance_m"] for r in rows
            if r["detected"] and r["loc_error_m"] is not None and r["distance_m"] < 6.0]
    loc = float(np.median(locs)) if locs else None
    loc90 = float(np.percentile(locs, 90)) if locs else None
    fps = 1000.0 / summary["ms_per_frame"] if summary["ms_per_frame"] else None
    return {"recall_5_10cm_1_5m": r510, "recall_2_5cm_1_3m": r25,
            "fp_per_frame": summary["fp_per_frame"], "loc_error_rel_median": loc,
            "loc_error_rel_p90": loc90, "frames_per_s": fps,
            "frames_per_s_on_reference_machine": fps * summary["reference_slic_ms"] / 90.0
            if fps and summary.get("reference_slic_ms") else None,
            "pass": {"recall_5_10cm": r510 is not None and r510 >= 0.9,
                     "recall_2_5cm": r25 is not None and r25 >= 0.9,
                     "fp": summary["fp_per_frame"] is not None and summary["fp_per_frame"] <= 0.5,
                     "loc": loc is not None and loc <= 0.05,
                     "fps": fps is not None and fps >= 10.0,
                     "fps_on_reference_machine": bool(fps and summary.get("reference_slic_ms"))
                     and fps * summary["reference_slic_ms"] / 90.0 >= 10.0}}


def reference_slic_ms() -> float:
    """SLIC at 640x480, 10 iterations, on this machine now (the issue quotes ~90 ms)."""
    rng = np.random.default_rng(0)
    img = cv2.GaussianBlur((rng.random((480, 640, 3)) * 255).astype(np.uint8), (0, 0), 2)
    best = math.inf
    for _ in range(3):
        t = time.thread_time()
        superpixels(img, "slic", 16, 10)
        best = min(best, (time.thread_time() - t) * 1e3)
    return best


def print_table(name: str, s: dict) -> None:
    print(f"\n== {name}: {s['frames']} frames, FP/frame {s['fp_per_frame']:.2f}, pixel IoU "
          f"{s['pixel_iou']:.2f}, {s['ms_per_frame']:.1f} ms/frame (p95 {s['ms_p95']:.1f})")
    print(f"{'distance':>9} {'height':>10} {'n':>4} {'recall':>7} {'IoU':>5} {'loc %':>6} {'loc m':>6}")
    for b in s["bins"]:
        if b["n"] == 0:
            continue
        f = lambda v, fmt: (fmt % v) if v is not None else "-"   # noqa: E731
        print(f"{b['distance_m'][0]:.0f}-{b['distance_m'][1]:.0f} m {b['height_m'][0]*100:.0f}-"
              f"{b['height_m'][1]*100:.0f} cm {b['n']:>4} {f(b['recall'], '%7.2f')} {f(b['iou'], '%5.2f')} "
              f"{f(b['loc_error_rel_median'] and b['loc_error_rel_median'] * 100, '%6.1f')} "
              f"{f(b['loc_error_m_median'], '%6.3f')}")


def _parse(argv):
    ap = argparse.ArgumentParser(prog="sos bench segmentation", description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", default="1-3", help="arena seeds, e.g. 1,2,5-8 (default 1-3)")
    ap.add_argument("--pairs", type=int, default=4, help="frame pairs per arena (default 4)")
    ap.add_argument("--baseline", type=float, default=0.3, help="m driven between the frames (0.3)")
    ap.add_argument("--extra-small", type=int, default=8,
                    help="objects under 5 cm added to each arena (default 8; 0 = arena as generated)")
    add_params_argument(ap)
    ap.add_argument("--variants", default="", help=f"extra configurations to compare, comma list of "
                    f"{','.join(VARIANTS)} or 'all'")
    ap.add_argument("--set", action="append", default=[], metavar="GROUP_NAME=VALUE",
                    help="override a parameter, e.g. --set mrf_tau=3.5 (repeatable)")
    ap.add_argument("--no-depth", action="store_true", help="skip the depth-only baseline")
    ap.add_argument("--depth-impl", choices=("auto", "cpp", "python"), default="auto",
                    help="depth baseline: the C++ near library's sos_clusters (cpp), its Python "
                    "fallback, or cpp when built (auto, default)")
    ap.add_argument("--json", required=True, help="output JSON")
    add_camera_argument(ap)
    ap.set_defaults(camera="both")
    ap.add_argument("--both-cameras", dest="camera", action="store_const", const="both",
                    help="kinect.yaml's camera and the other one, side by side (the default)")
    return ap.parse_args(argv)


def _sensors(choice: str) -> list:
    """The cameras to run: kinect.yaml's first (its figures are the top-level ones)."""
    if choice != "both":
        return [KinectRealism.from_yaml(camera_choice(choice))]
    default = KinectRealism.from_yaml()
    return [default, default.with_enabled(not default.enabled)]


def _run_camera(sensor, seeds, configs, a, depth_impl, t_start):
    """Every configuration and the depth baseline on this camera's pairs: per-config rows and
    frames, the baseline's, and the baseline's method."""
    rows = {k: [] for k in configs}
    frames = {k: [] for k in configs}
    rows_d, frames_d, method_d = [], [], None
    for seed in progress(seeds, desc=f"segmentation ({_camera_name(sensor)} camera)", unit="arena"):
        for f1, f2, o1, o2, truth, T_bo in make_pairs(seed, a.pairs, a.baseline, a.extra_small, sensor):
            T1, T2 = _pose(*o1) @ T_bo, _pose(*o2) @ T_bo
            T_c2_c1 = np.linalg.inv(T2) @ T1
            txy = truth_base_xy(f2, truth)
            # the segmenter's pixels are rectified (camera_info.D): the truth's labels alike
            seg2 = rectify(f2.seg, f2.camera, f2.distortion, "labels")
            ids = np.where(seg2 > 0, seg2, 0)
            for name, p in configs.items():
                seg = FloorSegmenter(p, f2.camera, distortion=f2.distortion)
                r = seg.segment(f1.rgb, f2.rgb, T_c2_c1, T_bo, f2.depth, _pose(*o2))
                sc = score_frame([(o.bbox, o.mask) for o in r.objects],
                                 [o.ground_xy for o in r.objects], ids, txy)
                rows[name].extend(object_rows(f2, truth, T_bo, sc, seg2))
                frames[name].append({"seed": seed, "fp": sc.false_positives, "pixel_iou": sc.pixel_iou,
                                     "ms": r.ms, "diagnostic": r.diagnostic, "n_objects": len(r.objects)})
            if not a.no_depth:
                # the near library's clusters of the raw cloud, scored on the raw labels
                cl, method_d, ms = run_depth_baseline(f2.depth, f2.rgb, f2.camera, T_bo, depth_impl)
                raw = np.where(f2.seg > 0, f2.seg, 0)
                sc = score_frame([(c.bbox, c.mask) for c in cl], [c.ground_xy for c in cl], raw, txy)
                rows_d.extend(object_rows(f2, truth, T_bo, sc))
                frames_d.append({"seed": seed, "fp": sc.false_positives, "pixel_iou": sc.pixel_iou,
                                 "ms": ms})
        if not interactive():
            print(f"{_camera_name(sensor)} camera, seed {seed}: {len(frames['default'])} frames so far "
                  f"({time.time() - t_start:.0f} s)", file=sys.stderr)
    return rows, frames, rows_d, frames_d, method_d


def _camera_name(sensor) -> str:
    return "realistic" if sensor.enabled else "ideal"


def _depth_impl(a) -> tuple[str, str]:
    """(implementation of the depth baseline, error message or '')."""
    if a.no_depth or a.depth_impl == "python":
        return a.depth_impl, ""
    why = cpp_status()
    if why and a.depth_impl == "cpp":
        return "", why
    if why:
        print(f"sos bench segmentation: depth baseline falls back to Python: {why}", file=sys.stderr)
        return "python", ""
    return "cpp", ""


def _summaries(name, configs, rows, frames, rows_d, frames_d, method_d, ref, no_depth) -> dict:
    out = {"floor": {}, "depth_baseline": None}
    for k in configs:
        s = summarize(rows[k], frames[k])
        s["reference_slic_ms"] = ref
        s["targets"] = targets(rows[k], s)
        if k != "default":
            s["params_changed"] = VARIANTS[k]
        out["floor"][k] = s
        print_table(f"{name} camera: floor segmentation [{k}]", s)
    if not no_depth:
        s = summarize(rows_d, frames_d)
        s["reference_slic_ms"] = ref
        s["targets"] = targets(rows_d, s)
        s["method"] = method_d
        s["timing"] = ("CPU time: this thread + the sos_clusters process (start-up and PCD file "
                       "included)" if method_d == CPP_METHOD else "CPU thread time")
        out["depth_baseline"] = s
        print_table(f"{name} camera: depth-only baseline (RANSAC plane + Euclidean clusters) by {method_d}", s)
    return out


def main(argv: list[str]) -> int:
    a = _parse(argv)
    try:
        sensors = _sensors(a.camera)
        seeds = parse_seeds(a.seeds)
        params = FloorParams.from_dict(section("floor", params_from_args(a, "sos bench segmentation", ("floor",))))
        if a.set:
            over = dict(kv.split("=", 1) for kv in a.set)
            params = FloorParams.from_dict({**asdict(params), **over})
    except ValueError as e:  # ConfigError too
        print(f"sos bench segmentation: {e}", file=sys.stderr)
        return 2
    variants = list(VARIANTS) if a.variants == "all" else [v for v in a.variants.split(",") if v]
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        print(f"sos bench segmentation: unknown variant(s) {unknown}; known: {list(VARIANTS)}",
              file=sys.stderr)
        return 2
    try:
        import sos_py.sim.world  # noqa: F401
    except ImportError as e:
        print(f"sos bench segmentation: the simulator is not available ({e})", file=sys.stderr)
        return 3
    depth_impl, why = _depth_impl(a)
    if why:
        print(f"sos bench segmentation: {why}", file=sys.stderr)
        return 3
    cv2.setNumThreads(1)
    configs = {"default": params}
    for v in variants:
        d = asdict(params)
        d.update(VARIANTS[v])
        configs[v] = FloorParams(**d)
    ref = reference_slic_ms()
    t_start = time.time()
    out = {"command": "sos bench segmentation " + " ".join(argv), "seeds": seeds, "pairs_per_seed": a.pairs,
           "baseline_m": a.baseline, "extra_small_objects": a.extra_small, "reference_slic_640x480_10it_ms": ref,
           "timing": "CPU thread time of one segmentation (one core, cv2 single-threaded; the "
                     "rectification of the two frames and the depth included)",
           "load_average": list(os.getloadavg()), "cameras": {}}
    for sensor in sensors:
        name = _camera_name(sensor)
        try:
            res = _run_camera(sensor, seeds, configs, a, depth_impl, t_start)
        except ToolError as e:
            print(f"sos bench segmentation: depth baseline: {e}", file=sys.stderr)
            return 3
        out["cameras"][name] = _summaries(name, configs, *res, ref, a.no_depth)
    first = _camera_name(sensors[0])
    out["camera"] = first                     # the top-level figures are kinect.yaml's camera's
    out["floor"] = out["cameras"][first]["floor"]
    out["depth_baseline"] = out["cameras"][first]["depth_baseline"]
    out["load_average_end"] = list(os.getloadavg())
    print(f"\nreference: SLIC 640x480 10 iterations = {ref:.0f} ms here (the issue quotes ~90 ms); "
          f"load average {out['load_average'][0]:.1f} -> {out['load_average_end'][0]:.1f}")
    for name, c in out["cameras"].items():
        print(f"targets ({name} camera):", json.dumps(c["floor"]["default"]["targets"],
                                                      default=lambda v: round(v, 3)))
    Path(a.json).parent.mkdir(parents=True, exist_ok=True)
    with open(a.json, "w") as f:
        json.dump(out, f, indent=1, default=float)
    print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
