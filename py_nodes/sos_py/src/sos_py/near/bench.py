"""``./sos bench recognition [--json OUT]``: the near recognizer's tables on held-out simulated
viewpoints.

- Table I (002): accuracy, ms per object, keypoints and points per object for SIFT-3D,
  Harris-3D, subsample-2cm and subsample-1cm keypoints, all with PFHRGB bag-of-words + SVM.
- Table II (002): PFHRGB vs SHOTCOLOR on subsample-2cm keypoints.
- Fig. 7 (001): accuracy against the number of ICP-registered frames (1-6) for several angular
  shifts between frames, on approach sequences; and the slim objects seen from their narrow
  side (poor viewpoints), 1 frame vs 4.

Training views and test views are drawn with different seeds (different azimuths and distances).
Targets: subsample-1cm PFHRGB >= 91 % in <= 50 ms per object; slim/poor: 4 frames >= 15 points
better than 1.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from sos_py.common.config import add_params_argument, params_from_args
from sos_py.sim.camera_model import KinectRealism, add_camera_argument, camera_choice

from .tools import ToolError, run_tool
from .train import camera_tag, out_dir, render_training_set, train

TABLE1 = ("sift3d", "harris3d", "subsample2cm", "subsample1cm")
PAPER_T1 = {"sift3d": 78.23, "harris3d": 71.4, "subsample2cm": 86.5, "subsample1cm": 91.43}
PAPER_T2 = {"pfhrgb": 86.5, "shotcolor": 84.1}


def slim_classes(library) -> list[str]:
    """Objects whose footprint is at least 2.2 times longer than wide (narrow side views)."""
    out = []
    for name, c in library.items():
        sx, sy, _ = c.size
        if min(sx, sy) / max(sx, sy) <= 0.45:
            out.append(name)
    return sorted(out)


def poor_azimuth(library, name: str) -> float:
    """Azimuth (object frame) that faces the object's narrow side."""
    sx, sy, _ = library[name].size
    return 90.0 if sx < sy else 0.0  # x thinner: the +y end is the narrow side


def bench(model: Path, data: Path, frames: int = 1, tag: str = "", threads: int = 1) -> dict:
    out = model / f"bench_{tag or data.name}_f{frames}.json"
    return run_tool("sos_near_bench", ["--model", model, "--data", data, "--frames", str(frames),
                                       "--threads", str(threads)], json_out=out)


def row(name: str, r: dict) -> dict:
    found = [s for s in r["samples"] if s["predicted"] is not None]
    return {"method": name, "accuracy": r["accuracy"], "ms_per_object": r["ms_per_object"],
            "cpu_ms_per_object": r["cpu_ms_per_object"],
            "accuracy_segmented": (sum(s["predicted"] == s["label"] for s in found) / len(found)
                                   if found else 0.0),
            "keypoints_per_object": r["keypoints_per_object"],
            "points_per_object": r["points_per_object"], "n": r["n"], "failed": r["failed"],
            "segmentation_ms_per_object": r["segmentation_ms_per_object"]}


def per_class(r: dict) -> dict:
    acc: dict[str, list[int]] = {}
    for s in r["samples"]:
        acc.setdefault(s["label"], []).append(int(s["predicted"] == s["label"]))
    return {k: float(np.mean(v)) for k, v in sorted(acc.items())}


def needed_models(skip: set) -> list[tuple[str, str]]:
    """(keypoints, descriptor) of every model the parts not skipped use."""
    need = [(kp, "pfhrgb") for kp in TABLE1] if "table1" not in skip else []
    need += [("subsample2cm", d) for d in ("pfhrgb", "shotcolor")] if "table2" not in skip else []
    need += [("subsample1cm", "pfhrgb")] if "fig7" not in skip else []
    return list(dict.fromkeys(need))


def train_task(data: str, model: str, keypoints: str, descriptor: str, words: int, seed: int,
               extra: list) -> dict:
    """One model (a task of common.executor: sos_near_train in its own process)."""
    return train(Path(data), Path(model), keypoints, descriptor, words, seed, extra)


