"""Evaluate the far guess: ``./sos eval far --train DIR --train-step 20 --test DIR --json OUT``.

Trains on the images of the train folder whose pose is a multiple of the step (full resolution,
augmented as in ``train.py``), then classifies every image of the test folder as it is, with:

* the default model (``chroma_shape`` descriptor, PCA 24, per-object GMMs): top1, top3,
  auc_mean (each object's score against all others), recall_at_ep / pruned_at_ep (share of true
  objects kept / other objects dropped at the EP threshold, one view), pose error on asymmetric
  objects, and top1 after fusing 1..8 views of neighbouring poses with the belief (eq. 4 of 001);
* ``baseline_top1``: 1-nearest-neighbour on raw pixels (whole frame at 16x16 RGB, the train
  images as they are);
* ``paper_top1``: the papers' exact method (82-d Hu + RGB histograms, PCA to 7, GMM) trained by
  the papers' recipe (5 sizes, no lighting change), and ``paper_features_augmented_top1``: the
  same features trained with our augmentation.

A test image whose blob cannot be described (mask < 20 px, ...) counts as a miss and gives no
belief update; the JSON lists how many and why.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

import cv2
import numpy as np

from sos_py.sim.camera_model import add_camera_argument, camera_choice

from . import features as F
from .belief import fuse_eps
from .model import FarModel
from .pose import PoseEstimator, angle_diff_deg
from .train import TrainConfig, fit_model, list_images, load_samples, parse_range

BASELINE_PX = 16


def describe_all(model_descriptor: str, images, masks):
    from sos_py.common.executor import progress

    feats, ok, reasons = [], [], Counter()
    for img, m in progress(zip(images, masks), total=len(images), desc="far eval: descriptors", unit="image"):
        try:
            feats.append(F.describe(img, m, model_descriptor))
            ok.append(True)
        except F.FeatureError as e:
            reasons[_reason_kind(str(e))] += 1
            feats.append(None)
            ok.append(False)
    return feats, np.array(ok, bool), reasons


def _reason_kind(msg: str) -> str:
    return msg.split(":")[0] if "mask has" not in msg else f"mask < {F.MIN_MASK_PX} px"


def score_matrix(model: FarModel, feats, ok) -> np.ndarray:
    """Posterior over all model objects per test image; rows of unusable blobs stay uniform."""
    n = len(feats)
    post = np.full((n, len(model.objects)), 1.0 / len(model.objects))
    idx = np.nonzero(ok)[0]
    if len(idx):
        post[idx] = model.scores(np.stack([feats[i] for i in idx]), mode="posterior")
    return post


def topk(post: np.ndarray, truth: np.ndarray, ok: np.ndarray, k: int) -> float:
    order = np.argsort(-post, axis=1)[:, :k]
    hit = (order == truth[:, None]).any(axis=1) & ok
    return float(hit.mean())


def auc_mean(post: np.ndarray, truth: np.ndarray) -> float:
    from sklearn.metrics import roc_auc_score
    aucs = [roc_auc_score(truth == j, post[:, j]) for j in range(post.shape[1])
            if 0 < (truth == j).sum() < len(truth)]
    return float(np.mean(aucs)) if aucs else float("nan")


def asymmetric_objects(model: FarModel, min_change: float = 650.0) -> list[int]:
    """Objects whose look changes with yaw, so that a pose error means something.

    The measure is the median distance between dictionary images one orientation step apart
    (normalized 32x32 brightness plus mask x 100, L2). Turntable-symmetric objects (bowl, plate,
    ring, pear, plain cans) stay below ``min_change``; textured or elongated ones are above.
    """
    out = []
    for j in range(len(model.objects)):
        sel = np.nonzero(model.dict_object == j)[0]
        sel = sel[np.argsort(model.dict_yaw[sel])]
        if len(sel) < 4:
            continue
        v = np.hstack([model.dict_images[sel].reshape(len(sel), -1).astype(float),
                       model.dict_masks[sel].reshape(len(sel), -1).astype(float) * 100.0])
        near = np.linalg.norm(v - np.roll(v, -1, axis=0), axis=1)
        if np.median(near) >= min_change:
            out.append(j)
    return out


def raw_pixel_baseline(train_samples, test_images, test_truth, obj_index) -> float:
    """1-NN on raw pixels: each image (or blob crop) resized to 16x16 RGB, L2 distance."""
    def vec(img):
        return cv2.resize(img, (BASELINE_PX, BASELINE_PX), interpolation=cv2.INTER_AREA).astype(np.float32).ravel()
    Xtr = np.stack([vec(s.rgb) for s in train_samples])
    ytr = np.array([obj_index[s.obj] for s in train_samples])
    Xte = np.stack([vec(im) for im in test_images])
    d = (Xte ** 2).sum(1)[:, None] - 2 * Xte @ Xtr.T + (Xtr ** 2).sum(1)[None]
    return float((ytr[d.argmin(axis=1)] == test_truth).mean())


def fused_top1(post: np.ndarray, truth: np.ndarray, test_obj_yaw, max_views: int = 8) -> dict:
    """Top1 after fusing n neighbouring poses (n = 1..max_views) of each test image."""
    groups: dict[int, list[int]] = {}
    for i, (o, _) in enumerate(test_obj_yaw):
        groups.setdefault(o, []).append(i)
    for o in groups:
        groups[o].sort(key=lambda i: test_obj_yaw[i][1])
    out = {}
    for n in range(1, max_views + 1):
        hits, total = 0, 0
        for idx in groups.values():
            m = len(idx)
            for s in range(m):
                views = [idx[(s + t) % m] for t in range(min(n, m))]
                ep = fuse_eps(post[views])
                hits += int(np.argmax(ep) == truth[idx[s]])
                total += 1
        out[str(n)] = hits / max(1, total)
    return out


def fused_recall(ep1: np.ndarray, truth: np.ndarray, test_obj_yaw, max_views: int, thr: float) -> dict:
    """Share of true objects still at or above the EP threshold after n neighbouring views."""
    groups: dict[int, list[int]] = {}
    for i, (o, _) in enumerate(test_obj_yaw):
        groups.setdefault(o, []).append(i)
    out = {}
    for n in (1, 2, 4, max_views):
        kept = [fuse_eps(ep1[[idx[(s + t) % len(idx)] for t in range(min(n, len(idx)))]])[truth[idx[s]]] >= thr
                for idx in (sorted(g, key=lambda i: test_obj_yaw[i][1]) for g in groups.values())
                for s in range(len(idx))]
        out[str(n)] = float(np.mean(kept))
    return out


def confusion_png(post, truth, names, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(names)
    cm = np.zeros((n, n))
    for t, p in zip(truth, post.argmax(axis=1)):
        cm[t, p] += 1
    cm /= np.maximum(cm.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(8, 7), dpi=110)
    im = ax.imshow(cm, cmap="viridis", vmin=0, vmax=1)
    ticks = np.arange(n)
    ax.set_xticks(ticks[::max(1, n // 25)])
    ax.set_yticks(ticks[::max(1, n // 25)])
    short = [s.replace("obj", "") for s in names]
    ax.set_xticklabels([short[i] for i in ticks[::max(1, n // 25)]], fontsize=6, rotation=90)
    ax.set_yticklabels([short[i] for i in ticks[::max(1, n // 25)]], fontsize=6)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.set_title(title, fontsize=9)
    fig.colorbar(im, ax=ax, fraction=0.046)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def evaluate(train, test, ep_threshold: float = 0.45, max_views: int = 8, with_paper: bool = True,
             cfg: TrainConfig | None = None, confusion_path: Path | None = None, provenance=None,
             asymmetric=None, log=print) -> dict:
    """``train``: Samples; ``test``: (object, yaw, rgb, mask or None) tuples, classified as they are.

    ``asymmetric``: names of the objects whose pose error counts (None: found from the images).
    """
    t0 = time.time()
    cfg = cfg or TrainConfig()
    model = fit_model(train, cfg, provenance, log=log)
    t_train = time.time() - t0
    oidx = {o: i for i, o in enumerate(model.objects)}
    test = [t for t in test if t[0] in oidx]
    if not test:
        raise FileNotFoundError("no test image of the trained objects")
    imgs = [t[2] for t in test]
    masks = [t[3] if t[3] is not None else F.mask_from_dark_background(t[2]) for t in test]
    truth = np.array([oidx[t[0]] for t in test])
    obj_yaw = [(oidx[t[0]], t[1]) for t in test]

    t1 = time.time()
    feats, ok, reasons = describe_all(model.descriptor, imgs, masks)
    post = score_matrix(model, feats, ok)
    t_score = (time.time() - t1) / len(test)
    res = {"n_train_images": len(train), "n_test_images": len(test), "n_objects": len(model.objects),
           "descriptor": model.descriptor, "pca_dim": model.dim,
           "n_rejected": int((~ok).sum()), "rejected_reasons": dict(reasons),
           "temperature": model.temperature,
           "gmm_components": model.provenance.get("components_per_object")}
    res["top1"] = topk(post, truth, ok, 1)
    res["top3"] = topk(post, truth, ok, 3)
    res["auc_mean"] = auc_mean(post, truth)
    # EP of one view: P(E_q | I) as the belief fuses it; unusable blobs give no update (EP 0.5)
    ep1 = model.existence(post)
    ep1[~ok] = 0.5
    true_p = ep1[np.arange(len(truth)), truth]
    other = np.ones_like(post, bool)
    other[np.arange(len(truth)), truth] = False
    res["ep_threshold"] = ep_threshold
    res["recall_at_ep"] = float((true_p >= ep_threshold).mean())
    res["pruned_at_ep"] = float((ep1[other] < ep_threshold).mean())
    res["fused"] = fused_top1(ep1, truth, obj_yaw, max_views)
    res["fused_recall_at_ep"] = fused_recall(ep1, truth, obj_yaw, max_views, ep_threshold)
    per_obj = {model.objects[j]: float((post[truth == j].argmax(1) == j).mean())
               for j in range(len(model.objects)) if np.any(truth == j)}
    res["worst_objects"] = dict(sorted(per_obj.items(), key=lambda kv: kv[1])[:5])

    # pose from far on asymmetric objects, w.r.t. the true object
    asym = asymmetric_objects(model) if asymmetric is None else [oidx[n] for n in asymmetric if n in oidx]
    pe = PoseEstimator(model)
    err, err_nn = [], []
    for i in np.nonzero(ok)[0]:
        if truth[i] not in asym:
            continue
        est = pe.estimate(model.project(feats[i]), int(truth[i]), imgs[i], masks[i])
        err.append(float(angle_diff_deg(est.yaw_deg, obj_yaw[i][1])))
        err_nn.append(float(angle_diff_deg(est.nn_yaw_deg, obj_yaw[i][1])))
    res["asymmetric_objects"] = [model.objects[j] for j in asym]
    res["pose_error_median_deg"] = float(np.median(err)) if err else None
    res["pose_error_median_deg_nn_only"] = float(np.median(err_nn)) if err_nn else None
    res["pose_within_30deg"] = float(np.mean(np.array(err) <= 30)) if err else None

    res["baseline_top1"] = raw_pixel_baseline(train, imgs, truth, oidx)
    if with_paper:
        for key, pcfg in (("paper_top1", TrainConfig.paper()),
                          ("paper_features_augmented_top1", TrainConfig(descriptor="hu_rgb82", pca_dim=7))):
            if train and train[0].mask is not None:
                pcfg.n_aug, pcfg.keep_original = cfg.n_aug, True     # renders: jitter as the default
            pm = fit_model(train, pcfg, provenance, log=log)
            pf, pok, _ = describe_all(pm.descriptor, imgs, masks)
            res[key] = topk(score_matrix(pm, pf, pok), truth, pok, 1)
    if confusion_path is not None:
        confusion_png(post, truth, model.objects, confusion_path,
                      f"far guess ({model.descriptor}): top1 {res['top1']:.3f} on {len(test)} images")
        res["confusion_png"] = str(confusion_path)
    res["train_seconds"] = round(t_train, 1)
    res["describe_and_score_ms_per_blob"] = round(1000 * t_score, 3)
    res["seconds"] = round(time.time() - t0, 1)
    return res


def folder_data(train_dir, test_dir, step, objects):
    train = load_samples(train_dir, step, objects)
    test = [(o, d, F.load_rgb(p), None) for o, d, p in list_images(test_dir, None, objects)]
    return train, test, {"source": str(Path(train_dir).resolve()), "step_deg": step,
                         "test": str(Path(test_dir).resolve())}


def library_data(step: float, test_distances, log=print, jobs: int = 1, realistic: bool | None = None):
    """Train: T = 360/step orientations x 5 distances (5-8 m); test: orientations half a step
    off, at ``test_distances`` (the far part of the arena), with the renderer's sensor noise."""
    from sos_py.common.config import workspace_root
    from . import library
    names = library.object_names()
    cache = workspace_root() / "out" / "far"
    n = int(round(360.0 / step))
    train, meta = library.render_views(names, [360.0 * t / n for t in range(n)], library.DISTANCES_M,
                                       cache=cache, log=log, jobs=jobs, realistic=realistic)
    test_s, _ = library.render_views(names, [360.0 * (t + 0.5) / n for t in range(n)], test_distances,
                                     cache=cache, log=log, near_fallback=False, jobs=jobs,
                                     realistic=realistic)
    test = [(s.obj, s.yaw_deg, s.rgb, s.mask) for s in test_s]
    asym = [nm for nm in names if library.symmetry(nm) == "none"]
    return train, test, dict(meta, test_distances_m=list(test_distances)), asym


