"""The enrolled object's near clouds, the near model retrained with them, and its VOP.

Each near view (camera within ``near_range`` of the object) becomes a PCD as the near
training set holds them (``near.views``: the Kinect frame cropped around the object with the
floor around it, optical frame, camera pose in odom in VIEWPOINT). Every ``holdout``-th view
is kept out of training for the VOP. The near model is retrained with ``./sos train near``'s
code path (``near.train.train`` -> ``sos_near_train``) on the built-in objects' rendered
training set plus every enrolled object's clouds; the VOP is the recognition rate of the
held-out views by angle and distance (``vop.vop.vop_from_trials``, recognized by
``vop.backends.NearToolRecognizer``, i.e. ``sos_near_bench`` with the new model).
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from sos_py.near.pcd import write_pcd


def crop_cloud(view, margin: float = 0.6, min_px: int = 24):
    """(xyz, rgb, T_odom_optical) of the view's box grown by ``margin`` (``near.views.crop_frame``)."""
    from sos_py.sim.sensor import organized_cloud
    f = view.frame
    rows, cols = np.nonzero(view.mask)
    r0, r1, c0, c1 = rows.min(), rows.max(), cols.min(), cols.max()
    gr, gc = max(int((r1 - r0) * margin), min_px), max(int((c1 - c0) * margin), min_px)
    H, W = view.mask.shape
    r0, r1, c0, c1 = max(0, r0 - gr), min(H, r1 + gr + 1), max(0, c0 - gc), min(W, c1 + gc + 1)
    xyz = organized_cloud(f.depth, f.camera)[r0:r1, c0:c1].reshape(-1, 3)
    rgb = f.rgb[r0:r1, c0:c1].reshape(-1, 3)
    return xyz, rgb, f.T_odom_optical


def split_views(views, near_range: float = 2.0, holdout: int = 4):
    """(training views, held-out views) among the near ones: every ``holdout``-th is held out."""
    near = [v for v in views if v.distance_m <= near_range]
    held = near[holdout - 1::holdout] if holdout > 1 else []
    ids = {id(v) for v in held}
    return [v for v in near if id(v) not in ids], held


def write_clouds(folder: Path, views) -> int:
    shutil.rmtree(folder, ignore_errors=True)
    for v in views:
        xyz, rgb, T = crop_cloud(v)
        write_pcd(folder / f"view_{v.index:04d}_d{v.distance_m:.2f}_a{v.azimuth_deg:05.1f}.pcd", xyz, rgb, T)
    return len(views)


def training_folder(root: Path, builtin_data: Path, builtin_classes, enrolled: dict[str, Path]) -> Path:
    """A labelled PCD folder of links: the built-in classes' rendered views and the enrolled
    objects' clouds (``sos_near_train --data``)."""
    shutil.rmtree(root, ignore_errors=True)
    root.mkdir(parents=True)
    for c in builtin_classes:
        if c not in enrolled and (builtin_data / c).is_dir():
            (root / c).symlink_to((builtin_data / c).resolve(), target_is_directory=True)
    for c, d in enrolled.items():
        (root / c).symlink_to(Path(d).resolve(), target_is_directory=True)
    return root


def builtin_training_set(classes, n_views: int, seed: int = 1, jobs: int = 1) -> Path:
    """The built-in objects' near training views, rendered once as ``./sos train near`` does
    (``out/near/data/train_<views>_s<seed>``; views already there are kept)."""
    from sos_py.near.train import out_dir, render_training_set
    root = out_dir() / "data" / f"train_{n_views}_s{seed}"
    return render_training_set(root, list(classes), n_views, seed, jobs=jobs)


def svm_parameters(model: Path) -> tuple[float, float] | None:
    """(C, gamma) a trained near model chose by cross-validation (its classifier.yaml)."""
    import re
    try:
        text = (model / "classifier.yaml").read_text()
    except OSError:
        return None
    c = re.search(r"^C:\s*([0-9.eE+-]+)", text, re.M)
    g = re.search(r"^gamma:\s*([0-9.eE+-]+)", text, re.M)
    return (float(c.group(1)), float(g.group(1))) if c and g else None


def train_near(data: Path, model: Path, seed: int = 1, svm: tuple[float, float] | None = None,
               threads: int = 1) -> dict:
    """``./sos train near``'s training on ``data``; with ``svm`` = (C, gamma) the SVMs skip the
    cross-validated grid search (the built-in model's choice; Platt is still fitted by CV)."""
    from sos_py.near.train import train
    extra = ["--threads", str(int(threads))]
    if svm:
        extra += ["--C", repr(svm[0]), "--gamma", repr(svm[1])]
    return train(data, model, seed=seed, extra=extra)


def build_vop(name: str, model: Path, held, gaps, work: Path, angle_bin_deg: float = 30.0):
    """VOP of ``name`` from the held-out views (partial when the capture missed angles)."""
    from sos_py.vop.backends import NearToolRecognizer
    from sos_py.vop.vop import vop_from_trials
    if not held:
        raise ValueError("no held-out near view for the VOP (capture more frames within 2 m)")
    correct = NearToolRecognizer(name, str(model), work).batch([crop_cloud(v) for v in held])
    edges = np.arange(0.75, 1.76, 0.25)
    vop = vop_from_trials(name, [v.azimuth_deg for v in held], [v.distance_m for v in held], correct,
                          angle_bin_deg, edges, smooth=0.5,
                          provenance={"kind": "enrolled", "views": len(held), "partial": bool(gaps),
                                      "missing_deg": [list(g) for g in gaps],
                                      "recognizer": f"sos_near_bench --model {model.name}"})
    return vop, float(np.mean(correct))
