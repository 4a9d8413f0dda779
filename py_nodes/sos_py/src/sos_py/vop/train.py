"""``./sos train vop``: build VOPs empirically (000 sec. 3.5.2).

For every angle bin x distance ring around an object, render simulated views with the Kinect
noise model and run the near recognizer on them; P(correct) per cell is the VOP. Rings are
added outwards from 0.75 m until every angle of a ring is below 25 %.

The loop only needs two callables, so the same code runs with the real simulator and
recognizer and with the stand-ins of ``backends.py``::

    render(angle_deg, dist_m, rng) -> view      # a point cloud, or whatever recognize takes
    recognize(view) -> bool                     # was the object recognised as its own class?
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import __version__
from ..common.executor import ExecutorError, Task, add_arguments, check_arguments, run_tasks
from ..common.params import Param
from . import backends
from .vop import Vop, VopError, ring_best, vop_from_trials

Render = Callable[[float, float, np.random.Generator], Any]
Recognize = Callable[[Any], bool]


def recognize_all(recognize: Recognize, views: list) -> list[bool]:
    """``recognize`` on every view; in one call when it offers ``batch`` (an external tool)."""
    if hasattr(recognize, "batch"):
        return [bool(x) for x in recognize.batch(views)]
    return [bool(recognize(v)) for v in views]


# ./sos train vop's defaults (config/vop.yaml's vop/train is made from this list)
TRAIN_SPEC = [
    Param("angle_bin_deg", 10.0, "angle bin of the polar histogram (10-15)", 1.0, 90.0, unit="deg"),
    Param("r_min", 0.75, "inner radius: closer, the object leaves the Kinect image", 0.0, None, unit="m"),
    Param("r_step", 0.25, "ring width", 0.01, None, unit="m"),
    Param("r_limit", 4.0, "farthest ring tried", 0.0, None, unit="m"),
    Param("floor", 0.25, "outer radius: first ring whose best angle is below this", 0.0, 1.0),
    Param("trials_per_cell", 8, "simulated views per angle x distance cell", 1, None),
    Param("smooth", 0.5, "weight of the 8 neighbouring cells' trials in a cell's estimate", 0.0, None),
]
_TRAIN = {p.name: p.default for p in TRAIN_SPEC}


def build_vop(object_class: str, render: Render, recognize: Recognize, *, angle_bin_deg: float = 10.0,
              r_min: float = 0.75, r_step: float = 0.25, r_limit: float = 4.0,
              trials_per_cell: int = 8, floor: float = 0.25, smooth: float = 0.5, seed: int = 0,
              provenance: dict | None = None, progress: Callable[[str], None] | None = None) -> Vop:
    """Run ``recognize(render(angle, dist))`` on the angle x distance grid and return the VOP.

    Views are drawn uniformly inside each cell (bearing and distance), so the VOP is the cell's
    average. Rings stop after the first one whose best angle (3-bin average) is below ``floor``.
    """
    if trials_per_cell < 1:
        raise VopError("trials_per_cell must be >= 1")
    rng = np.random.default_rng(seed)
    n_ang = int(round(360.0 / angle_bin_deg))
    angles, dists, correct = [], [], []
    edges = [r_min]
    t0 = time.time()
    while edges[-1] < r_limit - 1e-9:
        lo, hi = edges[-1], edges[-1] + r_step
        ring_hits = np.zeros(n_ang)
        cells, views = [], []
        for i in range(n_ang):
            for _ in range(trials_per_cell):
                a = (i + rng.random()) * angle_bin_deg
                d = lo + rng.random() * (hi - lo)
                cells.append((i, a, d))
                views.append(render(a, d, rng))
        for (i, a, d), ok in zip(cells, recognize_all(recognize, views)):
            angles.append(a)
            dists.append(d)
            correct.append(ok)
            ring_hits[i] += ok
        edges.append(hi)
        best = float(ring_best(ring_hits[:, None] / trials_per_cell)[0])
        if progress:
            progress(f"{object_class}: ring {lo:.2f}-{hi:.2f} m best {best:.2f} mean "
                     f"{ring_hits.mean() / trials_per_cell:.2f} ({time.time() - t0:.0f} s)")
        if best < floor:
            break
    prov = {"trials_per_cell": trials_per_cell, "seed": seed, "r_step": r_step,
            "sos_version": __version__}
    prov.update(provenance or {})
    return vop_from_trials(object_class, angles, dists, correct, angle_bin_deg, edges, floor,
                           smooth=smooth, provenance=prov)


def write_index(folder: Path) -> Path:
    """``_index.json``: radius, mean P and best angles of every VOP in ``folder``."""
    from .vop import load_vops

    index = {c: {"file": f"{c}.json", "r_max": v.r_max, "mean_p": round(float(v.p.mean()), 4),
                 "best_angles_deg": v.best_angles_deg(2).tolist(),
                 "backend": v.provenance.get("backend"), "created": v.provenance.get("created")}
             for c, v in sorted(load_vops(folder).items())}
    path = Path(folder) / "_index.json"
    path.write_text(json.dumps(index, indent=1) + "\n")
    return path


def check_backend(backend: str, classes: list[str]) -> None:
    """Unknown classes, a missing near model or tool: VopError before any work is sent out."""
    make, known, _ = backends.get(backend)
    unknown = [c for c in classes if c not in known()]
    if unknown or not classes:
        raise VopError(f"unknown class(es) {', '.join(unknown) or '(none given)'}; the {backend} backend "
                       f"knows {', '.join(known())}")
    if backend == "near":
        from ..near.tools import tool_path
        tool_path("sos_near_bench")
        make(classes[0], 0)


def train_class(cls: str, backend: str, seed: int, build: dict, command: str) -> dict:
    """One class's VOP (a task of common.executor: its own process); the VOP as a dict."""
    make, _, _ = backends.get(backend)
    render, recognize, prov = make(cls, seed)
    prov["command"] = command
    prov["date"] = _dt.date.today().isoformat()
    t0 = time.time()
    v = build_vop(cls, render, recognize, seed=seed, provenance=prov, **build)
    return {"vop": v.to_dict(), "seconds": round(time.time() - t0, 1)}


