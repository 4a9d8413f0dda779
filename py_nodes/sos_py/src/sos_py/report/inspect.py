"""``./sos inspect BAG [--out DIR]``: a recorded mission back into its report and pictures.

Reads the report topics of ``mission/topics.py``, which the live stack publishes,
``launch/record.launch`` records and ``./sos demo``'s mission.bag holds (older demo bags' names
too): the mission's status and finds, odometry, the last map, recognitions and, when the bag
holds them, the simulator's ground truth (``sim_ground_truth/objects``, for scoring only) and the
run's meta data. The report is rebuilt from those streams; the executive's own
``mission/report``, when recorded, is kept beside it as ``recorded_report``. Writes
``report.json``, ``report.md``, ``path.png`` and ``camera.png`` (the last image). A bag cut short
or still being recorded (``.bag.active``) is read as far as it goes from a reindexed copy, with a
warning.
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
    why = "it is still being recorded, or its recorder died" if path.name.endswith(".active") else \
        "the recording was cut short"
    notes.append(f"{path} has no index ({why}): read a reindexed copy as far as it goes; "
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


def _stamp(msg, t) -> float:
    """A message's header stamp (the stack's clock), else the bag's receipt time."""
    h = getattr(msg, "header", None)
    return h.stamp.to_sec() if h is not None and not h.stamp.is_zero() else t.to_sec()


def _read(bag, d: dict) -> None:
    """Every message of the report topics (``mission/topics.py``, today's names or older ones) into ``d``."""
    from sos_py.mission.topics import canonical
    for topic, msg, t in bag.read_messages():
        d["topics"][topic] = d["topics"].get(topic, 0) + 1
        name = canonical(topic)
        reader = _READERS.get(name)
        if reader is not None:
            reader(d, msg, _stamp(msg, t))
        elif name.endswith("/rgb/image_raw") and msg.encoding == "rgb8":
            d["image"] = (msg.height, msg.width, bytes(msg.data))


def _truth(d, msg, ts):
    d["truth"] = [{"id": o.id, "class_name": o.class_name, "x": o.pose.position.x,
                   "y": o.pose.position.y, "yaw": _yaw(o.pose.orientation)} for o in msg.objects]


def _odom(d, msg, ts):
    p = msg.pose.pose
    d["path"].append((p.position.x, p.position.y, _yaw(p.orientation), ts))


def _found(d, msg, ts):
    d["found"].append({"query": msg.query, "object_id": int(msg.object_id), "x": msg.position.point.x,
                       "y": msg.position.point.y, "probability": float(msg.confidence), "stamp": ts})


def _status(d, msg, ts):
    d["events"].append({"phase": msg.phase, "message": msg.message, "t": float(msg.elapsed_s),
                        "path_length_m": float(msg.distance_m), "strategy": msg.strategy,
                        "queries": list(msg.queries), "stamp": ts})


def _recognition(d, msg, ts):
    d["recognitions"].append({"object_id": int(msg.object_id), "label": msg.best_class or None,
                              "prob": float(msg.confidence), "xy": [msg.position.x, msg.position.y],
                              "stamp": ts})


def _map(d, msg, ts):
    d["grid"] = {"data": list(msg.data), "width": msg.info.width, "height": msg.info.height,
                 "resolution": decimal_of_f32(msg.info.resolution), "origin_x": msg.info.origin.position.x,
                 "origin_y": msg.info.origin.position.y}


_READERS = {"/mission/meta": lambda d, m, ts: d.__setitem__("meta", json.loads(m.data)),
            "/mission/report": lambda d, m, ts: d.__setitem__("report", json.loads(m.data)),
            "/sim_ground_truth/objects": _truth, "/odom": _odom, "/mission/found": _found,
            "/mission/status": _status, "/recognitions": _recognition, "/map": _map}


def mission_path(path: list, events: list) -> list:
    """The poses of the mission, as the executive counts its path: from where the robot was at
    its first status to its last status (by stamp); the whole recording when it holds no status."""
    if not events:
        return path
    t0, t1 = events[0]["stamp"] + 1e-6, events[-1]["stamp"] + 1e-6
    start = [p for p in path if p[3] <= t0][-1:]
    return start + [p for p in path if t0 < p[3] <= t1]


def _at(events: list, stamp: float) -> dict | None:
    """The last status at or before ``stamp``."""
    return next((e for e in reversed(events) if e["stamp"] <= stamp + 1e-6), None)


def rebuild(d: dict) -> dict:
    from .summary import score
    meta = d["meta"]
    ev = d["events"]
    queries = meta.get("queries") or (ev[0]["queries"] if ev else [])
    strategy = meta.get("strategy") or (ev[0]["strategy"] if ev else "")
    path = mission_path(d["path"], ev)
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:]))
    found_q = set()
    found = []
    for f in d["found"]:
        if f["query"] in found_q:
            continue
        found_q.add(f["query"])
        e = _at(ev, f["stamp"])
        found.append({**f, "how": "", "t": e["t"] if e else 0.0,
                      "distance_m": e["path_length_m"] if e else length})
    visits = []
    for r in d["recognitions"]:
        pose = next((p[:3] for p in reversed(path) if p[3] <= r["stamp"] + 1e-6), path[0][:3] if path else (0, 0, 0))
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
            "recorded_report": d["report"], "source": "bag"}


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
        print(f"sos inspect: warning: {note}", file=sys.stderr)
    if not d["events"] and not d["path"]:
        print(f"sos inspect: {bag} holds no mission topics (/mission/status, /odom: launch/record.launch records them); topics: "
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
