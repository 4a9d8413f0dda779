"""``./sos bench vop``: recognition from the VOP-chosen viewpoint vs a random one (000 Fig. 9).

Per trial: an object of a class lies at a random yaw; the far guess is simulated as an EP and
a yaw estimate with error (001 sec. IV: 3-10 deg). ``plan_viewpoints`` picks the best
viewpoint from the class VOP. Scored against the same from a uniformly random bearing at the
same distance: one view from the viewpoint (like 000 Fig. 9), and the ``rb_frames`` frames
along its approach trajectory (001 III-E recognises over the approach, the near recognizer
registering the frames by ICP; the baseline is the same approach turned to a random bearing).
Both are reported; neither is picked as "the" figure. Views and recognizer randomness are drawn from a seed different from training's, so
the VOP is scored on views it has not seen.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..common.config import add_params_argument
from ..common.executor import Task, add_arguments, check_arguments, run_tasks
from . import backends
from .cvop import Blob, GridSpec, OccupancyGrid, QueryBelief
from .viewpoints import ViewpointParams, frame_indices, plan_viewpoints
from .train import recognize_all
from .vop import Vop, VopError, load_vops


MODES = ("viewpoint", "approach")


def yaw_belief(yaw_est_deg: float, sigma_deg: float, bin_deg: float = 10.0):
    """(bins, weights): a wrapped Gaussian around the estimate, what a far guess with that
    pose error would report (sos_msgs/QueryBelief.yaw_bins_deg / yaw_belief)."""
    bins = np.arange(0.0, 360.0, bin_deg)
    d = (bins - yaw_est_deg + 180.0) % 360.0 - 180.0
    w = np.exp(-0.5 * (d / max(sigma_deg, 1e-6)) ** 2)
    return bins, w / w.sum()


def choose_viewpoint(vop: Vop, yaw_est_deg: float, ep: float, params: ViewpointParams,
                     spec: GridSpec, yaw_sigma_deg: float | None = None):
    """The planner's pick for one blob at the origin: highest success, then potential.
    With ``yaw_sigma_deg`` the planner gets the yaw belief, not only the estimate."""
    q = QueryBelief(vop.object_class, ep, yaw_est_deg)
    if yaw_sigma_deg:
        q.yaw_bins_deg, q.yaw_belief = yaw_belief(yaw_est_deg, yaw_sigma_deg)
    blob = Blob(0, 0.0, 0.0, [q])
    vps, _ = plan_viewpoints([blob], {vop.object_class: vop}, OccupancyGrid.all_free(spec), None, params)
    if not vps:
        return None
    return max(vps, key=lambda v: (v.success_probability, v.potential))


def bench_class(vop: Vop, render, recognize, trials: int, yaw_err_deg: float, seed: int,
                params: ViewpointParams, give_belief: bool = False) -> dict:
    rng = np.random.default_rng(seed)
    half = vop.r_max + 0.5
    spec = GridSpec(0.05, int(2 * half / 0.05), int(2 * half / 0.05), -half, -half)
    views, keys = [], []  # keys: (mode, 0 = VOP / 1 = random)
    n = 0
    dists = {m: [] for m in MODES}
    t_plan = 0.0
    for _ in range(trials):
        yaw = rng.uniform(0.0, 360.0)
        yaw_est = yaw + rng.normal(0.0, yaw_err_deg)
        t0 = time.perf_counter()
        vp = choose_viewpoint(vop, yaw_est, 0.9, params, spec, yaw_err_deg if give_belief else None)
        t_plan += time.perf_counter() - t0
        if vp is None:
            continue
        n += 1
        # frames along the approach, as (object-frame bearing, distance)
        idx = frame_indices(len(vp.approach), params.rb_frames)
        frames = [(math.degrees(math.atan2(vp.approach[i][1], vp.approach[i][0])) - yaw,
                   math.hypot(vp.approach[i][0], vp.approach[i][1])) for i in idx]
        turn = rng.uniform(0.0, 360.0) - frames[0][0]  # the same approach from a random bearing
        rnd = [(a + turn, d) for a, d in frames]
        views += [render(*frames[0], rng), render(*rnd[0], rng)]
        keys += [("viewpoint", 0), ("viewpoint", 1)]
        views += [[render(a, d, rng) for a, d in frames], [render(a, d, rng) for a, d in rnd]]
        keys += [("approach", 0), ("approach", 1)]
        dists["viewpoint"].append(frames[0][1])
        dists["approach"].append(frames[-1][1])
    hits = {m: [0, 0] for m in MODES}
    for (mode, k), ok in zip(keys, recognize_all(recognize, views)):
        hits[mode][k] += ok
    if n == 0:
        raise VopError(f"{vop.object_class}: the planner found no viewpoint in {trials} trials")
    out = {"trials": n, "plan_ms": 1000.0 * t_plan / trials}
    for where in MODES:
        hv, hr = hits[where]
        out[where] = {"vop_accuracy": hv / n, "random_accuracy": hr / n,
                      "gain_points": 100.0 * (hv - hr) / n, "mean_distance_m": float(np.mean(dists[where]))}
    return out


def _overall(per_class: dict, where: str) -> dict:
    n = sum(r["trials"] for r in per_class.values())
    ov = sum(r[where]["vop_accuracy"] * r["trials"] for r in per_class.values()) / n
    orr = sum(r[where]["random_accuracy"] * r["trials"] for r in per_class.values()) / n
    return {"trials": n, "vop_accuracy": ov, "random_accuracy": orr, "gain_points": 100 * (ov - orr),
            "target_met": bool(ov >= 0.90 and 100 * (ov - orr) >= 9.0)}


def _line(name: str, r: dict, extra: str = "") -> str:
    return (f"  {name:<16} VOP {100 * r['vop_accuracy']:5.1f}%  random {100 * r['random_accuracy']:5.1f}%"
            f"  gain {r['gain_points']:+5.1f} pts{extra}")


def bench_task(vop: dict, backend: str, seed: int, trials: int, yaw_err: float, give_belief: bool,
               viewpoints: dict | None) -> dict:
    """One class's bench (a task of common.executor: its own process)."""
    from .config import viewpoint_params

    v = Vop.from_dict(vop)
    make, _, _ = backends.get(backend)
    render, recognize, _ = make(v.object_class, seed)
    return bench_class(v, render, recognize, trials, yaw_err, seed, viewpoint_params(viewpoints), give_belief)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="sos bench vop", description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=None, help="write the figures to this JSON file")
    ap.add_argument("--backend", choices=backends.BACKENDS, default="near",
                    help="near: simulator + near recognizer (the target figure); sim-count, synthetic: "
                         "stand-in recognizers (see backends.py)")
    ap.add_argument("--vops", default=None, help="VOP folder (default: the backend's training output)")
    ap.add_argument("--classes", default=None, help="comma-separated classes (default: all VOPs)")
    ap.add_argument("--trials", type=int, default=100, help="trials per class")
    ap.add_argument("--yaw-err", type=float, default=6.0, help="far pose error (sigma, deg)")
    ap.add_argument("--yaw-belief", action="store_true",
                    help="give the planner a Gaussian yaw belief of sigma --yaw-err (the CVOP averages "
                         "over it), not only the estimate")
    ap.add_argument("--seed", type=int, default=1000, help="differs from training's on purpose")
    add_arguments(ap, jobs=1)
    add_params_argument(ap)
    a = ap.parse_args(argv)
    from ..common.config import ConfigError, load_params, workspace_root
    from .config import viewpoint_params
    from .train import check_backend

    try:
        if check_arguments(a):
            raise VopError(check_arguments(a))
        over = load_params(a.params, ("vop",), lambda s: print(s, file=sys.stderr)) if a.params else {}
        vp_over = (over.get("vop") or {}).get("viewpoints")
        root = workspace_root()
        _, _, default_dir = backends.get(a.backend)
        vdir = Path(a.vops) if a.vops else root / default_dir
        vops = load_vops(vdir, a.classes.split(",") if a.classes else None)
        if not vops:
            raise VopError(f"no VOP files in {vdir}; run ./sos train vop first")
        check_backend(a.backend, sorted(vops))
        viewpoint_params(vp_over)
        tasks = [Task(cls, "sos_py.vop.bench:bench_task",
                      {"vop": vop.to_dict(), "backend": a.backend, "seed": a.seed + k, "trials": a.trials,
                       "yaw_err": a.yaw_err, "give_belief": a.yaw_belief, "viewpoints": vp_over})
                 for k, (cls, vop) in enumerate(sorted(vops.items()))]
        res = run_tasks(tasks, a.jobs, a.scheduler, desc="VOP bench", unit="class", describe=lambda t, r: (
            f"{t.key}: ERROR {r['error']}" if "error" in r else f"{t.key}: done ({r['trials']} trials)"))
        failed = {k: r["error"] for k, r in res.items() if "error" in r}
        if failed:
            raise VopError(f"{len(failed)} class(es) failed: " + "; ".join(f"{k}: {e}" for k, e in failed.items()))
        per_class = {cls: res[cls] for cls in sorted(res)}
        overall = {}
        for where, title in (("viewpoint", "one view from the viewpoint (like 000 Fig. 9)"),
                             ("approach", "frames along the approach (001 III-E)")):
            print(f"{title}:")
            for cls, r in per_class.items():
                print(_line(cls, r[where], f"  at {r[where]['mean_distance_m']:.2f} m  (n={r['trials']}, "
                                           f"plan {r['plan_ms']:.0f} ms)"))
            overall[where] = _overall(per_class, where)
            print(_line("overall", overall[where], "  target (>=90%, >=+9 pts): "
                        + ("met" if overall[where]["target_met"] else "NOT met")))
        if a.backend != "near":
            print(f"note: backend '{a.backend}' uses a stand-in recognizer: not the target figure")
        if a.json:
            out = {"bench": "vop", "backend": a.backend, "date": _dt.datetime.now(_dt.timezone.utc).isoformat(
                timespec="seconds"), "vop_dir": str(vdir), "trials_per_class": a.trials,
                "yaw_err_deg": a.yaw_err, "yaw_belief": a.yaw_belief, "seed": a.seed, "per_class": per_class, "overall": overall,
                "vop_provenance": {c: v.provenance for c, v in vops.items()}}
            Path(a.json).parent.mkdir(parents=True, exist_ok=True)
            Path(a.json).write_text(json.dumps(out, indent=1) + "\n")
            print(f"wrote {a.json}")
    except (VopError, ConfigError, RuntimeError, OSError) as e:
        print(f"sos bench vop: {e}", file=sys.stderr)
        return 1
    return 0