def _parser(cfg: dict) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="sos train vop", description=__doc__.splitlines()[0])
    ap.add_argument("--classes", default=None,
                    help="comma-separated object classes (default: all the backend knows)")
    ap.add_argument("--backend", choices=backends.BACKENDS, default="near",
                    help="near: simulator + near recognizer (the real VOP); sim-count: simulator views + "
                         "point-count recognizer; synthetic: ray-cast shapes + point-count recognizer")
    ap.add_argument("--out", default=None,
                    help="output folder (default: py_nodes/sos_py/models/vop for near, else out/vop_<backend>)")
    ap.add_argument("--angle-bin", type=float, default=float(cfg.get("angle_bin_deg", _TRAIN["angle_bin_deg"])),
                    help="angle bin, degrees (10-15)")
    ap.add_argument("--r-min", type=float, default=float(cfg.get("r_min", _TRAIN["r_min"])), help="inner radius, m")
    ap.add_argument("--r-step", type=float, default=float(cfg.get("r_step", _TRAIN["r_step"])), help="ring width, m")
    ap.add_argument("--r-limit", type=float, default=float(cfg.get("r_limit", _TRAIN["r_limit"])),
                    help="largest distance tried, m")
    ap.add_argument("--floor", type=float, default=float(cfg.get("floor", _TRAIN["floor"])),
                    help="outer radius: where every angle falls below this")
    ap.add_argument("--trials", type=int, default=int(cfg.get("trials_per_cell", _TRAIN["trials_per_cell"])), help="views per cell")
    ap.add_argument("--smooth", type=float, default=float(cfg.get("smooth", _TRAIN["smooth"])),
                    help="weight of the 8 neighbouring cells' trials (0 = none)")
    ap.add_argument("--seed", type=int, default=0, help="class k of the list gets seed + k")
    ap.add_argument("--png", action="store_true", help="also draw each VOP as <class>.png")
    add_arguments(ap, jobs=1)
    return ap


def main(argv: list[str]) -> int:
    from ..common.config import workspace_root
    from .config import vop_yaml

    try:
        cfg = dict(vop_yaml().get("train", {}))
    except VopError as e:
        print(f"sos train vop: {e}", file=sys.stderr)
        return 1
    a = _parser(cfg).parse_args(argv)
    try:
        if check_arguments(a):
            raise VopError(check_arguments(a))
        if a.trials < 1:
            raise VopError("trials_per_cell must be >= 1")
        root = workspace_root()
        backend, default_classes, default_out = backends.get(a.backend)
        classes = a.classes.split(",") if a.classes else default_classes()
        out = Path(a.out) if a.out else root / default_out
        check_backend(a.backend, classes)
    except (VopError, RuntimeError, OSError, ValueError) as e:
        print(f"sos train vop: {e}", file=sys.stderr)
        return 1
    build = {"angle_bin_deg": a.angle_bin, "r_min": a.r_min, "r_step": a.r_step, "r_limit": a.r_limit,
             "trials_per_cell": a.trials, "floor": a.floor, "smooth": a.smooth}
    tasks = [Task(cls, "sos_py.vop.train:train_class",
                  {"cls": cls, "backend": a.backend, "seed": a.seed + k, "build": build,
                   "command": "sos train vop " + " ".join(argv)}) for k, cls in enumerate(classes)]

    def on_result(task, res):
        if "error" in res:
            return
        v = Vop.from_dict(res["vop"], task.key)
        v.save(out / f"{task.key}.json")
        if a.png:
            v.plot(out / f"{task.key}.png")
        write_index(out)  # after every class, so a failed later class keeps the earlier ones

    def line(task, res):
        if "error" in res:
            return f"{task.key}: ERROR {res['error']}"
        v = Vop.from_dict(res["vop"], task.key)
        return (f"{task.key}: r {v.r_min:.2f}-{v.r_max:.2f} m, mean P {v.p.mean():.2f}, best angles "
                f"{v.best_angles_deg(2).round(0).tolist()} in {res['seconds']:.0f} s -> {out / (task.key + '.json')}")

    t0 = time.time()
    try:
        res = run_tasks(tasks, a.jobs, a.scheduler, desc="VOP classes", on_result=on_result, describe=line,
                        unit="class")
    except (ExecutorError, VopError, OSError) as e:
        print(f"sos train vop: {e}", file=sys.stderr)
        return 1
    failed = [k for k, r in res.items() if "error" in r]
    print(f"sos train vop: {len(res) - len(failed)} of {len(res)} classes in {time.time() - t0:.0f} s on "
          f"{a.jobs if not a.scheduler else a.scheduler} worker(s)" + (f"; failed: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0
