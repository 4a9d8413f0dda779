"""Dispatch ``./sos VERB [NAME] ARGS`` to the module that implements it.

Each entry names a module with a ``main(argv: list[str]) -> int``. The table is the one place
that lists every command, so ``./sos help`` and the README stay in step with the code.
"""
from __future__ import annotations

import importlib
import sys

# (verb, name or None) -> (module, one-line help)
COMMANDS: dict[tuple[str, str | None], tuple[str, str]] = {
    ("demo", None): ("sos_py.mission.demo", "a search mission in simulation; report, path picture and bag in out/<run>/"),
    ("sim", None): ("sos_py.sim.cli", "render an arena: camera view at a distance and a labelled top view (PNG)"),
    ("sim", "frames"): ("sos_py.sim.frames", "RGB/depth PNGs of a short drive, ideal and realistic Kinect side by side"),
    ("sim", "capture"): ("sos_py.sim.capture", "record an enrollment capture bag of a catalogue object (circle 0.8-1.5 m, pass 5-3 m)"),
    ("sim", "driver-bag"): ("sos_py.sim.driver_bag", "record a drive under the TurtleBot 2 + Kinect drivers' topics (for robot.launch on rosbag play)"),
    ("enroll", None): ("sos_py.enroll.cli", "enroll a new object from a capture bag: far GMM, near BoW + SVM, VOP"),
    ("sim", "kinect-stats"): ("sos_py.sim.kinect_stats", "noise, depth steps and holes of real (PCD) or simulated Kinect frames"),
    ("segment", None): ("sos_py.floor.cli", "find floor objects in FRAME1 FRAME2 and write JSON (and an overlay)"),
    ("clusters", None): ("sos_py.near.cli", "plane + Euclidean clusters of a PCD file (C++/PCL) as JSON"),
    ("inspect", None): ("sos_py.report.inspect", "turn a recorded mission bag back into its report and pictures"),
    ("train", "far"): ("sos_py.far.train", "train the far-guess GMMs from an image folder or the object library"),
    ("train", "near"): ("sos_py.near.train", "train the near recognizer (BoW vocabulary + SVM)"),
    ("train", "vop"): ("sos_py.vop.train", "build VOP maps by running the near recognizer on simulated views"),
    ("eval", "far"): ("sos_py.far.evaluate", "evaluate the far guess: top1/top3/AUC/EP recall, pose error, fusion"),
    ("bench", "sim"): ("sos_py.sim.bench", "simulator frames per second and memory"),
    ("bench", "segmentation"): ("sos_py.floor.bench", "floor segmentation recall/FP/IoU/localization vs depth baseline"),
    ("bench", "far"): ("sos_py.far.bench", "time to score one blob against all queries"),
    ("bench", "recognition"): ("sos_py.near.bench", "near recognition tables (keypoints, descriptors, frames)"),
    ("bench", "mapping"): ("sos_py.nav.bench", "OctoMap insertion rate, latency, memory, accuracy; exploration"),
    ("bench", "vop"): ("sos_py.vop.bench", "recognition from VOP-chosen vs random viewpoints"),
    ("bench", "planner"): ("sos_py.plan.bench", "decision-graph planning time and plan quality vs greedy orders"),
    ("bench", "mission"): ("sos_py.mission.bench", "whole missions per strategy: path length, recovery, accuracy"),
    ("params", None): ("sos_py.common.paramfiles", "check (--write: rewrite) config/*.yaml and the README's parameter lists against the specs"),
    ("bench", "replay"): ("sos_py.ros.replay_bench", "CPU of robot.launch's nodes over a driver bag's replay, per cloud rate"),
}

VERBS_WITH_NAME = {"train", "eval", "bench"}
VERBS_WITH_OPTIONAL_NAME = {"sim"}   # `./sos sim ARGS` or `./sos sim NAME ARGS`


def usage() -> str:
    lines = ["usage: ./sos COMMAND [ARGS]", "",
             "  setup                     install Debian/PyPI dependencies and build (idempotent)",
             "  test                      run every test (pytest, gtest, rostest, lint)",
             "  check-install             build a copy of the tracked files in a fresh WS/src/ and test it",
             "  check-install-space       catkin_make install, then a short mission from the install space alone",
             "  help                      this list"]
    for (verb, name), (_, text) in COMMANDS.items():
        cmd = f"{verb} {name}" if name else verb
        lines.append(f"  {cmd:<25} {text}")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("help", "-h", "--help"):
        print(usage())
        return 0
    verb, rest = argv[0], argv[1:]
    if verb in VERBS_WITH_NAME:
        if not rest or rest[0].startswith("-"):
            names = sorted(n for v, n in COMMANDS if v == verb)
            print(f"sos {verb}: name what to {verb}: one of {', '.join(names)}", file=sys.stderr)
            return 2
        key, rest = (verb, rest[0]), rest[1:]
    elif verb in VERBS_WITH_OPTIONAL_NAME and rest and (verb, rest[0]) in COMMANDS:
        key, rest = (verb, rest[0]), rest[1:]
    else:
        key = (verb, None)
    if key not in COMMANDS:
        print(f"sos: unknown command '{' '.join(k for k in key if k)}'; see ./sos help", file=sys.stderr)
        return 2
    module_name = COMMANDS[key][0]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as e:
        if e.name and module_name.startswith(e.name):
            print(f"sos: '{' '.join(k for k in key if k)}' is not implemented yet ({module_name})",
                  file=sys.stderr)
            return 3
        raise
    return int(module.main(rest) or 0)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
