"""``./sos enroll NAME --bag CAPTURE.bag [--replace]``: teach the robot a new object.

From a capture (``./sos sim capture`` or ``enroll.launch`` on the robot: the Kinect driven or
carried around the object on the floor, then a pass from farther away) it segments the object
in every frame, then builds, each reported with its views, angles and distances:

* the far entry: one GMM in the far model's PCA space from the views and synthetic far views;
* the near model: ``sos_near_train`` on the built-in objects' views plus the object's clouds;
* the VOP: the new near model's recognition of held-out views by angle and distance, marked
  partial with the angles the capture missed.

Everything is built in a staging folder and moved into the catalogue only when every step
succeeded: a bad capture (no depth, the object never centred) changes nothing.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from sos_py.catalogue import Catalogue, CatalogueError, CatalogueObject


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="./sos enroll", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("name", help="the new object's name (a-z, 0-9, _)")
    ap.add_argument("--bag", required=True, type=Path, help="the capture bag")
    ap.add_argument("--replace", action="store_true", help="enroll again under a name the catalogue has")
    ap.add_argument("--catalogue", type=Path, default=None,
                    help="enrolled-objects folder (default $SOS_CATALOGUE or out/objects)")
    ap.add_argument("--group", default=None, help="look-alike group (default: the group of the built-in "
                    "object the far model confuses it with most, else its own)")
    ap.add_argument("--near-views", type=int, default=48, help="rendered near views per built-in object")
    ap.add_argument("--near-classes", default=None, help="comma-separated built-in classes the near model "
                    "keeps (default all)")
    ap.add_argument("--svm-search", action="store_true", help="choose the near SVMs' C and gamma by "
                    "cross-validation (default: those of the built-in near model, faster)")
    ap.add_argument("--threads", type=int, default=2, help="threads of the near feature extraction")
    ap.add_argument("--every", type=int, default=1, help="use every N-th frame of the bag")
    ap.add_argument("--jobs", type=int, default=1, help="processes for rendering built-in views")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", type=Path, default=None, help="write the report here")
    return ap


def _size(points: list[np.ndarray]) -> tuple[float, float, float]:
    """Bounding box of the object's returns: footprint along its principal axes, height."""
    p = np.concatenate(points)
    xy = p[:, :2] - np.median(p[:, :2], axis=0)
    _, vec = np.linalg.eigh(np.cov(xy.T))
    q = xy @ vec
    ext = np.percentile(q, 98, axis=0) - np.percentile(q, 2, axis=0)
    h = float(np.percentile(p[:, 2], 99))
    return (round(float(min(ext)), 3), round(float(max(ext)), 3), round(h, 3))


def _look_alike_group(cat: Catalogue, model, name: str, X_self) -> str | None:
    post = model.posterior(model.log_likelihood(X_self)).mean(axis=0)
    order = [i for i in np.argsort(-post) if model.objects[i] != name]
    best = model.objects[order[0]]
    return cat.get(best).group if best in cat and post[order[0]] > 0.15 else None


def _far_base(cat: Catalogue, name: str):
    from sos_py.far.model import load
    from sos_py.mission.models import far_model_path
    path = cat.models_dir() / "far.npz"
    if not path.is_file():
        path = far_model_path(None) if cat.far_model() is None else cat.far_model()
    return load(path), path


def _print_model(title: str, rep: dict) -> None:
    print(f"  {title:<5} " + ", ".join(f"{k} {v}" for k, v in rep.items()))


class _Clock:
    """Wall seconds per stage, for the report."""

    def __init__(self):
        self.t0 = self.last = time.monotonic()
        self.stages: dict[str, float] = {}

    def lap(self, name: str) -> None:
        now = time.monotonic()
        self.stages[name] = round(now - self.last, 1)
        self.last = now


def _near_model(args, cat: Catalogue, stage: Path, train) -> dict:
    """The object's clouds written and the near model retrained with every other class."""
    from sos_py.mission.nearport import default_model

    from .near_entry import builtin_training_set, svm_parameters, train_near, training_folder, write_clouds
    write_clouds(stage / args.name / "near", train)
    builtin = [c for c in (args.near_classes.split(",") if args.near_classes else
                           [n for n in cat.names() if cat.get(n).source == "builtin"]) if c != args.name]
    data = builtin_training_set(builtin, args.near_views, args.seed, args.jobs)
    enrolled = {n: cat.object_dir(n) / "near" for n in cat.enrolled() if n != args.name}
    enrolled[args.name] = stage / args.name / "near"
    folder = training_folder(stage / "near_data", data, builtin, enrolled)
    svm = None if args.svm_search else svm_parameters(default_model())
    return train_near(folder, stage / "near", args.seed, svm, args.threads)


