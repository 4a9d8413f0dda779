"""``./sos inspect BAG [--out DIR]``: a recorded mission back into its report and pictures.

Reads the topics of ``launch/record.launch`` (and of ``./sos demo``'s mission.bag): the mission's
status and finds, odometry, the last map, recognitions and, when the bag holds them, the
simulator's ground truth (``/sim/ground_truth/objects``, for scoring only) and the run's meta
data. Writes ``report.json``, ``report.md``, ``path.png`` and ``camera.png`` (the last image).
A bag that was cut short (a cancelled mission) is read as far as it goes.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from sos_py.common.wire import decimal_of_f32


def _yaw(q) -> float:
    return 2.0 * math.atan2(q.z, q.w)


def _open(path: Path, work: Path, notes: list):
    """The bag for reading; one without an index (a recording cut short) is reindexed in a copy
    under ``work``, and ``notes`` says so."""
    import shutil

    import rosbag
    try:
        return rosbag.Bag(str(path), "r")
    except rosbag.ROSBagUnindexedException:
        pass
    except Exception as e:  # noqa: BLE001 - rosbag raises several kinds; say which file and why
        raise ValueError(f"cannot read bag {path}: {type(e).__name__}: {e}") from None
    copy = work / path.name
    try:
        shutil.copyfile(path, copy)
        with rosbag.Bag(str(copy), "a", allow_unindexed=True) as b:
            for _ in b.reindex():
                pass
        bag = rosbag.Bag(str(copy), "r")
    except Exception as e:  # noqa: BLE001
        raise ValueError(f"cannot read bag {path}: it has no index (the recording was cut short) and "
                         f"reindexing a copy failed ({type(e).__name__}: {e}); try rosbag reindex {path}") from None
    notes.append(f"{path} has no index (the recording was cut short): read a reindexed copy; "
                 f"rosbag reindex {path} mends the file itself")
    return bag


def read_bag(path: Path) -> dict:
    import tempfile
    d = {"meta": {}, "truth": [], "path": [], "found": [], "events": [], "recognitions": [],
         "grid": None, "image": None, "report": None, "topics": {}, "notes": []}
    with tempfile.TemporaryDirectory(prefix="sos_inspect_") as work:
        with _open(Path(path), Path(work), d["notes"]) as bag:
            _read(bag, d)
    return d


def _read(bag, d: dict) -> None:
    """Every message of the mission topics into ``d``."""
    for topic, msg, t in bag.read_messages():
        d["topics"][topic] = d["topics"].get(topic, 0) + 1
        ts = t.to_sec()
        if topic == "/mission/meta":
            d["meta"] = json.loads(msg.data)
        elif topic == "/mission/report":
            d["report"] = json.loads(msg.data)
        elif topic == "/sim/ground_truth/objects":
            d["truth"] = [{"id": o.id, "class_name": o.class_name, "x": o.pose.position.x,
                           "y": o.pose.position.y, "yaw": _yaw(o.pose.orientation)} for o in msg.objects]
        elif topic in ("/odom", "odom"):
            p = msg.pose.pose
            d["path"].append((p.position.x, p.position.y, _yaw(p.orientation), ts))
        elif topic == "/mission/found":
            d["found"].append({"query": msg.query, "object_id": int(msg.object_id),
                               "x": msg.position.point.x, "y": msg.position.point.y,
                               "probability": float(msg.confidence), "t": ts})
        elif topic == "/mission/status":
            d["events"].append({"phase": msg.phase, "message": msg.message, "t": float(msg.elapsed_s),
                                "path_length_m": float(msg.distance_m), "strategy": msg.strategy,
                                "queries": list(msg.queries)})
        elif topic == "/recognitions":
            d["recognitions"].append({"object_id": int(msg.object_id), "label": msg.best_class or None,
                                      "prob": float(msg.confidence), "xy": [msg.position.x, msg.position.y],
                                      "t": ts})
        elif topic == "/map":
            d["grid"] = {"data": list(msg.data), "width": msg.info.width, "height": msg.info.height,
                         "resolution": decimal_of_f32(msg.info.resolution), "origin_x": msg.info.origin.position.x,
                         "origin_y": msg.info.origin.position.y}
        elif topic.endswith("image_raw") and msg.encoding == "rgb8":
            d["image"] = (msg.height, msg.width, bytes(msg.data))


def rebuild(d: dict) -> dict:
    from .summary import score
    meta = d["meta"]
    ev = d["events"]
    queries = meta.get("queries") or (ev[0]["queries"] if ev else [])
    strategy = meta.get("strategy") or (ev[0]["strategy"] if ev else "")
    path = d["path"]
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:]))
    found_q = set()
    found = []
    for f in d["found"]:
        if f["query"] in found_q:
            continue
        found_q.add(f["query"])
        found.append({**f, "how": "", "distance_m": next((e["path_length_m"] for e in ev if e["t"] >= f["t"]), length)})
    visits = []
    for r in d["recognitions"]:
        pose = next((p[:3] for p in reversed(path) if p[3] <= r["t"] + 1e-6), path[0][:3] if path else (0, 0, 0))
        ok = any(f["query"] == r["label"] and math.hypot(f["x"] - r["xy"][0], f["y"] - r["xy"][1]) < 0.3
                 for f in found)
        visits.append({**r, "pose": list(pose), "found": ok})
    summary = score(found, d["truth"], queries) if d["truth"] else {
        "recovered_all": None, "n_correct": None, "false_claims": None, "object_accuracy": None}
    last = ev[-1] if ev else {"phase": "", "message": "no status messages", "t": 0.0}
    status = last["message"].split(":")[0] if last["phase"] == "done" else "incomplete (bag ends mid-mission)"
    return {"strategy": strategy, "seed": meta.get("seed"), "trial": meta.get("trial", 0), "queries": queries,
            "status": status, "message": last["message"], "found": found, **summary,
            "path_length_m": round(length, 3), "sim_s": round(last["t"], 2), "wall_s": 0.0,
            "recognitions": len(visits), "visits": visits, "events": ev,
            "path": [list(p[:3]) for p in path], "truth": d["truth"], "topics": d["topics"],
            "source": "bag"}


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="sos inspect", description=__doc__.split("\n\n")[0])
    p.add_argument("bag")
    p.add_argument("--out", default=None, help="output folder (default: BAG's folder/inspect)")
    a = p.parse_args(argv)
    bag = Path(a.bag)
    if not bag.is_file():
        print(f"sos inspect: no such bag file: {bag}", file=sys.stderr)
        return 2
    try:
        d = read_bag(bag)
    except ValueError as e:
        print(f"sos inspect: {e}", file=sys.stderr)
        return 2
    for note in d["notes"]:
        print(f"sos inspect: note: {note}", file=sys.stderr)
    if not d["events"] and not d["path"]:
        print(f"sos inspect: {bag} holds no mission topics (/mission/status, /odom); topics: "
              f"{', '.join(sorted(d['topics'])) or 'none'}", file=sys.stderr)
        return 2
    rep = rebuild(d)
    out = Path(a.out) if a.out else bag.parent / "inspect"
    out.mkdir(parents=True, exist_ok=True)
    from .draw import draw_mission
    from .summary import write
    arena = d["meta"].get("arena", {})
    bounds = arena.get("bounds")
    if bounds is None:
        xs = [p[0] for p in rep["path"]] + [o["x"] for o in rep["truth"]] or [0.0]
        ys = [p[1] for p in rep["path"]] + [o["y"] for o in rep["truth"]] or [0.0]
        bounds = [min(xs) - 1, min(ys) - 1, max(xs) + 1, max(ys) + 1]
    draw_mission(out / "path.png", bounds, arena.get("furniture", []), rep["truth"], rep["path"],
                 rep["visits"], rep["found"], rep["queries"], d["grid"],
                 f"{rep['strategy']} (from {bag.name}): {rep['status']}, {rep['path_length_m']:.1f} m")
    rep["path_png"] = str(out / "path.png")
    if d["image"] is not None:
        import cv2
        import numpy as np
        h, w, data = d["image"]
        cv2.imwrite(str(out / "camera.png"), cv2.cvtColor(np.frombuffer(data, np.uint8).reshape(h, w, 3),
                                                          cv2.COLOR_RGB2BGR))
    write(out, rep)
    ok = "" if rep["recovered_all"] is None else (" all queries recovered" if rep["recovered_all"]
                                                  else " not all queries recovered")
    print(f"sos inspect: {rep['status']}:{ok}; {len(rep['found'])} found, path {rep['path_length_m']:.1f} m; "
          f"wrote {out}/report.json, report.md, path.png")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