def train_models(data: Path, models: Path, need, words: int, seed: int, extra: list, jobs: int) -> None:
    """Train the models not yet in ``models``, ``jobs`` at a time; ToolError if any fails."""
    from sos_py.common.executor import Task, run_tasks

    todo = [(kp, d) for kp, d in need if not (models / f"{kp}_{d}" / "classifier.yaml").exists()]
    tasks = [Task(f"{kp}+{d}", "sos_py.near.bench:train_task",
                  {"data": str(data), "model": str(models / f"{kp}_{d}"), "keypoints": kp, "descriptor": d,
                   "words": words, "seed": seed, "extra": extra}) for kp, d in todo]
    res = run_tasks(tasks, jobs, desc="training models", unit="model", describe=lambda t, r: (
        f"  {t.key}: ERROR {r['error']}" if "error" in r else
        f"  trained {t.key}: cv accuracy {100 * r['cv_accuracy']:.1f}% ({r['seconds']:.0f} s)"))
    failed = [f"{k}: {r['error']}" for k, r in res.items() if "error" in r]
    if failed:
        raise ToolError("; ".join(failed))


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="sos bench recognition", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", type=Path, help="write every figure here")
    ap.add_argument("--train-views", type=int, default=48, help="training views per object")
    ap.add_argument("--test-views", type=int, default=16, help="held-out views per object")
    ap.add_argument("--classes", help="comma-separated subset of the library (default: all)")
    ap.add_argument("--words", type=int, default=100)
    ap.add_argument("--shifts", default="2.5,5,10", help="deg between registered frames")
    ap.add_argument("--sequences", type=int, default=3, help="approach sequences per object/shift")
    ap.add_argument("--slim-sequences", type=int, default=8, help="poor-view sequences per slim object")
    ap.add_argument("--skip", default="", help="comma list of parts to skip: table1,table2,fig7")
    ap.add_argument("--svm-grid", action="store_true",
                    help="choose C and gamma by cross-validation for every model (slow); default: "
                         "C=10, gamma=0.5, the grid's choice for subsample-1cm PFHRGB")
    ap.add_argument("--threads", type=int, default=1,
                    help="OpenMP threads per recognition; on a shared 2-core machine one thread "
                         "is faster than two (idle spinning of the second)")
    ap.add_argument("--seed", type=int, default=1)
    add_params_argument(ap)
    # the models are trained on files under out/near/bench: local workers only (no --scheduler)
    ap.add_argument("--jobs", type=int, default=1,
                    help="views rendered and models trained in this many local processes (default 1)")
    add_camera_argument(ap)
    args = ap.parse_args(argv)
    try:
        params_from_args(args, "sos bench recognition", ())   # its parameters are the C++ tool's own
        if args.jobs < 1:
            raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    except ValueError as e:
        print(f"sos bench recognition: {e}", file=sys.stderr)
        return 2
    svm_args = [] if args.svm_grid else ["--C", "10", "--gamma", "0.5"]
    skip = set(filter(None, args.skip.split(",")))
    t0 = time.time()
    try:
        from .views import _sim, render_sequences
        library = _sim()[0]
        classes = args.classes.split(",") if args.classes else sorted(library)
        unknown = [c for c in classes if c not in library]
        if unknown:
            print(f"sos bench recognition: unknown objects {unknown}", file=sys.stderr)
            return 2
        realistic = KinectRealism.from_yaml(camera_choice(args.camera)).enabled
        root = out_dir() / "bench"
        tag = f"{len(classes)}c_{camera_tag(realistic)}"
        train_dir = render_training_set(root / f"train_{tag}_{args.train_views}", classes,
                                        args.train_views, args.seed, prefix="train", jobs=args.jobs,
                                        realistic=realistic)
        test_dir = render_training_set(root / f"test_{tag}_{args.test_views}", classes,
                                       args.test_views, args.seed + 1000, prefix="test", jobs=args.jobs,
                                       realistic=realistic)
        models = root / f"models_{tag}"
        result: dict = {"camera": camera_tag(realistic), "classes": classes, "threads": args.threads,
                        "train_views_per_object": args.train_views,
                        "test_views_per_object": args.test_views, "words": args.words}

        train_models(train_dir, models, needed_models(skip), args.words, args.seed, svm_args, args.jobs)

        def model_for(kp: str, desc: str) -> Path:
            return models / f"{kp}_{desc}"

        if "table1" not in skip:
            rows = []
            for kp in TABLE1:
                r = bench(model_for(kp, "pfhrgb"), test_dir, threads=args.threads)
                rows.append(row(kp, r) | {"paper_accuracy": PAPER_T1[kp] / 100.0,
                                          "per_class": per_class(r)})
            result["table1"] = rows
            print("\nTable I (PFHRGB BoW, held-out views)")
            print(f"{'keypoints':<14}{'acc %':>8}{'paper %':>9}{'ms/obj':>9}{'cpu ms':>9}"
                  f"{'kp/obj':>9}{'pts/obj':>9}")
            for r in rows:
                print(f"{r['method']:<14}{100 * r['accuracy']:>8.1f}{100 * r['paper_accuracy']:>9.2f}"
                      f"{r['ms_per_object']:>9.1f}{r['cpu_ms_per_object']:>9.1f}"
                      f"{r['keypoints_per_object']:>9.0f}{r['points_per_object']:>9.0f}")
        if "table2" not in skip:
            rows = []
            for desc in ("pfhrgb", "shotcolor"):
                r = bench(model_for("subsample2cm", desc), test_dir, threads=args.threads)
                rows.append(row(desc, r) | {"paper_accuracy": PAPER_T2[desc] / 100.0})
            result["table2"] = rows
            print("\nTable II (subsample-2cm keypoints)")
            print(f"{'descriptor':<14}{'acc %':>8}{'paper %':>9}{'ms/obj':>9}{'cpu ms':>9}"
                  f"{'kp/obj':>9}{'pts/obj':>9}")
            for r in rows:
                print(f"{r['method']:<14}{100 * r['accuracy']:>8.1f}{100 * r['paper_accuracy']:>9.2f}"
                      f"{r['ms_per_object']:>9.1f}{r['cpu_ms_per_object']:>9.1f}"
                      f"{r['keypoints_per_object']:>9.0f}{r['points_per_object']:>9.0f}")
        if "fig7" not in skip:
            model = model_for("subsample1cm", "pfhrgb")
            rng = np.random.default_rng(args.seed + 2000)
            curves = {}
            for shift in [float(s) for s in args.shifts.split(",")]:
                seq_dir = root / f"seq_{tag}_{args.sequences}_shift{shift:g}"
                for c in classes:
                    starts = [(float(rng.uniform(1.3, 2.0)), float(rng.uniform(0, 360)))
                              for _ in range(args.sequences)]
                    render_sequences(seq_dir, c, starts, shift, 6, rng, realistic=realistic)
                curve = []
                for k in range(1, 7):
                    r = bench(model, seq_dir, k, tag=seq_dir.name, threads=args.threads)
                    curve.append({"frames": k, "accuracy": r["accuracy"],
                                  "points_per_object": r["points_per_object"],
                                  "ms_per_object": r["ms_per_object"],
                                  "registration_ms_per_object": r["registration_ms_per_object"]})
                curves[f"{shift:g}"] = curve
                print(f"\nFig. 7, shift {shift:g} deg: " + "  ".join(
                    f"{p['frames']}f {100 * p['accuracy']:.1f}%" for p in curve))
            result["fig7"] = curves
            slim = [c for c in slim_classes(library) if c in classes]
            if slim:
                seq_dir = root / f"slim_{len(slim)}c_{args.slim_sequences}"
                for c in slim:
                    base = poor_azimuth(library, c)
                    starts = [(float(rng.uniform(1.3, 2.0)),
                               float(base + 180.0 * (i % 2) + rng.uniform(-10, 10)))
                              for i in range(args.slim_sequences)]
                    render_sequences(seq_dir, c, starts, 5.0, 6, rng, realistic=realistic)
                # sos_near_bench needs >= 2 class folders: the slim set has several
                slim_curve = []
                for k in range(1, 7):
                    r = bench(model, seq_dir, k, tag=seq_dir.name, threads=args.threads)
                    slim_curve.append({"frames": k, "accuracy": r["accuracy"],
                                       "points_per_object": r["points_per_object"]})
                gain = slim_curve[3]["accuracy"] - slim_curve[0]["accuracy"]
                result["slim_poor_views"] = {"classes": slim, "shift_deg": 5.0,
                                             "curve": slim_curve, "gain_4_vs_1": gain}
                print(f"\nslim objects {slim} from their narrow side, 5 deg shift: "
                      + "  ".join(f"{p['frames']}f {100 * p['accuracy']:.1f}%" for p in slim_curve)
                      + f"; 4 vs 1 frame: {100 * gain:+.1f} points")
        targets = {}
        if "table1" in result:
            s1 = next(r for r in result["table1"] if r["method"] == "subsample1cm")
            targets["subsample1cm_accuracy_ge_0.91"] = s1["accuracy"] >= 0.91
            targets["subsample1cm_ms_le_50"] = s1["ms_per_object"] <= 50.0
            targets["subsample1cm_cpu_ms_le_50"] = s1["cpu_ms_per_object"] <= 50.0
        if "slim_poor_views" in result:
            targets["slim_4_frames_ge_15_points"] = result["slim_poor_views"]["gain_4_vs_1"] >= 0.15
        result["targets"] = targets
        result["seconds"] = time.time() - t0
    except (ToolError, RuntimeError, ValueError) as e:
        print(f"sos bench recognition: {e}", file=sys.stderr)
        return 1
    print("\ntargets: " + ", ".join(f"{k} {'PASS' if v else 'MISS'}" for k, v in targets.items()))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))
        print(f"wrote {args.json}")
    return 0