def _entry(args, cat, far, views, frames, summary, centre, gaps) -> CatalogueObject:
    own = far.train_vectors[far.train_object == len(far.objects) - 1]
    group = args.group or _look_alike_group(cat, far, args.name, own) or f"enrolled_{args.name}"
    return CatalogueObject(
        name=args.name, size=_size([v.points for v in views]), symmetry="none", group=group,
        source="enrolled", sim_class=_sim_class(summary, centre),
        models={"far": "_models/far.npz", "near": "_models/near", "vop": f"{args.name}/vop.json",
                "vop_partial": bool(gaps)},
        provenance={"bag": str(args.bag), "frames": len(frames), "views": len(views),
                    "command": "./sos enroll " + " ".join(sys.argv[1:]),
                    "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})


def enroll(args) -> dict:
    """Read, segment, build the three models in a staging folder, commit; the report."""
    from sos_py.common.executor import progress

    from .bag import read_capture
    from .far_entry import enroll_far
    from .near_entry import build_vop, split_views
    from .segment import angle_gaps, segment_capture

    clock = _Clock()
    cat = Catalogue(enrolled_root=args.catalogue)
    cat.check_new(args.name, args.replace)
    frames, summary = read_capture(args.bag, args.every)
    clock.lap("read")
    views, centre = segment_capture(frames, progress=progress)
    clock.lap("segment")
    train, held = split_views(views)
    gaps = angle_gaps([v.azimuth_deg for v in views if v.distance_m <= 2.0])
    stage = cat.root / f"_staging_{args.name}"
    shutil.rmtree(stage, ignore_errors=True)
    try:
        base, base_path = _far_base(cat, args.name)
        far, far_rep = enroll_far(base, args.name, views, {"bag": str(args.bag), "base": base_path.name},
                                  seed=args.seed)
        far.save(stage / "far.npz")
        clock.lap("far")
        near_sum = _near_model(args, cat, stage, train)
        clock.lap("near")
        vop, held_acc = build_vop(args.name, stage / "near", held, gaps, stage / "vop_work")
        vop.save(stage / args.name / "vop.json")
        shutil.rmtree(stage / "vop_work", ignore_errors=True)
        clock.lap("vop")
        obj = _entry(args, cat, far, views, frames, summary, centre, gaps)
        _commit(cat, stage, obj, args.replace)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return {"name": args.name, "frames": len(frames), "views": len(views),
            "centre": [round(float(c), 3) for c in centre], "size_m": list(obj.size), "group": obj.group,
            "sim_class": obj.sim_class, "missing_deg": gaps,
            "far": {k: v for k, v in far_rep.items() if k != "azimuths"} | {"angles": _angles(far_rep["azimuths"])},
            "near": {"views": len(train), "held_out": len(held), "classes": len(near_sum["classes"]),
                     "cv_accuracy": round(near_sum["cv_accuracy"], 3),
                     "distances_m": _span([v.distance_m for v in train]),
                     "angles": _angles([v.azimuth_deg for v in train])},
            "vop": {"views": len(held), "held_out_accuracy": round(held_acc, 3), "partial": bool(gaps),
                    "angle_bin_deg": vop.angle_bin_deg, "distances_m": _span([v.distance_m for v in held])},
            "wall_s": round(time.monotonic() - clock.t0, 1), "stage_s": clock.stages}


def _span(vals) -> str:
    return f"{min(vals):.2f}-{max(vals):.2f}" if vals else "none"


def _angles(az) -> str:
    from .segment import angle_gaps
    gaps = angle_gaps(az)
    return "all around" if not gaps else "missing " + ", ".join(f"{a:.0f}-{b:.0f} deg" for a, b in gaps)


def _sim_class(summary: dict, centre) -> str | None:
    objs = summary.get("sim_objects") or []
    if not objs:
        return None
    d = [np.hypot(x - centre[0], y - centre[1]) for _, x, y in objs]
    return objs[int(np.argmin(d))][0] if min(d) < 0.3 else None


def _commit(cat: Catalogue, stage: Path, obj: CatalogueObject, replace: bool) -> None:
    """Move the staged models into the catalogue; the object's entry is written last."""
    models = cat.models_dir()
    models.mkdir(parents=True, exist_ok=True)
    dest = cat.object_dir(obj.name)
    shutil.rmtree(dest, ignore_errors=True)
    shutil.move(str(stage / obj.name), str(dest))
    shutil.rmtree(models / "near", ignore_errors=True)
    shutil.move(str(stage / "near"), str(models / "near"))
    (stage / "far.npz").replace(models / "far.npz")
    cat.add(obj, replace=True)


def main(argv: list[str]) -> int:
    from sos_py.far.model import ModelError
    from sos_py.near.tools import ToolError
    from sos_py.vop.vop import VopError

    from .bag import CaptureError
    args = _parser().parse_args(argv)
    try:
        rep = enroll(args)
    except (CatalogueError, CaptureError, ModelError, ToolError, VopError, ValueError, RuntimeError) as e:
        print(f"sos enroll: {e}; the catalogue is unchanged", file=sys.stderr)
        return 1
    print(f"enrolled '{rep['name']}' from {rep['frames']} frames ({rep['views']} with the object) in "
          f"{rep['wall_s']:.0f} s: size {' x '.join(f'{v * 100:.1f}' for v in rep['size_m'])} cm, group {rep['group']}")
    print("  time  " + ", ".join(f"{k} {v:.0f} s" for k, v in rep["stage_s"].items()))
    _print_model("far", rep["far"])
    _print_model("near", rep["near"])
    _print_model("vop", rep["vop"])
    for a, b in rep["missing_deg"]:
        print(f"warning: no views from {a:.0f}-{b:.0f} deg: walk around the back; the VOP is partial",
              file=sys.stderr)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rep, indent=1) + "\n")
    return 0
