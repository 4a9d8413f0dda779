"""``./sos bench planner``: planning time and plan quality of the decision-analysis graph.

For seeded random arenas (walls, candidates with 1-4 viewpoints each, grid path lengths):

* CPU time (this thread; the machine may be shared) of the exact planner (anytime past its limits, with its optimality bound) against the
  number of candidates (2-20) and viewpoints per candidate (1-4), and of brute-force tree
  enumeration where it finishes within a node cap;
* the expected utility, expected path length, P(every query found) and expected queries found of
  the plan against the greedy-nearest and greedy-highest-EP orders on the same instances;
* the horizon sweep at 8 candidates x 3 viewpoints.

Targets (issue 9): exact optimum for 8 x 3 in < 100 ms; 20 x 4 in < 1 s with a reported bound.
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from ..common.config import add_params_argument, params_from_args
from .instances import random_instance
from .model import PlanInputError, PlannerConfig, build_problem, load_config
from .paths import GridPathLengths
from .planner import plan_problem
from .solver import Model, TreeTooLarge, brute_force

ARENA_M = 8.0
RES_M = 0.1


def arena_grid(rng: np.random.Generator) -> np.ndarray:
    """An 8 x 8 m room at 0.1 m with two walls, from the bottom and from the top (an S-shaped
    way round them, nothing closed off)."""
    n = int(ARENA_M / RES_M)
    g = np.zeros((n, n), dtype=np.int8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 100
    c1 = int(rng.integers(n // 4, n // 2))
    c2 = int(rng.integers(n // 2 + 5, 3 * n // 4))
    g[: int(0.6 * n), c1] = 100
    g[int(0.4 * n):, c2] = 100
    return g


def _instance(seed: int, n_c: int, n_v: int, cfg: PlannerConfig, grid: bool):
    rng = np.random.default_rng(seed)
    start, cands, vps = random_instance(rng, n_c, n_v, n_queries=2, arena_m=ARENA_M)
    t0 = time.perf_counter()
    lengths = GridPathLengths(arena_grid(rng), RES_M, inflation_radius_m=0.15, snap_radius_m=0.3) if grid else None
    prob = build_problem(start, cands, vps, lengths, cfg)
    return prob, (time.perf_counter() - t0) * 1e3


def _quality(plan) -> dict:
    return dict(utility=plan.expected_utility, expected_length_m=plan.expected_length_m(),
                p_all_found=plan.p_all_found(), expected_found=plan.expected_found())


def run(candidates: list[int], vpcs: list[int], seeds: int, cfg: PlannerConfig, grid: bool,
        bf_cap: int, horizons: list[int]) -> dict:
    cells = []
    brute_gave_up: set[int] = set()      # viewpoints per candidate where brute force gave up
    print("times are CPU ms of the planning thread")
    print(f"{'cand':>4} {'vp/c':>4} {'n_vp':>5} {'exact ms (mean/max)':>20} {'optimal':>8} "
          f"{'gap %':>6} {'brute ms':>9} {'U exact':>8} {'U near':>8} {'U hiEP':>8} "
          f"{'len ex/near/hiEP m':>19} {'P(all) ex/near/hiEP':>20}")
    for n_c in candidates:
        for n_v in vpcs:
            runs = []
            for k in range(seeds):
                seed = 1000 * n_c + 10 * n_v + k
                prob, paths_ms = _instance(seed, n_c, n_v, cfg, grid)
                ex = plan_problem(prob, "exact")
                if ex.status != "plan":
                    continue
                row = dict(seed=seed, n_viewpoints=prob.n, dropped=len(prob.dropped),
                           paths_ms=paths_ms, exact_ms=ex.stats["cpu_ms"],
                           exact_wall_ms=ex.planning_ms, optimal=ex.optimal,
                           bound=ex.utility_bound, expanded=ex.stats.get("expanded"),
                           exact=_quality(ex))
                row["gap"] = (ex.utility_bound - ex.expected_utility) / ex.utility_bound
                for meth in ("nearest", "highest_ep"):
                    row[meth] = _quality(plan_problem(prob, meth))
                row["brute_ms"] = None
                if n_v not in brute_gave_up:     # a bigger tree would not finish either
                    t0 = time.thread_time()
                    try:
                        u, _, nodes = brute_force(Model(prob), max_nodes=bf_cap)
                        row["brute_ms"] = (time.thread_time() - t0) * 1e3
                        row["brute_nodes"] = nodes
                        row["brute_matches"] = abs(u - ex.expected_utility) <= 1e-9 * u
                    except TreeTooLarge:
                        brute_gave_up.add(n_v)
                runs.append(row)
            if not runs:
                continue
            ms = [r["exact_ms"] for r in runs]
            bms = [r["brute_ms"] for r in runs if r["brute_ms"] is not None]
            cell = dict(candidates=n_c, viewpoints_per_candidate=n_v,
                        exact_wall_ms_mean=statistics.mean(r["exact_wall_ms"] for r in runs),
                        n_viewpoints_mean=statistics.mean(r["n_viewpoints"] for r in runs),
                        exact_ms_mean=statistics.mean(ms), exact_ms_max=max(ms),
                        optimal_fraction=sum(r["optimal"] for r in runs) / len(runs),
                        gap_max=max(r["gap"] for r in runs),
                        brute_ms_mean=statistics.mean(bms) if len(bms) == len(runs) else None,
                        brute_matches=all(r.get("brute_matches", True) for r in runs),
                        runs=runs)
            for meth in ("exact", "nearest", "highest_ep"):
                for key in ("utility", "expected_length_m", "p_all_found", "expected_found"):
                    cell[f"{meth}_{key}"] = statistics.mean(r[meth][key] for r in runs)
            cells.append(cell)
            bm = f"{cell['brute_ms_mean']:.0f}" if cell["brute_ms_mean"] is not None else "-"
            print(f"{n_c:>4} {n_v:>4} {cell['n_viewpoints_mean']:>5.1f} "
                  f"{cell['exact_ms_mean']:>10.1f} /{cell['exact_ms_max']:>7.1f} "
                  f"{cell['optimal_fraction']:>8.2f} {100 * cell['gap_max']:>6.1f} {bm:>9} "
                  f"{cell['exact_utility']:>8.4f} {cell['nearest_utility']:>8.4f} "
                  f"{cell['highest_ep_utility']:>8.4f} "
                  f"{cell['exact_expected_length_m']:>6.1f}/{cell['nearest_expected_length_m']:>5.1f}/"
                  f"{cell['highest_ep_expected_length_m']:>5.1f} "
                  f"{cell['exact_p_all_found']:>6.2f}/{cell['nearest_p_all_found']:.2f}/"
                  f"{cell['highest_ep_p_all_found']:.2f}", flush=True)
    sweep = []
    for h in horizons:
        hc = PlannerConfig(**{**cfg.__dict__, "horizon": h})
        ms, opt, gaps = [], 0, []
        for k in range(seeds):
            prob, _ = _instance(7000 + k, 8, 3, hc, grid)
            ex = plan_problem(prob, "exact")
            ms.append(ex.stats["cpu_ms"])
            opt += ex.optimal
            gaps.append((ex.utility_bound - ex.expected_utility) / ex.utility_bound)
        sweep.append(dict(horizon=h, exact_ms_mean=statistics.mean(ms), exact_ms_max=max(ms),
                          optimal_fraction=opt / seeds, gap_max=max(gaps)))
        print(f"horizon {h}: 8 x 3 exact {statistics.mean(ms):.1f} ms mean, {max(ms):.1f} max, "
              f"optimal {opt}/{seeds}, gap max {100 * max(gaps):.1f} %", flush=True)
    return dict(cells=cells, horizon_sweep=sweep)


def targets(res: dict) -> dict:
    out = {}
    for c in res["cells"]:
        if (c["candidates"], c["viewpoints_per_candidate"]) == (8, 3):
            out["8x3_exact_ms_max"] = c["exact_ms_max"]
            out["8x3_all_optimal"] = c["optimal_fraction"] == 1.0
            out["8x3_pass"] = c["exact_ms_max"] < 100 and c["optimal_fraction"] == 1.0
        if (c["candidates"], c["viewpoints_per_candidate"]) == (20, 4):
            out["20x4_ms_max"] = c["exact_ms_max"]
            out["20x4_optimal_fraction"] = c["optimal_fraction"]
            out["20x4_gap_max"] = c["gap_max"]
            out["20x4_pass"] = c["exact_ms_max"] < 1000
    return out


def draw_example(path: str, cfg: PlannerConfig) -> list[str]:
    """Two candidates of query 'a' (O1, O4 as in 000 Fig. 10), two viewpoints each, and a
    candidate of 'b' whose VOP meets O4's (a joint chance node, 000 Fig. 6)."""
    from .export import write_dot
    from .model import Candidate, Viewpoint
    from .planner import plan_search

    cands = [Candidate(1, {"a": 0.6}), Candidate(4, {"a": 0.5}), Candidate(7, {"b": 0.7})]
    vps = [Viewpoint(11, (2.0, 3.0), {1: 0.9}), Viewpoint(12, (3.0, 4.0), {1: 0.8}),
           Viewpoint(41, (4.0, 1.0), {4: 0.9}), Viewpoint(42, (5.0, 1.5), {4: 0.7, 7: 0.6}),
           Viewpoint(71, (6.5, 2.5), {7: 0.9})]
    plan = plan_search((0.5, 0.5), cands, vps, path_lengths=GridPathLengths(
        arena_grid(np.random.default_rng(0)), RES_M, inflation_radius_m=0.15, snap_radius_m=0.3),
        config=PlannerConfig(**{**cfg.__dict__, "horizon": min(cfg.horizon, 3)}))
    return write_dot(plan, path, title="example: O1, O4 may be 'a', O7 may be 'b'")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="sos bench planner", description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the figures here (JSON)")
    ap.add_argument("--seeds", type=int, default=3, help="instances per cell (default 3)")
    ap.add_argument("--candidates", default="2,4,6,8,12,16,20")
    ap.add_argument("--viewpoints", default="1,2,3,4", help="viewpoints per candidate")
    ap.add_argument("--horizons", default="3,4,5,6", help="horizon sweep at 8 x 3")
    ap.add_argument("--straight", action="store_true", help="straight-line lengths, no grid")
    ap.add_argument("--brute-cap", type=int, default=50_000,
                    help="decision nodes after which brute force gives up")
    ap.add_argument("--config", help="planner parameters (default config/plan.yaml)")
    add_params_argument(ap)
    ap.add_argument("--dot", help="also draw the plan of a small example (000 Fig. 10: two "
                    "candidates, two viewpoints each, one viewpoint serving both) here (.dot + .png)")
    args = ap.parse_args(argv)
    try:
        over = params_from_args(args, "sos bench planner", ("planner",)).get("planner") or {}
        if args.config and over:
            raise PlanInputError("give --config or --params, not both")
        cfg = PlannerConfig.from_dict({**load_config(args.config).__dict__, **over})
        cands = [int(x) for x in args.candidates.split(",") if x]
        vpcs = [int(x) for x in args.viewpoints.split(",") if x]
        hors = [int(x) for x in args.horizons.split(",") if x]
    except (PlanInputError, ValueError) as e:
        print(f"sos bench planner: {e}", file=sys.stderr)
        return 2
    if args.seeds < 1 or any(c < 1 for c in cands) or any(v < 1 for v in vpcs):
        print("sos bench planner: seeds, candidates and viewpoints must be >= 1", file=sys.stderr)
        return 2
    if args.dot:
        try:
            print("example drawing:", ", ".join(draw_example(args.dot, cfg)))
        except (PlanInputError, OSError) as e:
            print(f"sos bench planner: {e}", file=sys.stderr)
            return 2
    print(f"planner bench: horizon {cfg.horizon}, k {cfg.penalty_gain}, time limit "
          f"{cfg.time_limit_s} s, {args.seeds} seeds per cell, "
          f"{'straight lines' if args.straight else 'grid path lengths'}")
    t0 = time.perf_counter()
    res = run(cands, vpcs, args.seeds, cfg, not args.straight, args.brute_cap, hors)
    res["targets"] = targets(res)
    res["config"] = cfg.__dict__
    res["provenance"] = dict(date=datetime.now(timezone.utc).isoformat(timespec="seconds"),
                             python=platform.python_version(), machine=platform.machine(),
                             seeds=args.seeds, grid=not args.straight,
                             wall_s=time.perf_counter() - t0)
    print("targets:", json.dumps(res["targets"]))
    if args.json:
        p = Path(args.json)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(res, indent=1))
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