def _parser():
    p = argparse.ArgumentParser(prog="sos eval far", description=__doc__.split("\n\n")[0])
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--train", help="folder of objN__DEG.png training images")
    src.add_argument("--library", action="store_true",
                     help="train and test on renders of the simulator's object library")
    p.add_argument("--train-step", type=float, default=20.0, help="train on poses that are multiples of this (deg)")
    p.add_argument("--test", help="folder of test images (classified as they are)")
    p.add_argument("--test-distances", default="4.5,6,7.5", help="--library: test distances, m")
    p.add_argument("--objects", default=None, help="object numbers, e.g. 1-50")
    p.add_argument("--json", required=True, help="result file")
    p.add_argument("--confusion-png", default=None, help="default: next to the JSON")
    p.add_argument("--ep-threshold", type=float, default=0.45)
    p.add_argument("--views", type=int, default=8, help="fuse up to this many views")
    p.add_argument("--descriptor", default=F.DEFAULT_DESCRIPTOR, choices=sorted(F.DESCRIPTORS))
    p.add_argument("--no-paper", action="store_true", help="skip the papers' variant")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--jobs", type=int, default=1, help="--library: objects rendered in parallel local processes")
    add_camera_argument(p)   # --library: the simulated Kinect of the renders
    return p


def main(argv: list[str]) -> int:
    args = _parser().parse_args(argv)
    out = Path(args.json)
    conf = Path(args.confusion_png) if args.confusion_png else out.with_name(out.stem + "_confusion.png")
    cfg = TrainConfig.from_yaml(descriptor=args.descriptor, seed=args.seed)
    if args.descriptor == "hu_rgb82":
        cfg.pca_dim = 7
    try:
        if args.library:
            from .train import LIBRARY_CONFIG
            train, test, prov, asym = library_data(args.train_step,
                                                   [float(d) for d in args.test_distances.split(",")],
                                                   jobs=args.jobs, realistic=camera_choice(args.camera))
            for k, v in LIBRARY_CONFIG.items():
                setattr(cfg, k, v)
        else:
            if not args.test:
                raise ValueError("--test DIR is needed with --train")
            train, test, prov = folder_data(args.train, args.test, args.train_step, parse_range(args.objects))
            asym = None
        res = evaluate(train, test, args.ep_threshold, args.views, not args.no_paper, cfg, conf, prov, asym)
    except (FileNotFoundError, ValueError, RuntimeError, F.FeatureError) as e:
        print(f"sos eval far: {e}", file=sys.stderr)
        return 1
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2) + "\n")
    keys = ["top1", "top3", "auc_mean", "recall_at_ep", "pruned_at_ep", "pose_error_median_deg",
            "baseline_top1", "paper_top1", "paper_features_augmented_top1"]
    for k in keys:
        if k in res:
            v = res[k]
            print(f"{k:32s} {v:.4f}" if isinstance(v, float) else f"{k:32s} {v}")
    print(f"{'fused (views: top1)':32s} " + ", ".join(f"{k}: {v:.4f}" for k, v in res["fused"].items()))
    print(f"rejected {res['n_rejected']} of {res['n_test_images']}; wrote {out} and {conf}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
