"""``./sos bench mission``: whole missions per strategy, like 001 Fig. 10.

    ./sos bench mission --seeds 1,2 --trials 5 --strategies greedy,gmm,gmm_vop,multiview,full,pomdp,oracle \
        --json out/bench_mission.json [--jobs 2] [--queries a,b,c]

Trials of a seed share the arena layout and differ in object yaws and start pose. Per strategy:
``path_length_m_mean``, ``recovery_rate`` (share of trials with every query recovered correctly),
``object_accuracy`` (share of queries found correctly), ``false_claims`` (per trial),
``wall_s_mean`` and ``path_by_activity_m_mean`` (where the path went: look-around, exploration,
viewpoints of queries and of other objects); a Markdown table beside the JSON. Trials run in
parallel processes (lockstep simulation: results do not depend on the machine's load).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from .model import PERCEPTIONS, STRATEGIES

PAPER = {"greedy": (20.28, 0.76), "gmm": (11.31, 0.753), "gmm_vop": (13.36, 0.843),
         "multiview": (15.51, None), "full": (11.65, 0.92)}


def parse_list(text: str, kind=int) -> list:
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if kind is int and "-" in part[1:]:
            a, b = part.split("-", 1)
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(kind(part))
    return out


def _one(job):
    seed, trial, strategy, queries, budget_m, far_model, perception, camera = job
    from .demo import run_trial
    try:
        for attempt in range(6):
            try:
                rep = run_trial(seed, queries, strategy, None, trial, budget_m, None, far_model, bag=False,
                                picture=False, log=lambda s: None, perception=perception, camera=camera)
                break
            except ValueError as e:
                # a parameter file edited ahead of its code (a tree under work): wait, retry
                if "unknown" not in str(e) or "parameter" not in str(e) or attempt == 5:
                    raise
                time.sleep(30)
        keep = ("strategy", "seed", "trial", "status", "recovered_all", "n_correct", "false_claims",
                "object_accuracy", "path_length_m", "sim_s", "wall_s", "recognitions", "viewpoints_visited")
        return {k: rep[k] for k in keep} | {"found": [{k: f[k] for k in ("query", "correct", "x", "y")}
                                                       for f in rep["found"]],
                                             "missed": rep.get("missed", []),
                                             "path_by_activity": rep.get("path_by_activity", {})}
    except Exception as e:  # noqa: BLE001 - one failed trial must not lose the others
        return {"strategy": strategy, "seed": seed, "trial": trial, "error": f"{type(e).__name__}: {e}"}


def summarize(trials: list[dict], strategies: list[str]) -> dict:
    out = {}
    for s in strategies:
        ts = [t for t in trials if t["strategy"] == s and "error" not in t]
        n = len(ts)
        if not n:
            out[s] = {"trials": 0, "errors": sum(1 for t in trials if t["strategy"] == s)}
            continue
        out[s] = {"trials": n, "errors": sum(1 for t in trials if t["strategy"] == s and "error" in t),
                  "path_length_m_mean": round(sum(t["path_length_m"] for t in ts) / n, 2),
                  "recovery_rate": round(sum(t["recovered_all"] for t in ts) / n, 3),
                  "object_accuracy": round(sum(t["object_accuracy"] for t in ts) / n, 3),
                  "false_claims": round(sum(t["false_claims"] for t in ts) / n, 3),
                  "sim_s_mean": round(sum(t["sim_s"] for t in ts) / n, 1),
                  "wall_s_mean": round(sum(t["wall_s"] for t in ts) / n, 1)}
        acts = [t["path_by_activity"] for t in ts if t.get("path_by_activity")]
        if acts:
            out[s]["path_by_activity_m_mean"] = {k: round(sum(a.get(k, 0.0) for a in acts) / len(acts), 2)
                                                 for k in acts[0]}
    return out


def table(summary: dict) -> str:
    lines = ["| strategy | trials | path (m) | recovery | object accuracy | false claims / trial | "
             "wall (s) | paper path (m) | paper recovery |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for s, r in summary.items():
        pp, pr = PAPER.get(s, (None, None))
        if not r.get("trials"):
            lines.append(f"| {s} | 0 ({r.get('errors', 0)} errors) | | | | | | | |")
            continue
        lines.append(f"| {s} | {r['trials']} | {r['path_length_m_mean']:.2f} | {r['recovery_rate']:.0%} | "
                     f"{r['object_accuracy']:.0%} | {r['false_claims']:.2f} | {r['wall_s_mean']:.0f} | "
                     f"{pp if pp is not None else '-'} | {f'{pr:.1%}' if pr is not None else '-'} |")
    acts = {s: r["path_by_activity_m_mean"] for s, r in summary.items() if r.get("path_by_activity_m_mean")}
    if acts:
        keys = list(next(iter(acts.values())))
        lines += ["", "Where the path went, mean per trial (m; evaluation, ground truth):", "",
                  "| strategy | " + " | ".join(k.replace("_", " ") for k in keys) + " |",
                  "| --- |" + " --- |" * len(keys)]
        lines += [f"| {s} | " + " | ".join(f"{a.get(k, 0.0):.2f}" for k in keys) + " |" for s, a in acts.items()]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="sos bench mission", description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="1,2", help="arena seeds, e.g. 1,2 or 1-5")
    p.add_argument("--trials", type=int, default=2, help="trials per seed")
    p.add_argument("--strategies", default=",".join(STRATEGIES))
    p.add_argument("--queries", default=None, help="comma-separated queries (default: the papers' three)")
    p.add_argument("--budget-m", type=float, default=None, help="path budget per mission (mission.yaml)")
    p.add_argument("--far-model", default=None)
    p.add_argument("--perception", default="camera", choices=PERCEPTIONS,
                   help="evaluation only: far perception from ground truth (true_blobs: every object "
                        "in view is a blob; true_ids: and its EP is its identity)")
    p.add_argument("--jobs", type=int, default=2, help="parallel processes (default 2)")
    from sos_py.sim.camera_model import add_camera_argument
    add_camera_argument(p)
    p.add_argument("--json", required=True, help="output JSON (a .md table is written beside it)")
    p.add_argument("--merge", nargs="*", default=None,
                   help="no missions: summarize the trials of these earlier --json files into --json")
    a = p.parse_args(argv)
    if a.merge is not None:
        trials, strategies = [], []
        for f in a.merge:
            try:
                d = json.loads(Path(f).read_text())
            except (OSError, ValueError) as e:
                print(f"sos bench mission: cannot read {f}: {e}", file=sys.stderr)
                return 2
            trials += [t for t in d["trials"] if "error" not in t]
            strategies += [s for s in d["strategies"] if s not in strategies]
        last = {(t["strategy"], t["seed"], t["trial"]): t for t in trials}   # later files win
        trials = list(last.values())
        summary = summarize(trials, strategies)
        out = {"merged_from": a.merge, "strategies": strategies, "summary": summary, "paper": PAPER,
               "seeds": sorted({t["seed"] for t in trials}), "trials": trials}
        Path(a.json).write_text(json.dumps(out, indent=1))
        Path(a.json).with_suffix(".md").write_text(table(summary) + "\n")
        print(table(summary))
        return 0
    try:
        seeds = parse_list(a.seeds)
        strategies = parse_list(a.strategies, str)
    except ValueError as e:
        print(f"sos bench mission: bad --seeds/--strategies: {e}", file=sys.stderr)
        return 2
    bad = [s for s in strategies if s not in STRATEGIES]
    if bad or not strategies or not seeds or a.trials < 1:
        print(f"sos bench mission: need seeds, trials >= 1 and strategies from {', '.join(STRATEGIES)}"
              + (f" (unknown: {', '.join(bad)})" if bad else ""), file=sys.stderr)
        return 2
    queries = parse_list(a.queries, str) if a.queries else None
    from .models import ModelMissing, far_model_path
    try:
        far_model_path(a.far_model)
    except ModelMissing as e:
        print(f"sos bench mission: {e}", file=sys.stderr)
        return 2
    jobs = [(s, t, st, queries, a.budget_m, a.far_model, a.perception, a.camera) for st in strategies
            for s in seeds for t in range(a.trials)]
    t0 = time.time()
    trials = []
    print(f"bench mission: {len(jobs)} missions ({len(strategies)} strategies x {len(seeds)} seeds x "
          f"{a.trials} trials) on {a.jobs} processes")
    # a fresh process per trial: nothing of one mission (module state, PyBullet, the C++ tool
    # servers) can reach the next, so a trial reruns alike with ./sos demo --seed S --trial T
    with ProcessPoolExecutor(max_workers=max(1, a.jobs), max_tasks_per_child=1) as ex:
        for r in ex.map(_one, jobs):
            trials.append(r)
            if "error" in r:
                print(f"  {r['strategy']:>9} seed {r['seed']} trial {r['trial']}: ERROR {r['error']}")
            else:
                print(f"  {r['strategy']:>9} seed {r['seed']} trial {r['trial']}: "
                      f"{'all' if r['recovered_all'] else str(r['n_correct'])} found, "
                      f"{r['false_claims']} false, {r['path_length_m']:.1f} m, wall {r['wall_s']:.0f} s",
                      flush=True)
    summary = summarize(trials, strategies)
    from sos_py.sim.camera_model import KinectRealism, camera_choice
    out = {"seeds": seeds, "trials_per_seed": a.trials, "strategies": strategies, "queries": queries,
           "perception": a.perception,
           "camera": "realistic" if KinectRealism.from_yaml(camera_choice(a.camera)).enabled else "ideal",
           "summary": summary, "paper": PAPER, "wall_s_total": round(time.time() - t0, 1), "trials": trials}
    path = Path(a.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    md = table(summary)
    path.with_suffix(".md").write_text(md + "\n")
    print(md)
    print(f"bench mission: wrote {path} and {path.with_suffix('.md')} in {out['wall_s_total']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
