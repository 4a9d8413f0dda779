"""``./sos bench far``: time to score one blob against all queries (target <= 1 ms, one core).

Times (CPU time of this process, so other jobs on the machine do not count) three steps on real-sized blobs (12-24 px): the descriptor, the GMM scores of every query
(all model objects, the worst case), and the pose likelihood for the best query (chamfer
refinement included). Uses ``--model`` if given, else trains a model on synthetic objects (a few
seconds), so the bench runs anywhere.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from sos_py.common.config import ConfigError, add_params_argument, params_from_args, section

from . import features as F
from .model import ModelError, load
from .pose import PoseEstimator
from .train import TrainConfig, fit_model
from .synthetic import synthetic_samples


def _one_core():
    # the target is per core; keep BLAS from spreading a tiny matmul over threads
    from threadpoolctl import threadpool_limits
    return threadpool_limits(1)


def _timed(fn, repeat):
    """(wall s, CPU s) per call of fn() (CPU time: what one core spends, whatever else runs)."""
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - w0) / repeat, (time.process_time() - c0) / repeat


def bench(model, blobs, repeat: int = 5) -> dict:
    n = len(blobs)
    feats = [F.describe(img, m, model.descriptor) for img, m in blobs]
    w_desc, c_desc = _timed(lambda: [F.describe(img, m, model.descriptor) for img, m in blobs], repeat)
    w_score, c_score = _timed(lambda: [model.scores(f) for f in feats], repeat)
    pe = PoseEstimator(model)
    for j in range(len(model.objects)):     # dictionaries are built once per object, at start
        pe._dictionary(j)
    best = [int(np.argmax(model.scores(f))) for f in feats]
    w_pose, c_pose = _timed(lambda: [pe.estimate(model.project(f), b, img, m)
                                     for (img, m), f, b in zip(blobs, feats, best)], 1)
    ms = 1000.0 / n
    res = {"n_blobs": n, "n_queries": len(model.objects), "n_components": int(len(model.comp_object)),
           "pca_dim": model.dim, "descriptor": model.descriptor,
           "describe_ms": c_desc * ms, "score_all_queries_ms": c_score * ms,
           "describe_and_score_ms": (c_desc + c_score) * ms,
           "describe_and_score_wall_ms": (w_desc + w_score) * ms,
           "pose_one_query_ms": c_pose * ms, "load_average_1min": os.getloadavg()[0],
           "target_ms": 1.0}
    res["meets_target"] = bool(res["describe_and_score_ms"] <= res["target_ms"])
    return res


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="sos bench far", description=__doc__.split("\n\n")[0])
    p.add_argument("--model", help="far model file (.npz); default: a synthetic 50-object model")
    p.add_argument("--images", help="folder of test blobs (objN__DEG.png on dark background)")
    p.add_argument("--n", type=int, default=200, help="blobs to time")
    p.add_argument("--json", default=None, help="write the figures here")
    add_params_argument(p)
    args = p.parse_args(argv)
    try:
        train = section("far", params_from_args(args, "sos bench far", ("far",))).get("train") or {}
    except ConfigError as e:
        print(f"sos bench far: {e}", file=sys.stderr)
        return 2
    _limits = _one_core()  # noqa: F841  (kept alive for the run)
    rng = np.random.default_rng(0)
    try:
        if args.model:
            model = load(args.model)
        else:
            cfg = TrainConfig(**{**{k: tuple(v) if isinstance(v, list) else v for k, v in train.items()}, "n_aug": 4})
            model = fit_model(synthetic_samples(50, 18, seed=1), cfg, log=lambda *_: None)
        if args.images:
            from .train import list_images
            files = list_images(args.images)[: args.n]
            imgs = [F.load_rgb(f) for _, _, f in files]
        else:
            imgs = [F.far_view(s.rgb, rng) for s in synthetic_samples(10, 20, seed=2)][: args.n]
        blobs = [(im, F.mask_from_dark_background(im)) for im in imgs]
        blobs = [(im, m) for im, m in blobs if m.sum() >= F.MIN_MASK_PX]
        if not blobs:
            raise ValueError("no usable blob to time")
    except (ModelError, FileNotFoundError, ValueError) as e:
        print(f"sos bench far: {e}", file=sys.stderr)
        return 1
    res = bench(model, blobs)
    for k, v in res.items():
        print(f"{k:24s} {v:.3f}" if isinstance(v, float) else f"{k:24s} {v}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
