"""``./sos train near``: learn the near recognizer's bag-of-words vocabulary and SVMs.

Without ``--data`` it renders every library object from many viewpoints (0.75-2 m, all around)
with the simulator's Kinect noise model into ``out/near/data/train`` and trains on that; with
``--data DIR`` it trains on a folder of labelled PCDs (``DIR/<class>/*.pcd``). The model is a
directory with ``vocabulary.yaml`` and ``classifier.yaml`` (versioned, with provenance).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from sos_py.common.config import workspace_root
from sos_py.sim.camera_model import KinectRealism, add_camera_argument, camera_choice

from .tools import ToolError, run_tool

KEYPOINTS = ("subsample1cm", "subsample2cm", "sift3d", "harris3d")
DESCRIPTORS = ("pfhrgb", "shotcolor")


def out_dir() -> Path:
    return workspace_root() / "out" / "near"


def render_training_set(root: Path, classes: list[str] | None, n_per_class: int, seed: int,
                        prefix: str = "view", jobs: int = 1, realistic: bool | None = None) -> Path:
    """Rendered views in ``root``; ``realistic``: the simulated Kinect (None: kinect.yaml's)."""
    from .views import library_classes, render_parallel, sample_views
    classes = classes or library_classes()
    views = sample_views(classes, n_per_class, np.random.default_rng(seed), prefix=prefix)
    render_parallel(root, views, jobs, realistic=realistic)
    return root


def camera_tag(realistic: bool) -> str:
    """The camera in the name of rendered-data folders, so the two cameras' views never mix."""
    return "realistic" if realistic else "ideal"


def train(data: Path, model: Path, keypoints: str = "subsample1cm", descriptor: str = "pfhrgb",
          words: int = 100, seed: int = 1, extra: list[str] | None = None) -> dict:
    """Run sos_near_train; returns its JSON summary."""
    model.mkdir(parents=True, exist_ok=True)
    args = ["--data", data, "--model", model, "--keypoints", keypoints, "--descriptor",
            descriptor, "--words", str(words), "--seed", str(seed)] + (extra or [])
    return run_tool("sos_near_train", args, json_out=model / "train.json")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="sos train near", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, help="labelled PCD folder (default: render the library)")
    ap.add_argument("--model", type=Path, help="output model directory (default out/near/model)")
    ap.add_argument("--views", type=int, default=48, help="views per object when rendering")
    ap.add_argument("--classes", help="comma-separated subset of the library")
    ap.add_argument("--keypoints", choices=KEYPOINTS, default="subsample1cm")
    ap.add_argument("--descriptor", choices=DESCRIPTORS, default="pfhrgb")
    ap.add_argument("--words", type=int, default=100, help="vocabulary size")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=1,
                    help="render the views in this many local processes, one class per task (default 1)")
    add_camera_argument(ap)
    args = ap.parse_args(argv)
    if args.views < 2 or args.words < 2 or args.jobs < 1:
        print("sos train near: --views and --words must be at least 2, --jobs at least 1", file=sys.stderr)
        return 2
    try:
        data = args.data
        if data is None:
            classes = args.classes.split(",") if args.classes else None
            realistic = KinectRealism.from_yaml(camera_choice(args.camera)).enabled
            data = render_training_set(out_dir() / "data" / f"train_{args.views}_s{args.seed}_"
                                       f"{camera_tag(realistic)}", classes, args.views, args.seed,
                                       jobs=args.jobs, realistic=realistic)
        elif not data.is_dir():
            print(f"sos train near: {data} is not a directory", file=sys.stderr)
            return 1
        model = args.model or out_dir() / "model"
        summary = train(data, model, args.keypoints, args.descriptor, args.words, args.seed)
    except (ToolError, RuntimeError, ValueError) as e:
        print(f"sos train near: {e}", file=sys.stderr)
        return 1
    print(f"trained {summary['keypoints']}+{summary['descriptor']} on {summary['n_samples']} "
          f"views of {len(summary['classes'])} objects: cross-validated accuracy "
          f"{100 * summary['cv_accuracy']:.1f}%, model in {model}")
    return 0
