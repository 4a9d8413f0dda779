"""Score a mission against the simulator's ground truth and write its report (JSON, Markdown).

Ground truth is read here and nowhere in the search pipeline: a claimed find is correct when
the nearest true object within ``match_m`` of the claimed position is of the queried class.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

MATCH_M = 0.35


def score(found: list[dict], truth: list[dict], queries: list[str], match_m: float = MATCH_M) -> dict:
    """Adds ``correct``, ``truth_id`` and ``error_m`` to every find; returns the summary."""
    for f in found:
        best, bd = None, math.inf
        for o in truth:
            d = math.hypot(o["x"] - f["x"], o["y"] - f["y"])
            if d < bd:
                best, bd = o, d
        f["truth_id"] = best["id"] if best is not None and bd <= match_m else None
        f["truth_class"] = best["class_name"] if best is not None and bd <= match_m else None
        f["error_m"] = round(bd, 3) if best is not None else None
        f["correct"] = bool(f["truth_class"] == f["query"])
    got = {f["query"] for f in found if f["correct"]}
    return {"recovered_all": set(queries) <= got,
            "n_correct": sum(f["correct"] for f in found),
            "false_claims": sum(not f["correct"] for f in found),
            "object_accuracy": (sum(f["correct"] for f in found) / len(queries)) if queries else 0.0}


def missed(rep: dict, match_m: float = 0.5) -> list[dict]:
    """Why each query not found correctly was missed (evaluation: reads ground truth).

    For the true object of each such query: the tracks that lay within ``match_m`` of it (the
    report's blobs carry their world position and nearest true object), their EP for the
    query, far views and mean far score, and what the near recognizer said at each look.
    """
    got = {f["query"] for f in rep.get("found", []) if f.get("correct")}
    out = []
    for q in rep.get("queries", []):
        if q in got:
            continue
        objs = [o for o in rep.get("truth", []) if o["class_name"] == q and o.get("role") == "query"]
        for o in objs:
            tracks = []
            for b in rep.get("blobs", []):
                if b.get("nearest_truth") != o["id"] or b.get("nearest_m", math.inf) > match_m:
                    continue
                sc = [row[rep["queries"].index(q)] for row in b.get("far_scores", [])]
                looks = [(v.get("label"), round(float(v.get("prob", 0.0)), 2), int(v.get("n_points", 0)), v.get("how"))
                         for v in rep.get("visits", []) if v.get("object_id") == b["id"]]
                tracks.append({"blob": b["id"], "off_m": b["nearest_m"], "ep": b.get("eps", {}).get(q),
                               "far_views": b.get("n_views"),
                               "mean_far_score": round(sum(sc) / len(sc), 3) if sc else None,
                               "looks": looks})
            out.append({"query": q, "truth_id": o["id"], "x": round(o["x"], 2), "y": round(o["y"], 2),
                        "tracks": tracks})
    return out


ACTIVITIES = ("look_around", "explore", "to_queries", "to_others")


def path_by_activity(rep: dict, match_m: float = 0.5) -> dict:
    """Where the path went (evaluation: reads ground truth): the look-around at the start,
    exploration (frontiers, finite steps), and visits to viewpoints of objects that are a query
    (``to_queries``) or not (``to_others``: the far guess's false candidates).

    The path between two events goes to the activity of the last navigation intent before it
    (an explore event with a goal, the look-around's, a navigate event naming its objects).
    An object is a query's when the track's nearest true object within ``match_m`` is a query
    object of a queried class; the oracle's objects (negative ids) are the queries themselves.
    """
    queries = set(rep.get("queries", []))
    query_truth = {o["id"] for o in rep.get("truth", [])
                   if o.get("role") == "query" and o["class_name"] in queries}
    is_query = {b["id"]: b.get("nearest_truth") in query_truth and b.get("nearest_m", math.inf) <= match_m
                for b in rep.get("blobs", [])}
    out = dict.fromkeys(ACTIVITIES, 0.0)
    current, last = None, 0.0
    events = rep.get("events", [])
    for e in events + [{"phase": "", "message": "", "path_length_m": rep.get("path_length_m", last)}]:
        at = float(e.get("path_length_m", last))
        if current is not None and at > last:
            out[current] += at - last
        last = max(last, at)
        data = e.get("data") or {}
        if e.get("phase") == "explore":
            if data.get("look_around"):
                current = "look_around"
            elif "goal" in data:          # a finite step or a frontier's view pose
                current = "explore"
        elif e.get("phase") == "navigate" and "object_ids" in data:
            ids = data["object_ids"]
            current = "to_queries" if any(i < 0 or is_query.get(i, False) for i in ids) else "to_others"
    return {k: round(v, 2) for k, v in out.items()}


def _missed_lines(rep: dict) -> list[str]:
    rows = missed(rep)
    if not rows:
        return []
    lines = ["", "## Why queries were missed (evaluation, ground truth)", ""]
    for m in rows:
        if not m["tracks"]:
            lines.append(f"- {m['query']} (true object {m['truth_id']} at ({m['x']:.2f}, {m['y']:.2f})): "
                         f"never detected from far within 0.5 m")
            continue
        for t in m["tracks"]:
            looks = "; ".join(f"{h}: {lab or 'nothing'} p={p:.2f}, {n} points" for lab, p, n, h in t["looks"])
            ep = "none" if t["ep"] is None else f"{t['ep']:.2f}"
            lines.append(f"- {m['query']} (true object {m['truth_id']} at ({m['x']:.2f}, {m['y']:.2f})): "
                         f"blob {t['blob']}, {t['off_m']:.2f} m off, {t['far_views']} far views, EP {ep} "
                         f"(mean far score {t['mean_far_score']}); "
                         + (f"looked at: {looks}" if looks else "never looked at up close"))
    return lines


def markdown(rep: dict) -> str:
    lines = [f"# Search mission: {', '.join(rep['queries'])}", "",
             f"- strategy: `{rep['strategy']}`, seed {rep['seed']}, status **{rep['status']}** "
             f"({rep['message']})",
             f"- recovered all queries correctly: **{'yes' if rep['recovered_all'] else 'no'}** "
             f"({rep['n_correct']}/{len(rep['queries'])} correct, {rep['false_claims']} false claims)",
             f"- path length {rep['path_length_m']:.2f} m, simulated time {rep['sim_s']:.1f} s, "
             f"wall time {rep['wall_s']:.1f} s",
             f"- recognitions {rep.get('recognitions', 0)}, viewpoints visited {rep.get('viewpoints_visited', 0)}",
             *(["- path by activity (evaluation): " + ", ".join(
                 f"{k.replace('_', ' ')} {v:.1f} m" for k, v in rep["path_by_activity"].items())]
               if rep.get("path_by_activity") else []),
             "", "| query | object | position (m) | p | how | at (m) | correct | true class |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for f in rep["found"]:
        lines.append(f"| {f['query']} | {f['object_id']} | ({f['x']:.2f}, {f['y']:.2f}) | "
                     f"{f['probability']:.2f} | {f['how']} | {f['distance_m']:.1f} | "
                     f"{'yes' if f['correct'] else 'NO'} | {f.get('truth_class')} |")
    missing = [q for q in rep["queries"] if q not in {f["query"] for f in rep["found"]}]
    if missing:
        lines += ["", f"Not found: {', '.join(missing)}."]
    lines += _missed_lines(rep)
    if rep.get("interim"):
        lines += ["", "Interim stand-ins used in this run: " + "; ".join(rep["interim"]) + "."]
    lines += ["", "## Phases", ""]
    for e in rep.get("events", [])[:400]:
        lines.append(f"- t={e['t']:.1f} s, {e['path_length_m']:.1f} m, **{e['phase']}**: {e['message']}")
    if rep.get("path_png"):
        lines += ["", f"![path]({Path(rep['path_png']).name})"]
    return "\n".join(lines) + "\n"


def write(out_dir: Path, rep: dict) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "report.json").write_text(json.dumps(rep, indent=1))
    (out_dir / "report.md").write_text(markdown(rep))
