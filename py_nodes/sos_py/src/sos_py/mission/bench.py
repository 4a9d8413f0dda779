"""``./sos bench mission``: whole missions per strategy, like 001 Fig. 10.

    ./sos bench mission --seeds 1,2 --trials 5 --strategies greedy,gmm,gmm_vop,multiview,full,pomdp,oracle \
        --json out/bench_mission.json [--jobs 2] [--queries a,b,c]
    ./sos bench mission --stack ros --seeds 2 --trials 1 --strategies full --json out/bench_ros.json \
        [--agree out/bench_mission.json]

Trials of a seed share the arena layout and differ in object yaws and start pose. Per strategy:
``path_length_m_mean``, ``recovery_rate`` (share of trials with every query recovered correctly),
``object_accuracy`` (share of queries found correctly), ``false_claims`` (per trial),
``wall_s_mean`` and ``path_by_activity_m_mean`` (where the path went: look-around, exploration,
viewpoints of queries and of other objects); a Markdown table beside the JSON. Trials run in
parallel processes (lockstep simulation: results do not depend on the machine's load).

``--stack ros`` runs each trial through the ROS stack instead (``search.launch lockstep:=true``
on a roscore of its own: the nodes the robot runs, in strict lockstep with the simulator), and
``--agree OTHER`` compares its trials with the same trials of an in-process run, trial by trial
(found, places, path).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from sos_py.common.config import add_params_argument
from sos_py.common.executor import (Executor, ExecutorError, Task, add_arguments, check_arguments,
                                    progress, say)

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


KEEP = ("strategy", "seed", "trial", "status", "recovered_all", "n_correct", "false_claims",
        "object_accuracy", "path_length_m", "sim_s", "wall_s", "recognitions", "viewpoints_visited")
# what makes two runs' trials comparable: a --resume must not mix trials run with other settings
SETTINGS = ("queries", "perception", "camera", "budget_m", "far_model", "params", "stack")
STACKS = ("sim", "ros")


def compact_events(events: list[dict]) -> list[list]:
    """[t, path m, phase, message] of every event: what --agree compares."""
    return [[round(e["t"], 2), round(e["path_length_m"], 3), e["phase"], e["message"]] for e in events]


def first_difference(a: list, b: list) -> dict | None:
    """The first event where two trials' missions part (message or time since the mission's
    start: the ROS stack counts from the goal, the ports from the simulator's start), None if
    they do not."""
    ta, tb = (a[0][0] if a else 0.0), (b[0][0] if b else 0.0)
    for i, (x, y) in enumerate(zip(a, b)):
        if x[2:] != y[2:] or abs((x[0] - ta) - (y[0] - tb)) > 0.05:
            return {"index": i, "event": x, "event_other": y}
    if len(a) != len(b):
        i = min(len(a), len(b))
        return {"index": i, "event": a[i] if i < len(a) else None, "event_other": b[i] if i < len(b) else None}
    return None


def ros_trial_task(seed: int, trial: int, strategy: str, queries, budget_m, camera: str | None = None) -> dict:
    """One mission through the ROS stack (sos_py.ros.trial), in its own process."""
    from sos_py.ros.trial import run_trial_ros
    rep = run_trial_ros(seed, queries, strategy, trial, budget_m, camera=camera)
    return {k: rep[k] for k in KEEP} | {"stack": "ros", "missed": [], "path_by_activity": {},
                                         "events": compact_events(rep["events"]),
                                         "found": [{k: f[k] for k in ("query", "correct", "x", "y", "x_odom",
                                                                      "y_odom")} for f in rep["found"]]}


def trial_task(seed: int, trial: int, strategy: str, queries, budget_m, far_model, perception: str,
               overrides: dict | None, camera: str | None = None) -> dict:
    """One mission, in its own process (common.executor): the figures the bench keeps."""
    from .demo import run_trial
    rep = run_trial(seed, queries, strategy, None, trial, budget_m, None, far_model, bag=False,
                    picture=False, log=lambda s: None, perception=perception, camera=camera,
                    overrides=overrides)
    return {k: rep[k] for k in KEEP} | {"found": [{k: f[k] for k in ("query", "correct", "x", "y", "x_odom",
                                                                      "y_odom") if k in f}
                                                   for f in rep["found"]],
                                         "events": compact_events(rep["events"]),
                                         "stack": "sim", "missed": rep.get("missed", []),
                                         "path_by_activity": rep.get("path_by_activity", {})}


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


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sos bench mission", description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="1,2", help="arena seeds (>= 0), e.g. 1,2 or 1-5")
    p.add_argument("--trials", type=int, default=2, help="trials per seed")
    p.add_argument("--strategies", default=",".join(STRATEGIES))
    p.add_argument("--queries", default=None, help="comma-separated queries (default: the papers' three)")
    p.add_argument("--budget-m", type=float, default=None, help="path budget per mission (mission.yaml)")
    p.add_argument("--far-model", default=None)
    p.add_argument("--perception", default="camera", choices=PERCEPTIONS,
                   help="evaluation only: far perception from ground truth (true_blobs: every object "
                        "in view is a blob; true_ids: and its EP is its identity)")
    from sos_py.sim.camera_model import add_camera_argument
    add_camera_argument(p)
    add_arguments(p, jobs=2)
    add_params_argument(p)
    p.add_argument("--stack", default="sim", choices=STACKS,
                   help="sim: the in-process lockstep ports (default); ros: search.launch lockstep:=true "
                        "on a roscore per trial (needs the workspace's devel/setup.bash)")
    p.add_argument("--agree", default=None, metavar="OTHER",
                   help="compare each trial with the same trial of OTHER (an earlier --json, e.g. "
                        "--stack sim): found, places (0.05 m) and path (5 %%)")
    p.add_argument("--json", default=None, help="output JSON (a .md table is written beside it); "
                   "rewritten as each trial arrives")
    p.add_argument("--resume", default=None, metavar="OUT",
                   help="skip the trials already in OUT (errored ones run again); OUT is also --json")
    p.add_argument("--compare", default=None, metavar="OTHER",
                   help="print the speed-up over OTHER, an earlier run of the same missions (e.g. --jobs 1)")
    p.add_argument("--merge", nargs="*", default=None,
                   help="no missions: summarize the trials of these earlier --json files into --json")
    return p


def _merge(a) -> int:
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


def _check(a) -> tuple[dict, list[int], list[str], list | None, dict]:
    """Every argument and parameter checked before the first trial; ValueError says what is wrong."""
    from sos_py.common.config import check_package, load_params

    from .demo import DEMO_SECTIONS, MAX_TRIALS, far_override
    from .models import ModelMissing, load_far_model
    bad_exec = check_arguments(a)
    if bad_exec:
        raise ValueError(bad_exec)
    if a.stack == "ros" and (a.perception != "camera" or a.params or a.far_model):
        raise ValueError("--stack ros runs the nodes as launched: --perception, --params and --far-model "
                         "are for the in-process stack (set them in the launch files' YAML instead)")
    seeds, strategies = parse_list(a.seeds), parse_list(a.strategies, str)
    bad = [s for s in strategies if s not in STRATEGIES]
    if bad or not strategies or not seeds or not 1 <= a.trials <= MAX_TRIALS or min(seeds) < 0:
        raise ValueError(f"need seeds >= 0, 1 <= trials <= {MAX_TRIALS} and strategies from "
                         f"{', '.join(STRATEGIES)}" + (f" (unknown: {', '.join(bad)})" if bad else ""))
    overrides = load_params(a.params, DEMO_SECTIONS, lambda s: print(s, file=sys.stderr)) if a.params else None
    check_package(DEMO_SECTIONS)     # after --params: its checks import less
    queries = parse_list(a.queries, str) if a.queries else None
    try:
        model, path = load_far_model(a.far_model or far_override(overrides))
    except ModelMissing as e:
        raise ValueError(str(e)) from None
    unknown = [q for q in queries or [] if q not in model.objects]
    if unknown:
        raise ValueError(f"unknown quer{'y' if len(unknown) == 1 else 'ies'} {', '.join(unknown)}; "
                         f"the far model {path} knows {', '.join(model.objects)}")
    from sos_py.sim.arena import DEFAULT_QUERIES

    from .demo import vop_dir_override
    from .models import fallbacks
    for note in fallbacks(queries or DEFAULT_QUERIES, a.far_model or far_override(overrides),
                          vop_dir_override(overrides)):
        print(f"sos bench mission: note: {note}", file=sys.stderr)
    from sos_py.sim.camera_model import KinectRealism, camera_choice
    camera = "realistic" if KinectRealism.from_yaml(camera_choice(a.camera)).enabled else "ideal"
    settings = {"queries": queries, "perception": a.perception, "camera": camera, "budget_m": a.budget_m,
                "far_model": a.far_model, "params": overrides, "stack": a.stack}
    return settings, seeds, strategies, queries, overrides


def _resumed(path: Path, settings: dict) -> list[dict]:
    """The finished trials of an earlier run with the same settings."""
    try:
        old = json.loads(path.read_text())
    except OSError:
        return []                                   # nothing yet: a fresh run into OUT
    except ValueError as e:
        raise ValueError(f"--resume {path}: not a bench JSON ({e})") from None
    theirs = old.get("settings", {})
    differ = [k for k in SETTINGS if theirs.get(k) != settings[k]]
    if differ:
        raise ValueError(f"--resume {path}: its trials were run with other settings: "
                         + ", ".join(f"{k} {theirs.get(k)!r} (now {settings[k]!r})" for k in differ))
    return [t for t in old.get("trials", []) if "error" not in t]


def _compare(other: str, out: dict) -> str:
    """'; speed-up ...' over an earlier run of the same missions (stored in ``out``), or why not."""
    try:
        o = json.loads(Path(other).read_text())
    except (OSError, ValueError) as e:
        return f"; no speed-up: cannot read {other} ({e})"
    key = [(t["strategy"], t["seed"], t["trial"]) for t in out["trials"]]
    if [(t["strategy"], t["seed"], t["trial"]) for t in o.get("trials", [])] != key or not o.get("wall_s_total"):
        return f"; no speed-up: {other} holds other missions"
    out["speedup_over"] = {"file": other, "wall_s_total": o["wall_s_total"], "workers": o.get("workers"),
                           "speedup": round(o["wall_s_total"] / out["wall_s_total"], 2)}
    return (f"; speed-up over {other} ({o.get('workers')} worker(s), {o['wall_s_total']:.0f} s): "
            f"{out['speedup_over']['speedup']:.2f}x")


def _line(r: dict) -> str:
    head = f"  {r['strategy']:>9} seed {r['seed']} trial {r['trial']}:"
    if "error" in r:
        return f"{head} ERROR {r['error']}"
    return (f"{head} {'all' if r['recovered_all'] else str(r['n_correct'])} found, {r['false_claims']} false, "
            f"{r['path_length_m']:.1f} m, wall {r['wall_s']:.0f} s")


def _write(path: Path, out: dict) -> None:
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=1))
    tmp.replace(path)


def main(argv: list[str]) -> int:
    a = _parser().parse_args(argv)
    if a.merge is not None:
        return _merge(a)
    if a.json is None and a.resume is None:
        print("sos bench mission: --json OUT (or --resume OUT) is required", file=sys.stderr)
        return 2
    from sos_py.common.config import ConfigError
    try:
        settings, seeds, strategies, queries, overrides = _check(a)
        path = Path(a.resume or a.json)
        done = _resumed(path, settings) if a.resume else []
    except (ValueError, ConfigError) as e:
        print(f"sos bench mission: {e}", file=sys.stderr)
        return 2
    have = {(t["strategy"], t["seed"], t["trial"]) for t in done}
    order = {(st, s, t): i for i, (st, s, t) in enumerate((st, s, t) for st in strategies for s in seeds
                                                           for t in range(a.trials))}
    tasks = [_task(a, st, s, t, queries, overrides) for (st, s, t) in order if (st, s, t) not in have]
    trials = [t for t in done if (t["strategy"], t["seed"], t["trial"]) in order]
    path.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    print(f"bench mission: {len(order)} missions ({len(strategies)} strategies x {len(seeds)} seeds x "
          f"{a.trials} trials), {len(trials)} already in {path}, {len(tasks)} to run", flush=True)

    def result(out_trials, partial):
        ts = sorted(out_trials, key=lambda r: order[(r["strategy"], r["seed"], r["trial"])])
        return {"seeds": seeds, "trials_per_seed": a.trials, "strategies": strategies, "queries": queries,
                "perception": a.perception, "camera": settings["camera"], "settings": settings, "partial": partial,
                "summary": summarize(ts, strategies), "paper": PAPER, "trials": ts}

    try:
        ran, workers = _run(a, tasks, trials, lambda: _write(path, result(trials, partial=True)))
    except ExecutorError as e:
        print(f"sos bench mission: {e}", file=sys.stderr)
        return 2
    out = result(trials, partial=False)
    out |= {"wall_s_total": round(time.time() - t0, 1), "jobs": a.jobs, "scheduler": a.scheduler,
            "workers": workers, "task_s_sum": round(sum(t.get("task_s", 0.0) for t in ran), 1)}
    return _finish(a, path, out, len(ran))


def _task(a, strategy: str, seed: int, trial: int, queries, overrides) -> Task:
    args = {"seed": seed, "trial": trial, "strategy": strategy, "queries": queries, "budget_m": a.budget_m,
            "camera": a.camera}
    if a.stack == "ros":
        return Task(f"ros-{strategy}-s{seed}-t{trial}", "sos_py.mission.bench:ros_trial_task", args)
    return Task(f"{strategy}-s{seed}-t{trial}", "sos_py.mission.bench:trial_task",
                args | {"far_model": a.far_model, "perception": a.perception, "overrides": overrides})


def _place_diff(f: dict, g: dict) -> float:
    """Distance of two finds, in odom (what the robot claimed) when both have it."""
    k = ("x_odom", "y_odom") if all(k in f and k in g for k in ("x_odom", "y_odom")) else ("x", "y")
    return ((f[k[0]] - g[k[0]]) ** 2 + (f[k[1]] - g[k[1]]) ** 2) ** 0.5


def agreement(trials: list[dict], other: list[dict], place_m: float = 0.05, path_share: float = 0.05) -> dict:
    """Trial-by-trial agreement of two runs of the same missions (e.g. ROS stack vs in-process):
    the same queries found, within ``place_m`` of each other, paths within ``path_share``."""
    theirs = {(t["strategy"], t["seed"], t["trial"]): t for t in other if "error" not in t}
    rows = []
    for t in trials:
        o = theirs.get((t["strategy"], t["seed"], t["trial"]))
        if o is None or "error" in t:
            continue
        mine, them = {f["query"]: f for f in t["found"]}, {f["query"]: f for f in o["found"]}
        place = max((_place_diff(f, them[q]) for q, f in mine.items() if q in them), default=0.0)
        dpath = t["path_length_m"] - o["path_length_m"]
        ok = sorted(mine) == sorted(them) and place <= place_m and abs(dpath) <= path_share * o["path_length_m"]
        diff = first_difference(t.get("events", []), o.get("events", []))
        rows.append({"strategy": t["strategy"], "seed": t["seed"], "trial": t["trial"], "agree": ok,
                     "first_difference": diff,
                     "found": sorted(mine), "found_other": sorted(them), "place_diff_m": round(place, 3),
                     "path_m": t["path_length_m"], "path_other_m": o["path_length_m"]})
    return {"trials": len(rows), "agree": sum(r["agree"] for r in rows), "rows": rows}


def _agree_lines(ag: dict, other: str) -> list[str]:
    lines = [f"bench mission: {ag['agree']} of {ag['trials']} trials agree with {other}"]
    for r in ag["rows"]:
        lines.append(f"  {r['strategy']:>9} seed {r['seed']} trial {r['trial']}: "
                     f"{'agree' if r['agree'] else 'DIFFER'}: found {','.join(r['found']) or '-'} vs "
                     f"{','.join(r['found_other']) or '-'}, places within {r['place_diff_m']:.3f} m, "
                     f"path {r['path_m']:.2f} vs {r['path_other_m']:.2f} m")
        d = r.get("first_difference")
        if d:
            lines.append(f"      first parting at event {d['index']}: {d['event']} vs {d['event_other']}")
    return lines


def _run(a, tasks: list, trials: list, save) -> tuple[list, int]:
    """Run the tasks, appending each trial to ``trials`` and saving as it arrives; (the trials
    run now, the number of workers)."""
    ran = []
    with Executor(a.jobs, a.scheduler) as ex, progress(total=len(tasks), desc="missions", unit="mission") as bar:
        print(f"bench mission: running on {ex.where}" + (f" (started in {ex.startup_s:.1f} s)"
                                                         if ex.startup_s else ""), flush=True)
        for task, r in ex.as_completed(tasks):
            if "error" in r:
                r = {k: task.args[k] for k in ("strategy", "seed", "trial")} | {"error": r["error"]}
            trials.append(r)
            ran.append(r)
            save()
            say(bar, _line(r))
            bar.update(1)
        return ran, ex.n_workers()


def _finish(a, path: Path, out: dict, n_ran: int) -> int:
    """Write the final JSON and table, print the figures; the exit status."""
    if n_ran and out["wall_s_total"] > 0:
        # missions running at once on average; the speed-up needs a run of the same missions
        out["concurrency"] = round(out["task_s_sum"] / out["wall_s_total"], 2)
    note = _compare(a.compare, out) if a.compare else ""
    agree_lines = []
    if a.agree:
        try:
            other = json.loads(Path(a.agree).read_text()).get("trials", [])
        except (OSError, ValueError) as e:
            print(f"sos bench mission: --agree {a.agree}: cannot read it ({e})", file=sys.stderr)
            return 2
        out["agreement"] = agreement(out["trials"], other) | {"other": a.agree}
        agree_lines = _agree_lines(out["agreement"], a.agree)
    _write(path, out)
    md = table(out["summary"])
    path.with_suffix(".md").write_text(md + "\n")
    print(md)
    print(f"bench mission: wrote {path} and {path.with_suffix('.md')}: {n_ran} missions in "
          f"{out['wall_s_total']:.0f} s on {out['workers']} worker(s)" + (
              f", {out['concurrency']:.2f} running at once on average (their processes' wall times add up "
              f"to {out['task_s_sum']:.0f} s)" if "concurrency" in out else "") + note)
    for line in agree_lines:
        print(line)
    errors = [t for t in out["trials"] if "error" in t]
    if errors:
        print(f"bench mission: {len(errors)} of {len(out['trials'])} trials failed (see above)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
